"""The contact estimator's types: its process models, parameters and estimate (core/estimator.py).

Cut out of core/estimator.py (the filter and its method stay there); the noise model behind the
defaults is that module's docstring.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from . import _checks


class ProcessModel(Enum):
    STATIC = "static"  # (4.27)
    SLIDING = "sliding"  # (4.28)
    PIVOTING = "pivoting"  # (4.29)
    #: off the surface, θ from the weight's moment (core/gravity.py); the contact filter
    #: only predicts with the static model meanwhile
    GRAVITY = "gravity"


@dataclass(frozen=True)
class EstimatorParams:
    """Noise model, prior and contact threshold of :class:`ContactEstimator`.

    w_m2 [m²]: variance of z at the reaction w_reference_force_n [N]; q_*_m2_per_s [m²/s]:
    process noise intensities (STATIC, SLIDING, PIVOTING); sigma0_m2 [m²], r_x0_m [m]: prior;
    contact_threshold_n [N]: no update below this reaction. See core/estimator.py's docstring
    for the units and the noise model behind the defaults.
    """

    w_m2: float = 2e-5
    q_static_m2_per_s: float = 2e-7
    q_sliding_m2_per_s: float = 1e-6
    q_pivoting_m2_per_s: float = 1e-7
    #: above this low-passed ν²/S the pivot takes q_sliding_m2_per_s (module docstring); the
    #: low-pass's time constant [s]
    misfit_gate: float = 4.0
    misfit_time_constant_s: float = 0.5
    misfit_hold_s: float = 5.0
    sigma0_m2: float = 0.01
    r_x0_m: float = 0.0
    w_reference_force_n: float = 0.75
    contact_threshold_n: float = 0.1
    #: the torque-bias state (module docstring): prior σ [N·m] (0: off, the thesis's scalar
    #: filter) and random-walk intensity [(N·m)²/s]
    bias_sigma0_nm: float = 0.0
    q_bias_nm2_per_s: float = 0.0

    def __post_init__(self) -> None:
        _checks.positive("w_m2", self.w_m2, "m²")
        _checks.non_negative("q_static_m2_per_s", self.q_static_m2_per_s, "m²/s")
        _checks.non_negative("q_sliding_m2_per_s", self.q_sliding_m2_per_s, "m²/s")
        _checks.non_negative("q_pivoting_m2_per_s", self.q_pivoting_m2_per_s, "m²/s")
        _checks.positive("misfit_gate", self.misfit_gate, "")
        _checks.positive("misfit_time_constant_s", self.misfit_time_constant_s, "s")
        _checks.non_negative("misfit_hold_s", self.misfit_hold_s, "s")
        _checks.positive("sigma0_m2", self.sigma0_m2, "m²")
        _checks.finite("r_x0_m", self.r_x0_m, "m")
        _checks.positive("w_reference_force_n", self.w_reference_force_n, "N")
        _checks.positive("contact_threshold_n", self.contact_threshold_n, "N")
        _checks.non_negative("bias_sigma0_nm", self.bias_sigma0_nm, "N·m")
        _checks.non_negative("q_bias_nm2_per_s", self.q_bias_nm2_per_s, "(N·m)²/s")

    @property
    def estimates_bias(self) -> bool:
        """Whether the torque bias β is a state (the module docstring)."""
        return self.bias_sigma0_nm > 0.0 or self.q_bias_nm2_per_s > 0.0


@dataclass(frozen=True)
class ContactEstimate:
    """Estimate after one step (task frame, SI).

    r_x_m, r_y_m: contact vector r = c − g [m] (r_y known = −y_g); l_m [m], theta_rad [rad]
    (4.38–4.39); variance_m2: σ of r̂_x [m²]; l_variance_m2 [m²], theta_variance_rad2 [rad²]:
    σ mapped through (4.38–4.39) to first order (∂l/∂r_x = sin θ, ∂θ/∂r_x = cos θ / l);
    measurement_m: z of (4.26) when an update was made; updated: the update ran;
    in_contact: f_y above the threshold; skip_reason: why the update was skipped;
    bias_nm, bias_variance_nm2: the torque bias β and its variance (0 where it is not a state);
    model_misfit: the pivot's low-passed ν²/S (0 under the other models; module docstring).
    """

    r_x_m: float
    r_y_m: float
    l_m: float
    theta_rad: float
    variance_m2: float
    l_variance_m2: float
    theta_variance_rad2: float
    measurement_m: float | None
    updated: bool
    in_contact: bool
    skip_reason: str | None
    model_used: ProcessModel
    bias_nm: float = 0.0
    bias_variance_nm2: float = 0.0
    model_misfit: float = 0.0
