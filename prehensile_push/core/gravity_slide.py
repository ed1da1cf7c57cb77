"""Gravity sliding GS (issue 14, item 2): raise l by letting the rod's weight slide it out.

No surface primitive raises l (S only shortens it, 4.1; the pivots keep it). The rod's weight can:
with its tip resting on the surface inside the friction cone (the tip sticks, as for S), the arm
rises at a reference rate while the grip carries less than the rod's weight, so the rod stays
on the surface and slides out of the rising grasp; l grows at the arm's rate / cos θ and the
motion stops when the arm stops. Same task frame as the rest (ŷ the surface normal, θ from −ŷ,
SI units, angles in radians).

Why with the tip on the surface, not lifted and hanging. Lifted, with the rod hanging (θ ≈ 0,
where the weight does not also turn it: at θ = −40° the heavy rod's torsion needs ≈ 60 N of grip
while the slide needs < 2 N, so it would turn long before it slid), l is not observable while it
slides: the weight's moment about the grasp changes with l only as W·Δl·sin θ (0 at θ = 0), and
the wrist sees the sliding rod only through m·a (28 mN at 0.1 m/s² for 0.28 kg) against the
force drift's 9 mN/√s, which integrated twice for l is centimetres off within a second. Fingertip
friction is Coulomb: at a constant grip below the static hold the lifted rod accelerates, there
is no constant rate to set by grip alone. On the surface the reaction f_y the contact filter
already measures says how much of the weight the grip carries, and the contact filter measures l
all the way (SLIDING model, 4.28: the tip fixed, the gripping point rising along the rod).

The grip (:class:`SlideGrip`): a PI on ln N keeps the tip's reaction at ``reaction_n``:
f_y above it means the grip carries less than W − f_r (raise N), below it more (lower N). It
starts from the static hold at the lowest plausible μ_g (the rod is held whatever the fingertips'
friction), lowered while the arm holds, then the arm rises (:class:`SlideTimeline`). The slide
needs 2·μ_g·N < W·cos θ (the tip's reaction W·cos θ − 2·μ_g·N > 0 keeps it down) at a grip above
the gripper's floor: possible only where the rod is heavy enough (the rule:
:func:`~prehensile_push.core.gravity.gravity_slide_problem`); where W·cos θ − f_r is below
2·μ_g·N_floor the grip sits at its floor, the reaction above f_r, and the rod still slides. When
the plan stops the arm at l_d the grip goes back to N_max (the rigid grasp): the slide stops with
the arm in any case, since the tip on the surface carries the rest of the weight. GS needs the
rod upright (:data:`SLIDE_MAX_ANGLE_RAD`: standing on its tip it is an inverted pendulum).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import _checks
from .gravity import static_hold_grip_n


#: GS only this close to upright [rad]. The rod stands on its tip, its centre of mass above it: an
#: inverted pendulum that the grasp holds up with a sideways force ≈ W·(L/2)·tan θ / l at the
#: gripping point. A slipping grasp has no friction to spare for it: the fingertips' friction is
#: spent along the slip (Coulomb), so a sideways load slips sideways too and the rod tips over.
#: Measured (0.28 kg rod, seed 1, true θ at the start): it fell over after 0.9 cm of slide from
#: −5.3° (rising straight up, and again moving along the rod), 1.7 cm from −2.2°, 3.3 cm from
#: −1.1° (θ̂ −0.75°); from −0.1…+0.2° it slid the 6 cm to l_d on seeds 1–3, where θ̂ read
#: +0.3°, +0.5°, −0.9° (the published surface's tilt error, σ 0.5°). So 1°: below it the
#: estimate cannot tell an upright rod from one 1° off, which tips over after ≈ 3 cm (measured
#: once). Moving the gripper sideways on the tip's measured friction f_x to hold the rod up did
#: not stop the fall (tried once from −2.2° with each sign, 1 cm/s at most: it fell after 1.5 cm
#: and 1.4 cm); not kept.
SLIDE_MAX_ANGLE_RAD = math.radians(1.0)


def slide_angle_problem(theta_rad: float,
                        max_angle_rad: float = SLIDE_MAX_ANGLE_RAD) -> str | None:
    """Why GS cannot slide the rod at θ [rad] (None: it can): |θ| ≤ ``max_angle_rad``."""
    theta = _checks.finite("theta_rad", theta_rad, "rad")
    if abs(theta) <= _checks.non_negative("max_angle_rad", max_angle_rad, "rad"):
        return None
    return (f"sliding under gravity GS needs the rod upright within "
            f"{math.degrees(max_angle_rad):.1f}° (θ = {math.degrees(theta):.1f}°): standing on "
            "its tip it would tip over in the slipping grasp")


@dataclass(frozen=True)
class SlideGripParams:
    """The GS grip: a PI on ln N on the tip's reaction.

    reaction_n: the reaction f_r [N] kept while sliding (above the press of the estimate, 0.75 N,
    so that loosening the grip with the arm held shows as a rising f_y); k_p [-], k_i_per_s
    [1/s]: gains on the relative error (f_y − f_r)/f_r acting on ln N (the grip spans 120 N to
    about 1 N: equal relative steps); n_floor_n, n_max_n: grip range [N]. The arm's part (its
    rise, the release before it) is the planner's: :func:`slide_rise_m_per_s`.
    """

    reaction_n: float = 1.25
    k_p: float = 0.3
    k_i_per_s: float = 2.0
    n_floor_n: float = 0.5
    n_max_n: float = 120.0

    def __post_init__(self) -> None:
        _checks.positive("reaction_n", self.reaction_n, "N")
        _checks.non_negative("k_p", self.k_p)
        _checks.non_negative("k_i_per_s", self.k_i_per_s, "1/s")
        lo = _checks.positive("n_floor_n", self.n_floor_n, "N")
        if _checks.finite("n_max_n", self.n_max_n, "N") <= lo:
            raise ValueError(f"n_max_n ({self.n_max_n} N) must be > n_floor_n ({lo} N)")


def slide_start_grip_n(params: SlideGripParams, weight_n: float | None, theta_rad: float,
                       mu_grip_min: float) -> float:
    """Return the grip [N] GS starts from: the static hold at the lowest plausible μ_g.

    It holds the rod whatever the fingertips' friction, so the release starts close to the slip
    instead of 120 N away from it (ln 120 − ln 1: 4.8 of the PI's units). ``weight_n`` None (no
    calibration): N_max.
    """
    if weight_n is None:
        return params.n_max_n
    hold = static_hold_grip_n(weight_n, theta_rad, mu_grip_min)
    return min(max(hold, params.n_floor_n), params.n_max_n)


@dataclass(frozen=True)
class SlideTimeline:
    """The arm's part of GS (the planner's): unload, release, rise.

    unload_s [s]: the admittance takes the reaction to ``unload_force_n`` [N] (ẏ_d
    ``unload_m_per_s`` < 0, f_d,y = that force) while the grip holds where it started: the
    estimate before may have pressed harder than the rod weighs (S's 4 N: measured, with the
    0.28 kg rod the grip then rose to 120 N to meet the reaction and the rising arm lifted the
    tip 3 cm off before the grip let go); release_s [s]: the arm holds while the grip is lowered
    until the rod slips and the reaction rises to the grip's reference; then the gripper moves
    away from the tip along the rod as estimated at the start, rising at rise_m_per_s [m/s]
    (l̇ = rise / cos θ while the tip sticks), so that the rod slides along its axis and does not
    also have to turn in the grasp (rising straight up, r_x fixed, θ would fall as l grows).
    """

    unload_s: float = 1.0
    unload_force_n: float = 0.75
    unload_m_per_s: float = -0.02
    release_s: float = 3.0
    rise_m_per_s: float = 0.01

    def __post_init__(self) -> None:
        _checks.non_negative("unload_s", self.unload_s, "s")
        _checks.positive("unload_force_n", self.unload_force_n, "N")
        if _checks.finite("unload_m_per_s", self.unload_m_per_s, "m/s") >= 0.0:
            raise ValueError("unload_m_per_s must be < 0 [m/s] (the admittance's approach)")
        _checks.non_negative("release_s", self.release_s, "s")
        _checks.positive("rise_m_per_s", self.rise_m_per_s, "m/s")

    def set_point(self, elapsed_s: float, theta_rad: float = 0.0) -> tuple[float, float, float]:
        """Return (ẋ_d, ẏ_d [m/s], f_d,y [N]) ``elapsed_s`` [s] into GS, the rod at θ [rad].

        Along the rod away from its tip: ẋ_d = −ẏ_d·tan θ (r = c − g, r_x = l·sin θ).
        """
        t = _checks.finite("elapsed_s", elapsed_s, "s")
        theta = _checks.finite("theta_rad", theta_rad, "rad")
        if t < self.unload_s:
            return 0.0, self.unload_m_per_s, self.unload_force_n
        if t < self.unload_s + self.release_s:
            return 0.0, 0.0, 0.0  # the arm holds
        return -self.rise_m_per_s * math.tan(theta), self.rise_m_per_s, 0.0


class SlideGrip:
    """Keep the tip's reaction at f_r while the rod slides out of the grasp.

    ln N = u_i + k_p·e,  u_i += k_i·e·Δt,  e = (f_y − f_r)/f_r; u_i within [ln N_floor, ln N_max]
    (anti-windup). A missing f_y (None or NaN) holds the integral and the grip, as does
    ``active`` False (while the arm unloads: the reaction is the admittance's then).
    """

    def __init__(self, params: SlideGripParams, n_0_n: float | None = None) -> None:
        self.params = params
        n0 = params.n_max_n if n_0_n is None else n_0_n
        n0 = min(max(_checks.positive("n_0_n", n0, "N"), params.n_floor_n), params.n_max_n)
        self._u_i = math.log(n0)
        self.grip_n = n0

    def step(self, dt_s: float, f_y_n: float | None, active: bool = True) -> float:
        """One period ``dt_s`` [s] with the filtered reaction ``f_y_n`` [N]; return N [N]."""
        p = self.params
        dt = _checks.positive("dt_s", dt_s, "s")
        if not active or f_y_n is None or not math.isfinite(f_y_n):
            return self.grip_n
        e = (f_y_n - p.reaction_n) / p.reaction_n
        u_lo, u_hi = math.log(p.n_floor_n), math.log(p.n_max_n)
        self._u_i = min(max(self._u_i + p.k_i_per_s * e * dt, u_lo), u_hi)
        self.grip_n = min(max(math.exp(self._u_i + p.k_p * e), p.n_floor_n), p.n_max_n)
        return self.grip_n


def slide_lengthens(l_m: float, l_d_m: float) -> bool:
    """Whether GS can take l [m] to l_d [m]: the weight only slides the rod out, l grows."""
    return l_d_m > l_m
