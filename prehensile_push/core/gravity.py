"""Gravity as a second pusher (issue 14, item 2): gravity pivoting G and gravity sliding.

Off the surface a rod held away from its centre of mass turns towards hanging under its own
weight when the grip is loosened (Viña et al., "In-hand manipulation using gravity and controlled
slip", IROS 2015: the grip force sets the slip; here a rate loop on the measured angle sets the
grip). The same task frame as the rest of the method (ŷ the surface normal, so gravity is −ŷ on a
level table; θ the angle of the rod from −ŷ; REP 103, SI units, angles in radians).

Weight moment. With W the rod's weight [N] and d [m] the signed distance from the gripping point
to its centre of mass along the rod towards its lower tip (d > 0: held above the centre of mass),
the weight's moment about the gripping point, with the sign of τ = r_x·f_y − r_y·f_x (4.24), is

    τ_w(θ) = −k·sin θ,   k = W·d  [N·m]                                             (G1)

so for k > 0 it turns θ towards 0 (hanging). The wrist compensation (Kubus) removes the payload's
weight as calibrated, with the rod at its start angle θ_c: what remains on the compensated wrist
torque while the rod turns in the grasp is τ_c = −k·(sin θ − sin θ_c), which, referenced to the
torque τ₀ measured when the rod was at the known θ₀ (the contact estimate before lifting off),
gives the angle

    sin θ = sin θ₀ − (τ_c − τ₀)/k                                                     (G2)

k is measured, not given: the start-up calibration's payload moment about the grasp axis at the
gripping point is −k·sin θ_c (the gripper's own weight acts along the tool axis through the
gripping point when the gripper is square to the surface, so it adds none about ẑ), and θ_c = θ₀
is the contact estimate (the grasp stays rigid until G loosens it).

Not dropping. The rod leaves the grasp along its axis when its weight's component there,
W·cos θ, exceeds the fingertips' friction 2·μ_g·N. The static hold is N_s = W·|cos θ|/(2·μ_g);
the brake never commands less than ``hold_margin`` × N_s with μ_g at a conservative lower
bound (W measured as the calibrated payload minus the gripper's own mass). Sliding under gravity
(raising l) needs the grip *below* W·cos θ/(2·μ_g) while the torque still holds: possible only
where that is above the gripper's smallest commandable grip.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import _checks

#: a G turn whose θ̂ moves this far [rad] from its start away from θ_d is stopped
#: (:func:`turned_away`)
AWAY_BAND_RAD = math.radians(10.0)
AWAY_HOLD_S = 0.06  # ... for this long [s]
#: the touch after a stopped turn confirms a fall away when |θ̂| grew this much [rad]
#: (:func:`turned_away_in_contact`)
AWAY_CONFIRM_RAD = math.radians(5.0)

STANDARD_GRAVITY_M_S2 = 9.80665


def weight_moment_nm(k_nm: float, theta_rad: float) -> float:
    """Return the weight's moment τ_w = −k·sin θ [N·m] about the gripping point (G1)."""
    return -_checks.finite("k_nm", k_nm, "N·m") * math.sin(_checks.finite("theta_rad", theta_rad))


def moment_coefficient_nm(payload_moment_z_nm: float, theta_cal_rad: float,
                          min_angle_rad: float = math.radians(5.0)) -> float:
    """Return k = W·d [N·m] from the calibrated payload moment about ẑ and the rod's angle then.

    ``payload_moment_z_nm`` is −k·sin θ_c (module docstring). Near θ_c = 0 the rod's weight
    has no lever and k is not observable: ValueError below ``min_angle_rad``.
    """
    tau = _checks.finite("payload_moment_z_nm", payload_moment_z_nm, "N·m")
    theta = _checks.finite("theta_cal_rad", theta_cal_rad, "rad")
    if abs(theta) < min_angle_rad:
        raise ValueError(f"k is not observable at θ = {math.degrees(theta):.1f}° (|θ| < "
                         f"{math.degrees(min_angle_rad):.0f}°: the weight has no lever)")
    return -tau / math.sin(theta)


def static_hold_grip_n(weight_n: float, theta_rad: float, mu_grip: float) -> float:
    """Return N_s = W·|cos θ|/(2·μ_g) [N], the grip that holds the rod against sliding out."""
    w = _checks.non_negative("weight_n", weight_n, "N")
    mu = _checks.positive("mu_grip", mu_grip)
    return w * abs(math.cos(_checks.finite("theta_rad", theta_rad, "rad"))) / (2.0 * mu)


@dataclass(frozen=True)
class GravityAngle:
    """θ̂ [rad] from the weight's moment, its variance [rad²]; ``saturated``: |sin θ| hit 1."""

    theta_rad: float
    variance_rad2: float
    saturated: bool


class GravityAngleEstimator:
    """θ off the surface from the compensated wrist torque at the gripping point (G2).

    ``k_nm``: W·d [N·m]; ``theta0_rad``: the rod's angle when the reference torque ``tau0_nm``
    [N·m] was measured; ``torque_sigma_nm``: σ of the filtered torque [N·m];
    ``k_relative_sigma``: relative σ of k (the calibration's).
    """

    def __init__(self, k_nm: float, theta0_rad: float, tau0_nm: float,
                 torque_sigma_nm: float = 2e-4, k_relative_sigma: float = 0.05) -> None:
        self.k = _checks.finite("k_nm", k_nm, "N·m")
        if abs(self.k) < 1e-9:
            raise ValueError("k_nm must be non-zero (held at the centre of mass: no lever)")
        self.theta0 = _checks.finite("theta0_rad", theta0_rad, "rad")
        self.tau0 = _checks.finite("tau0_nm", tau0_nm, "N·m")
        self.sigma_tau = _checks.non_negative("torque_sigma_nm", torque_sigma_nm, "N·m")
        self.k_rel = _checks.non_negative("k_relative_sigma", k_relative_sigma)

    def angle(self, tau_nm: float) -> GravityAngle:
        """Return θ̂ for the compensated torque ``tau_nm`` [N·m] at the gripping point."""
        delta = (_checks.finite("tau_nm", tau_nm, "N·m") - self.tau0) / self.k
        s = math.sin(self.theta0) - delta
        saturated = abs(s) >= 1.0
        s = max(-0.999999, min(0.999999, s))
        theta = math.asin(s)
        cos_t = math.cos(theta)
        var_s = (self.sigma_tau / self.k) ** 2 + (self.k_rel * delta) ** 2
        return GravityAngle(theta, var_s / (cos_t * cos_t), saturated)


@dataclass(frozen=True)
class GravityBrakeParams:
    """The G brake: a rate loop on θ̂ that sets the grip (log-domain PI).

    rate_max_rad_per_s: the turning rate it asks for far from the goal [rad/s]; beta_per_s: the
    rate reference β·|θ_d − θ̂| near it [1/s]; k_p, k_i [1/s]: gains on the rate error
    normalised by rate_max, acting on ln N (the grip spans 120 N to a few N: equal relative
    steps); rate_filter_s: time constant of the rate estimate [s]; n_floor_n, n_max_n: grip range
    [N] (the floor is raised to the static hold, :func:`brake_floor_n`); stop_band_rad: within
    this of θ_d the brake clamps to N_max (the stop); away_band_rad: θ̂ this far past the
    turn's start *away* from θ_d clamps it too (:class:`TurnAwayWatch`).
    """

    rate_max_rad_per_s: float = math.radians(4.0)
    beta_per_s: float = 0.6
    k_p: float = 0.6
    k_i_per_s: float = 1.2
    rate_filter_s: float = 0.08
    n_floor_n: float = 0.5
    n_max_n: float = 120.0
    stop_band_rad: float = math.radians(0.3)
    away_band_rad: float = AWAY_BAND_RAD

    def __post_init__(self) -> None:
        _checks.positive("rate_max_rad_per_s", self.rate_max_rad_per_s, "rad/s")
        _checks.positive("beta_per_s", self.beta_per_s, "1/s")
        _checks.non_negative("k_p", self.k_p)
        _checks.non_negative("k_i_per_s", self.k_i_per_s, "1/s")
        _checks.positive("rate_filter_s", self.rate_filter_s, "s")
        lo = _checks.positive("n_floor_n", self.n_floor_n, "N")
        if _checks.finite("n_max_n", self.n_max_n, "N") <= lo:
            raise ValueError(f"n_max_n ({self.n_max_n} N) must be > n_floor_n ({lo} N)")
        _checks.non_negative("stop_band_rad", self.stop_band_rad, "rad")
        _checks.positive("away_band_rad", self.away_band_rad, "rad")


def turned_away(start_rad: float, theta_rad: float, theta_d_rad: float,
                band_rad: float = AWAY_BAND_RAD) -> bool:
    """Whether θ̂ lies more than ``band_rad`` from the turn's start away from θ_d."""
    toward = math.copysign(1.0, theta_d_rad - start_rad)
    return toward * (theta_rad - start_rad) < -band_rad


class TurnAwayWatch:
    """Tell a G turn that goes the wrong way: θ̂ past the band for ``hold_s`` without a break.

    Held below its centre of mass the rod falls the other way when the grip loosens (measured:
    from −40° it passed −90° in 0.3 s once the brake reached its floor, and slid 10 cm in the
    grasp); no node knows the rod's length, so the turn itself is the first evidence. 10° and
    0.06 s (three of the brake's steps): a still rod's off-surface θ̂ (k at its prior) moved
    5.2° from its start at 120 N, and of the 14 G turns a 5° band stopped in the random-goals
    evaluation 5 were on rods held above the centre of mass (10°: 3 of 10; session 28); the
    fall took 0.15 s to pass 5°, 0.3 s to pass 45°. The grasp controller's brake and the
    planner use this one rule.
    """

    def __init__(self, band_rad: float = AWAY_BAND_RAD, hold_s: float = AWAY_HOLD_S) -> None:
        self.band_rad = _checks.positive("band_rad", band_rad, "rad")
        self.hold_s = _checks.non_negative("hold_s", hold_s, "s")
        self.start_rad: float | None = None
        self._away_since_s: float | None = None
        self.away = False  # latched: the turn went the wrong way

    def update(self, t_s: float, theta_rad: float, theta_d_rad: float) -> bool:
        """Feed θ̂ [rad] at time ``t_s`` [s]; the first call sets the start. Returns ``away``."""
        if self.start_rad is None:
            self.start_rad = theta_rad
        if self.away:
            return True
        if not turned_away(self.start_rad, theta_rad, theta_d_rad, self.band_rad):
            self._away_since_s = None
            return False
        if self._away_since_s is None:
            self._away_since_s = t_s
        self.away = t_s - self._away_since_s >= self.hold_s - 1e-9  # (float time)
        return self.away


def turned_away_in_contact(before_rad: float, after_rad: float,
                           threshold_rad: float = AWAY_CONFIRM_RAD) -> str | None:
    """Why G cannot work in this grasp, from the contact estimates around a turn (None: it can).

    A stopped turn (:class:`TurnAwayWatch`) is read off the surface, where θ̂ comes from the
    weight's moment and can err by that much (3 of the 10 stops in session 28's evaluation were
    rods held above the centre of mass); the touch after it measures θ in contact. Held below
    its centre of mass the rod went away from hanging, |θ| up by more than ``threshold_rad``;
    anything else was the off-surface estimate's error. 5°: the contact θ̂ errs 1–3° after a
    touch, and at 1° a rod held above the centre of mass read −42.7° → −43.9° and was taken for
    one below it (session 29's evaluation); the 4 true falls it stopped grew |θ̂| by 6.6–39°.
    """
    before = _checks.finite("before_rad", before_rad, "rad")
    after = _checks.finite("after_rad", after_rad, "rad")
    threshold = _checks.non_negative("threshold_rad", threshold_rad, "rad")
    if after * before < 0.0 or abs(after) - abs(before) <= threshold:
        return None  # towards hanging (or through it), or not moved: not the weight's fault
    deg = math.degrees
    return (f"G turned this rod away from hanging (measured in contact: θ̂ {deg(before):.1f}° → "
            f"{deg(after):.1f}°): it is held below its centre of mass")


def brake_floor_n(gripper_floor_n: float, weight_n: float | None, theta_rad: float,
                  mu_grip_min: float, hold_margin: float) -> float:
    """Return the lowest grip [N] the brake may command.

    max(gripper floor, hold_margin × N_s) with N_s = W·|cos θ|/(2·μ_g,min), the static hold at
    the fingertips' lowest plausible friction; ``weight_n`` None (not measured): the floor is
    the gripper's own.
    """
    floor = _checks.positive("gripper_floor_n", gripper_floor_n, "N")
    if weight_n is None:
        return floor
    margin = _checks.positive("hold_margin", hold_margin)
    return max(floor, margin * static_hold_grip_n(weight_n, theta_rad, mu_grip_min))


@dataclass(frozen=True)
class BrakeOutput:
    """grip_n [N]; rate_rad_per_s: estimated dθ/dt; reference_rad_per_s; stopped: at θ_d."""

    grip_n: float
    rate_rad_per_s: float
    reference_rad_per_s: float
    stopped: bool


class GravityBrake:
    """Loosen the grip until the rod turns at the reference rate; clamp it at θ_d.

    ln N = u_i + k_p·e,  u_i += k_i·e·Δt,  e = (ω_towards − ω_ref)/ω_max: turning too fast
    (e > 0) raises the grip. Starts at N_0 (the rigid grasp). Anti-windup: u_i stays within
    [ln N_floor, ln N_max].
    """

    def __init__(self, params: GravityBrakeParams, n_0_n: float | None = None) -> None:
        self.params = params
        n0 = params.n_max_n if n_0_n is None else min(max(n_0_n, params.n_floor_n),
                                                      params.n_max_n)
        self._u_i = math.log(n0)
        self._theta: float | None = None
        self._rate = 0.0
        self.stopped = False
        self.grip_n = n0
        self._start_direction: float | None = None
        self._time_s = 0.0
        self._away = TurnAwayWatch(params.away_band_rad)

    @property
    def turned_away(self) -> bool:
        """Whether θ̂ went the wrong way (as a rod held below its centre of mass turns)."""
        return self._away.away

    def step(self, dt_s: float, theta_rad: float, theta_d_rad: float,
             floor_n: float | None = None) -> BrakeOutput:
        """One period ``dt_s`` [s] with the estimate θ̂ and the goal θ_d [rad].

        ``floor_n``: the static-hold floor of now (:func:`brake_floor_n`; None: the params').
        """
        p = self.params
        dt = _checks.positive("dt_s", dt_s, "s")
        theta = _checks.finite("theta_rad", theta_rad, "rad")
        goal = _checks.finite("theta_d_rad", theta_d_rad, "rad")
        lo = max(p.n_floor_n, p.n_floor_n if floor_n is None else floor_n)
        lo = min(lo, p.n_max_n)
        if self._theta is not None:
            a = dt / (p.rate_filter_s + dt)
            self._rate += a * ((theta - self._theta) / dt - self._rate)
        self._theta = theta
        error = goal - theta
        direction = math.copysign(1.0, error) if error else 0.0
        reference = min(p.rate_max_rad_per_s, p.beta_per_s * abs(error))
        if self._start_direction is None:
            self._start_direction = direction
        self._time_s += dt
        away = not self.stopped and self._away.update(self._time_s, theta, goal)
        # within the band, past the goal (the error changed sign), or turned away: the stop
        if self.stopped or away or self._start_direction * error <= p.stop_band_rad:
            self.stopped = True
            self._u_i = math.log(p.n_max_n)
            self.grip_n = p.n_max_n
            return BrakeOutput(p.n_max_n, self._rate, 0.0, True)
        towards = direction * self._rate
        e = (towards - reference) / p.rate_max_rad_per_s
        u_lo, u_hi = math.log(lo), math.log(p.n_max_n)
        u_i = min(max(self._u_i + p.k_i_per_s * e * dt, u_lo), u_hi)
        u = u_i + p.k_p * e
        self._u_i = u_i
        self.grip_n = min(max(math.exp(u), lo), p.n_max_n)
        return BrakeOutput(self.grip_n, self._rate, direction * reference, False)


# -- applicability --------------------------------------------------------------------------


def gravity_pivot_problem(theta_rad: float, theta_d_rad: float, k_nm: float | None) -> str | None:
    """Why G cannot take θ to θ_d (None: it can).

    The weight turns the rod towards hanging only: θ_d on the same side as θ, |θ_d| < |θ|, and
    the grasp above the centre of mass (k > 0; k None: not measured yet, not checked).
    """
    th = _checks.finite("theta_rad", theta_rad, "rad")
    th_d = _checks.finite("theta_d_rad", theta_d_rad, "rad")
    deg = math.degrees
    if k_nm is not None and k_nm <= 0.0:
        return (f"G needs the grasp above the rod's centre of mass (weight moment k = "
                f"{k_nm * 1e3:.2f} mN·m ≤ 0): the weight would turn the rod away from hanging")
    if th * th_d < 0.0 or abs(th_d) >= abs(th):
        return (f"G (gravity) only turns the rod towards hanging: |θ| must fall on the same "
                f"side (θ̂ = {deg(th):.1f}°, θ_d = {deg(th_d):.1f}°)")
    return None


def gravity_slide_problem(weight_n: float | None, theta_rad: float, mu_grip_max: float,
                          gripper_floor_n: float) -> str | None:
    """Why sliding under gravity (raising l) cannot work (None: it can).

    The rod slides out along its axis only below N = W·|cos θ|/(2·μ_g); with μ_g at its highest
    plausible value that grip must lie above the gripper's smallest commandable grip.
    """
    if weight_n is None:
        return "gravity sliding needs the rod's weight (not measured: no calibration yet)"
    need = static_hold_grip_n(weight_n, theta_rad, mu_grip_max)
    floor = _checks.positive("gripper_floor_n", gripper_floor_n, "N")
    if need <= floor:
        return (f"sliding under gravity needs a grip below W·cos θ/(2·μ_g) = {need:.3f} N "
                f"(W = {weight_n:.3f} N, μ_g ≤ {mu_grip_max:g}), under the gripper's floor "
                f"{floor:g} N")
    return None


# The estimate while G runs (G2 over a whole round, G3 pooled over the rounds): off_surface.py
