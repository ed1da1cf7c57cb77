"""The rod's state while G runs off the surface (core.gravity's G2 and G3 over a whole G round).

Measured in the simulator with its truth (diagnosis only; seed 1, −40° → −15°): the "rigid" 120 N
grasp does not hold the lifted rod still. Under its own weight it crept towards hanging at about
0.8°/s from the moment it left the surface (3.3° during the lift and the hold before the turn,
1° while it was lowered to touch), and the first version read θ from the weight only from the
turn's start, with the contact estimate from before the lift as its θ₀: 3.3° of the turn were
never seen. The k it then measured between two touches (G3) paired torques taken over the turn
with angles taken before the lift and after the touch, and the wrist's torque drift over the
turn (1.7 mN·m in 4 s, against 0.13 mN·m of weight moment change: the rod hardly turned) read
as the weight: k = 42.5 mN·m against W·d = 16.5, and the next turn overshot θ_d by 5°.

So here: the reading starts as soon as the rod is in free air (``free_air_delay_s`` after the
plan lifts it: the contact's torque leaving the wrench filter), with the last contact estimate as
θ₀ and the free-air torque then as τ₀, and goes on through the hold, the turn and the lowering;
and every round's (G3) pair enters one estimate of k with the prior (a linear regression through
the origin, each round weighted by the torque's drift over its window, σ² = σ_τ² + q·T, the
sensor's drift ``torque_drift_nm2_per_s``), never the last round alone.
"""
from __future__ import annotations

import math

from .estimator import ContactEstimate, ProcessModel
from .gravity import GravityAngle, GravityAngleEstimator, moment_coefficient_nm


def off_surface_estimate(l_m: float, theta_rad: float, theta_variance_rad2: float,
                         l_variance_m2: float, reason: str) -> ContactEstimate:
    """Return a ContactEstimate for the rod off the surface at (l, θ) (not in contact)."""
    lever = l_m * math.cos(theta_rad)  # ∂r_x/∂θ
    return ContactEstimate(
        r_x_m=l_m * math.sin(theta_rad), r_y_m=-l_m * math.cos(theta_rad), l_m=l_m,
        theta_rad=theta_rad, variance_m2=theta_variance_rad2 * lever * lever,
        l_variance_m2=l_variance_m2, theta_variance_rad2=theta_variance_rad2,
        measurement_m=None, updated=False, in_contact=False, skip_reason=reason,
        model_used=ProcessModel.GRAVITY)


class OffSurfaceTracker:
    """The rod's state while G runs, from the contact filter's estimate and the wrist torque.

    In contact: the contact filter's estimate (and it is remembered). Off the surface (lifting,
    holding, turning, lowered to touch): θ from the weight's moment (G2), l held, referenced to
    the last contact estimate θ₀ and the torque τ₀ once the rod is in free air (module
    docstring). After a round the contact filter measures where the rod really is, θ₁, and each
    round's (θ₀, θ₁, τ₀, τ₁, window) enters the estimate of k (G3):

        k̂ = (k_p/σ_p² + Σ −Δτ_i·Δs_i/σ_i²) / (1/σ_p² + Σ Δs_i²/σ_i²),  Δs_i = sin θ₁ − sin θ₀,

    σ_i² = 2·σ_τ² + q·T_i (``torque_drift_nm2_per_s`` q, T_i the round's free-air time). Without
    a prior (``k_prior_nm`` None) the calibrated payload moment about ẑ gives the first k
    (:func:`~prehensile_push.core.gravity.moment_coefficient_nm`), with no weight in the later
    estimate. :attr:`seed` is set on the touch after a round: (r_x [m], variance [m²]) to
    restart the contact filter from.
    """

    MIN_SIN_CHANGE = 0.02  # below this a round says nothing about k (its weight is tiny anyway)

    def __init__(self, torque_sigma_nm: float = 2e-4, k_relative_sigma: float = 0.05,
                 k_prior_nm: float | None = None, k_prior_sigma_nm: float = 0.01,
                 torque_drift_nm2_per_s: float = 1.3e-7, free_air_delay_s: float = 0.4,
                 period_s: float = 0.01) -> None:
        self.torque_sigma_nm = torque_sigma_nm
        self.k_relative_sigma = k_relative_sigma
        #: used before any round instead of the calibrated payload moment when given: a low
        #: guess reads the first turn as larger than it is, so that it stops short
        self.k_prior_nm = k_prior_nm
        self.k_prior_sigma_nm = k_prior_sigma_nm
        self.drift_q = torque_drift_nm2_per_s
        self.free_air_updates = max(1, round(free_air_delay_s / period_s))
        self.period_s = period_s
        self.held: ContactEstimate | None = None
        self.angle: GravityAngleEstimator | None = None
        self.problem: str | None = None  # why θ cannot be estimated from the weight
        self.measured_k_nm: float | None = None
        self.seed: tuple[float, float] | None = None
        self.rounds: list[tuple[float, float]] = []  # (−Δτ·Δs/σ², Δs²/σ²) of each round
        self._turn: list | None = None  # [θ₀, τ₀, τ₁, free-air updates] of this round
        self._last: GravityAngle | None = None
        self._off_updates = 0  # updates since the rod left the surface

    @property
    def k_nm(self) -> float | None:
        """The k in use: the estimate over the rounds, else the prior (None: neither)."""
        return self.measured_k_nm if self.measured_k_nm is not None else self.k_prior_nm

    def _measure_k(self) -> None:
        """Add the round just ended (G3) to the estimate of k, with the contact θ₁ (``held``)."""
        if self._turn is None or self.held is None:
            return
        theta0, tau0, tau1, updates = self._turn
        self._turn = None
        change = math.sin(self.held.theta_rad) - math.sin(theta0)
        if abs(change) < self.MIN_SIN_CHANGE:
            return
        variance = 2.0 * self.torque_sigma_nm ** 2 + self.drift_q * updates * self.period_s
        self.rounds.append((-(tau1 - tau0) * change / variance, change * change / variance))
        weight = 0.0 if self.k_prior_nm is None else self.k_prior_sigma_nm ** -2
        total = weight * (self.k_prior_nm or 0.0) + sum(r[0] for r in self.rounds)
        k = total / (weight + sum(r[1] for r in self.rounds))
        if k > 0.0:
            self.measured_k_nm = k

    def _start(self, tau_nm: float, payload_moment_z_nm: float | None) -> None:
        """Begin reading θ from the weight: θ₀ the last contact estimate, τ₀ this torque."""
        k = self.k_nm
        if k is None and payload_moment_z_nm is None:
            self.problem = "no payload calibration (wrist_ft/payload_weight) yet"
            return
        if k is None:
            try:
                k = moment_coefficient_nm(payload_moment_z_nm, self.held.theta_rad)
                if k <= 0.0:
                    raise ValueError(f"the calibrated payload moment gives k = "
                                     f"{k * 1e3:.2f} mN·m ≤ 0")
            except ValueError as exc:
                self.problem = str(exc)
                return
        self.angle = GravityAngleEstimator(k, self.held.theta_rad, tau_nm,
                                           self.torque_sigma_nm, self.k_relative_sigma)
        self._turn = [self.held.theta_rad, tau_nm, tau_nm, 0]
        self.problem = None

    def update(self, contact: ContactEstimate, turning: bool, tau_nm: float,
               payload_moment_z_nm: float | None, off_surface: bool | None = None
               ) -> ContactEstimate:
        """Return the estimate to publish.

        ``contact``: the contact filter's estimate of this step; ``turning``: G's turn runs
        (the planner's gravity model; kept for the callers, the reading runs whenever the rod
        is off the surface); ``tau_nm``: the filtered torque about ẑ [N·m] (NaN: stale; about
        any point: the weight's change is a couple — the node reads it about the sensor origin,
        out of reach of the force drift's lever); ``payload_moment_z_nm``: the calibrated
        payload's moment about ẑ [N·m] (None: no calibration published yet); ``off_surface``:
        the plan says the rod is off the surface (G executing: lifting, turning) — None: the
        contact filter's threshold decides (measured: after the lift the compensated f_y's
        offset kept it "in contact" while the filter's θ̂ ran off with r_y = −height).
        """
        self.seed = None
        touching = contact.in_contact if off_surface is None else not off_surface
        if touching:
            self._off_updates = 0
            if self.angle is not None:  # touched down after a round: contact evidence again
                last = self._last
                theta = self.angle.theta0 if last is None else last.theta_rad
                l_m = self.held.l_m
                self.seed = (l_m * math.sin(theta), max(1e-4, (l_m * math.cos(theta)) ** 2
                                                        * (0.0 if last is None
                                                           else last.variance_rad2)))
                self.angle, self._last = None, None
            self.held = contact
            return contact
        if self.held is None:  # G began off the surface's evidence: hold what the filter had
            self.held = contact
        self._off_updates += 1
        finite = math.isfinite(tau_nm)
        if self.angle is None and finite and self._off_updates >= self.free_air_updates:
            self._measure_k()
            self._start(tau_nm, payload_moment_z_nm)
        if self.angle is not None and finite:
            self._last = self.angle.angle(tau_nm)
            self._turn[2] = tau_nm  # the latest free-air torque: τ₁ once the round ends
            self._turn[3] += 1
        if self._last is not None:
            g = self._last
            return off_surface_estimate(self.held.l_m, g.theta_rad, g.variance_rad2,
                                        self.held.l_variance_m2, "off the surface: θ from the "
                                        "weight's moment")
        return off_surface_estimate(self.held.l_m, self.held.theta_rad,
                                    self.held.theta_variance_rad2, self.held.l_variance_m2,
                                    "off the surface: held at the last contact estimate")
