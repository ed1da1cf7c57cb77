"""Surface friction from data (thesis 5.3.3, Fig. 5.11).

While the tip slides on the surface the contact force lies on the edge of the friction cone
(3.2–3.3), |f_x| = μ_s·f_y. The thesis fits a line to (f_y, f_x) from P1 runs: μ_s ≈ 0.21,
α = atan μ_s ≈ 12°. Here: :class:`OnlineFriction`, the planner's fit from the robot's own data
during the task, on |f_x| (the sign of f_x follows the direction of slip).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FrictionFit:
    """A line fitted to |f_x| against f_y.

    mu_s: slope [-]; alpha_rad: atan μ_s [rad]; intercept_n: offset of |f_x| [N] (0 when fitted
    through the origin); rms_residual_n [N]; n_samples used.
    """

    mu_s: float
    alpha_rad: float
    intercept_n: float
    rms_residual_n: float
    n_samples: int


class OnlineFriction:
    """μ_s of an unknown surface from the robot's own data, as the thesis fitted it (Fig. 5.11).

    Fed at the estimator's rate with the estimated contact point's position along the surface
    x_c [m] (task frame) and the contact force (f_x, f_y) [N]. While the tip slides the force
    lies on the friction cone's edge, |f_x| = μ_s·f_y; while it sticks, |f_x|/f_y < μ_s only
    bounds μ_s from below. Slip is seen as the estimated contact point moving (|ẋ_c| above
    ``slide_speed_m_per_s``, low-passed over ``velocity_tau_s``), but the estimate also moves
    while it converges with the tip stuck, so those samples mix both: μ_s is their ratio's
    ``edge_quantile`` (the cone's edge), not a least-squares line through them, which measured
    0.5–0.6× the true μ_s here (p12_to_minus45 on μ_s 0.15 / 0.21 / 0.35). ``mu_for_planning``
    is that estimate once there are ``min_samples`` slip samples, else the larger of the prior and
    the lower bound.
    """

    def __init__(self, prior_mu: float, slide_speed_m_per_s: float = 0.002,
                 velocity_tau_s: float = 0.2, min_f_y_n: float = 0.3, min_samples: int = 50,
                 max_samples: int = 5000, edge_quantile: float = 0.9) -> None:
        if not (math.isfinite(prior_mu) and prior_mu >= 0.0):
            raise ValueError(f"prior μ_s must be finite and ≥ 0, got {prior_mu}")
        self.prior_mu = prior_mu
        self.slide_speed_m_per_s = slide_speed_m_per_s
        self.velocity_tau_s = velocity_tau_s
        self.min_f_y_n = min_f_y_n
        self.min_samples = min_samples
        self.max_samples = max_samples
        self.edge_quantile = edge_quantile
        self.lower_bound = 0.0
        self._x: float | None = None
        self._v = 0.0
        self._fx: list[float] = []
        self._fy: list[float] = []
        self._fit: FrictionFit | None = None

    def update(self, dt_s: float, contact_x_m: float, f_x_n: float, f_y_n: float,
               tip_may_slide: bool = True) -> None:
        """One sample; non-finite input (no estimate, no wrench) is skipped and resets ẋ_c.

        ``tip_may_slide`` False (a primitive that keeps the tip stuck while l changes, S and
        GS: core.primitives.tip_may_slide): a moving x̂_c is the estimate's lag, not slip, and
        the sample only bounds μ_s from below. Measured: after S to 10 cm in the random-goals
        evaluation the fit had taken S's stuck tip (|f_x|/f_y ≈ tan 1°) as slip, μ_s = 0.017,
        and the rest of the sequence was refused as beyond the cone at θ̂ = −1.1°. (Leaving out
        P2 as well lost the slip that teaches a μ_s below the prior: no fit at μ_s 0.15.)
        """
        if not all(math.isfinite(v) for v in (dt_s, contact_x_m, f_x_n, f_y_n)) or dt_s <= 0:
            self._x = None
            return
        if self._x is not None:
            a = dt_s / (self.velocity_tau_s + dt_s)
            self._v += a * ((contact_x_m - self._x) / dt_s - self._v)
        self._x = contact_x_m
        if f_y_n < self.min_f_y_n:
            self._v = 0.0  # off the surface: no slip to speak of
            return
        if tip_may_slide and abs(self._v) >= self.slide_speed_m_per_s:
            self._fx.append(f_x_n)
            self._fy.append(f_y_n)
            if len(self._fx) > self.max_samples:
                del self._fx[0], self._fy[0]
            self._fit = None
        else:
            self.lower_bound = max(self.lower_bound, abs(f_x_n) / f_y_n)

    @property
    def sliding_samples(self) -> int:
        return len(self._fx)

    @property
    def fit(self) -> FrictionFit | None:
        """μ_s at the cone's edge of the slip samples, once there are ``min_samples`` of them."""
        if self._fit is None and len(self._fx) >= self.min_samples:
            fx, fy = np.abs(np.array(self._fx)), np.array(self._fy)
            mu = float(np.quantile(fx / fy, self.edge_quantile))
            edge = fx / fy >= mu
            res = fx[edge] - mu * fy[edge]
            self._fit = FrictionFit(mu, math.atan(mu), 0.0, float(np.sqrt(np.mean(res ** 2))),
                                    int(fx.size))
        return self._fit

    @property
    def mu_for_planning(self) -> float:
        fit = self.fit
        if fit is not None:
            return fit.mu_s
        return max(self.prior_mu, self.lower_bound)
