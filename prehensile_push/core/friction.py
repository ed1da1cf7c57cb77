"""Surface friction from data (thesis 5.3.3, Fig. 5.11).

While the tip slides on the surface the contact force lies on the edge of the friction cone
(3.2–3.3), |f_x| = μ_s·f_y. The thesis fits a line to (f_y, f_x) from P1 runs: μ_s ≈ 0.21,
α = atan μ_s ≈ 12°. Here: least squares through the origin on |f_x| (the sign of f_x follows
the direction of slip), optionally with an intercept to expose a force offset.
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


def fit_friction(
    f_x_n: np.ndarray, f_y_n: np.ndarray, min_f_y_n: float = 0.1, intercept: bool = False
) -> FrictionFit:
    """Fit |f_x| = μ_s·f_y (+ b) [N] to samples taken while the tip slides.

    Samples with f_y < ``min_f_y_n`` [N] (no contact) are dropped. NaN/inf samples raise
    ValueError (clean the log first), as do fewer than 2 usable samples.
    """
    fx = np.asarray(f_x_n, dtype=float).reshape(-1)
    fy = np.asarray(f_y_n, dtype=float).reshape(-1)
    if fx.shape != fy.shape:
        raise ValueError(f"f_x_n and f_y_n must have the same length, got {fx.size} and {fy.size}")
    if not (np.all(np.isfinite(fx)) and np.all(np.isfinite(fy))):
        raise ValueError("friction samples contain NaN or inf [N]")
    keep = fy >= min_f_y_n
    fx, fy = np.abs(fx[keep]), fy[keep]
    if fy.size < 2:
        raise ValueError(f"need at least 2 samples with f_y >= {min_f_y_n} N, got {fy.size}")
    if intercept:
        a = np.column_stack([fy, np.ones_like(fy)])
        if np.ptp(fy) <= 1e-12:
            raise ValueError("an intercept fit needs samples at different f_y [N]")
        (mu, b), *_ = np.linalg.lstsq(a, fx, rcond=None)
    else:
        mu, b = float(fy @ fx / (fy @ fy)), 0.0
    res = fx - (mu * fy + b)
    rms = float(np.sqrt(np.mean(res**2)))
    return FrictionFit(float(mu), math.atan(max(float(mu), 0.0)), float(b), rms, int(fy.size))
