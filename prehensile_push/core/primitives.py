"""Motion primitives S, P1, P2, P1+2 (thesis 4.1–4.3, 5.3, Table 5.1); planning: planning.py.

Primitives (each moves one state variable, the other held):
  * S — sliding: push along the rod, the tip sticks, the rod slides in the grasp; changes l
    with θ ≈ const ≈ 0; only shortens: l_d < l (4.1).
  * P1 — pivoting by the normal force: |θ| grows, l fixed; needs |θ_d| > |θ|, same sign (4.2).
  * P2 — pivoting by surface friction (sideways gripper motion, the tip sticks): works while
    |θ| < α = atan μ_s (4.3) and can cross θ = 0.
  * P1+2 — P2 then P1 (5.3.3): sideways at 0.5 cm/s until θ passes the switch angle (30°) on the
    goal's side, then ẋ_d = 0.
  * G — gravity pivoting (beyond the thesis, issue 14): lifted off the surface, the grip loosened
    so that the rod's weight turns it towards hanging, |θ| falls; braked to a rate and stopped at
    θ_d (core/gravity.py). Needs the grasp above the rod's centre of mass.
  * GS — gravity sliding (beyond the thesis, issue 14): the tip on the surface inside the cone,
    the arm rises while the grip carries less than the rod's weight, so the weight slides it
    out of the grasp; only raises l (core/gravity_slide.py). Needs a rod heavy enough that the
    grip it slides at is above the gripper's floor (core/gravity.py gravity_slide_problem).

Sharpened applicability (static balance at the gripping point, METHOD.md), with the grip's
torsional limit τ_max(N) = μ_t·N^(1+γ): P1 pivots only if
l·f_y·(sin|θ| − μ_s·cos θ) > τ_max(N_min); P2 only if l·f_y·(μ_s·cos θ − sin|θ|) > τ_max(N_min);
S needs the push along the rod (≈ f_d,y) to exceed 2·μ_g·N_min (two fingertips) while the tip
sticks (|θ| < α). The planner does not use the two torque conditions: they need the grasp's
torsional friction μ_t, which is physical truth that no node is given. The conditions it uses
are |θ| > α (P1), |θ| < α (P2), |θ| < α (S), widened by ``angle_margin_rad`` around α
(METHOD.md's "with margin").
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import Enum

from . import _checks
from .estimator import ProcessModel
from .grasp import GraspParams
from .geometry import height_map

#: the primitives that move l (the rest move θ with l held)
MOVES_L = frozenset(("S", "GS"))


class Primitive(Enum):
    S = "S"
    P1 = "P1"
    P2 = "P2"
    P1_2 = "P1+2"
    G = "G"
    GS = "GS"

    @property
    def param_key(self) -> str:
        """The name as a parameter prefix (``P1+2`` → ``P1_2``: ROS names have no '+')."""
        return self.value.replace("+", "_")


def friction_cone_rad(mu_s: float) -> float:
    """Half-angle α = atan μ_s [rad] of the surface's friction cone (4.3)."""
    return math.atan(mu_s)


def beyond_friction_cone(theta_rad: float, mu_s: float) -> bool:
    """Whether the rod at θ [rad] lies outside the friction cone, |θ| > α.

    Its tip cannot stick, so a push pivots it under the normal force (P1's physics, 4.2).
    """
    return abs(theta_rad) > friction_cone_rad(mu_s)


@dataclass(frozen=True)
class PrimitiveParams:
    """Set points and gains of one primitive (Table 5.1 defaults via :func:`default_params`).

    x_dot_d_m_per_s: sideways speed |ẋ_d| [m/s] (its sign is chosen from the goal, see
    :func:`sideways_velocity`); y_dot_d_m_per_s: ẏ_d < 0 [m/s]; f_d_y_n: f_d,y > 0 [N];
    k_p_n_per_n [N/N], k_i_per_s [1/s]: grasp PI gains; n_min_n, n_max_n [N]: grip range
    (N_0 = N_max); beta_per_s: β [1/s]; gripper_to_normal_rad: gripper orientation w.r.t. the
    surface normal [rad] (about ẑ); switch_angle_rad: P1+2's hand-over angle |θ| [rad].
    """

    x_dot_d_m_per_s: float
    y_dot_d_m_per_s: float
    f_d_y_n: float
    k_p_n_per_n: float
    k_i_per_s: float
    n_min_n: float
    n_max_n: float
    beta_per_s: float = 0.75
    gripper_to_normal_rad: float = 0.0
    switch_angle_rad: float = math.radians(30.0)

    def __post_init__(self) -> None:
        _checks.non_negative("x_dot_d_m_per_s", self.x_dot_d_m_per_s, "m/s")
        _checks.positive("switch_angle_rad", self.switch_angle_rad, "rad")
        _checks.finite("gripper_to_normal_rad", self.gripper_to_normal_rad, "rad")
        self.grasp_params()  # validates f_d,y, ẏ_d, β, gains, N range

    def grasp_params(self) -> GraspParams:
        return GraspParams(
            f_d_y_n=self.f_d_y_n,
            y_dot_d_m_per_s=self.y_dot_d_m_per_s,
            beta_per_s=self.beta_per_s,
            k_p_n_per_n=self.k_p_n_per_n,
            k_i_per_s=self.k_i_per_s,
            n_min_n=self.n_min_n,
            n_max_n=self.n_max_n,
        )


_TABLE_5_1 = {
    Primitive.S: PrimitiveParams(0.0, -0.04, 4.0, 6.0, 15.0, 1.0, 50.0,
                                 gripper_to_normal_rad=math.radians(45.0)),
    Primitive.P1: PrimitiveParams(0.0, -0.02, 0.75, 300.0, 750.0, 5.0, 120.0),
    Primitive.P1_2: PrimitiveParams(0.005, -0.02, 0.75, 300.0, 750.0, 5.0, 120.0),
}
# P2 alone: P1+2's gains, ẋ_d 0.5 cm/s
_TABLE_5_1[Primitive.P2] = replace(_TABLE_5_1[Primitive.P1_2])
# G: estimates in contact with P1's set points, then turns off the surface (its brake's own
# settings: core/gravity.py GravityBrakeParams); N_min 0.5 N: the gripper's smallest grip
_TABLE_5_1[Primitive.G] = replace(_TABLE_5_1[Primitive.P1], n_min_n=0.5)
# GS: estimates with P1's set points too, then slides (core/gravity_slide.py SlideGripParams)
_TABLE_5_1[Primitive.GS] = replace(_TABLE_5_1[Primitive.G])


def default_params(primitive: Primitive) -> PrimitiveParams:
    """Table 5.1 (and 5.3's N ranges) for ``primitive``; P2 uses P1+2's values."""
    return _TABLE_5_1[Primitive(primitive)]


# -- running a primitive -----------------------------------------------------------------------


def sideways_velocity(theta_rad: float, theta_d_rad: float, speed_m_per_s: float) -> float:
    """Return P2's ẋ_d [m/s] that turns θ towards θ_d.

    With the tip stuck, θ = atan2(x_c − x_g, y_g) falls as x_g rises, so
    ẋ_d = −sign(θ_d − θ)·speed (thesis: +0.5 cm/s from θ > 0 to θ_d < 0).
    """
    d = (_checks.finite("theta_d_rad", theta_d_rad, "rad")
         - _checks.finite("theta_rad", theta_rad, "rad"))
    v = _checks.non_negative("speed_m_per_s", speed_m_per_s, "m/s")
    return 0.0 if d == 0.0 else -math.copysign(v, d)


class P12Switch:
    """P1+2's switching rule (5.3.3), for goals of either sign.

    ẋ_d = −sign(θ_d)·0.5 cm/s (P2 phase) until θ·sign(θ_d) ≥ switch angle (θ = −30° for
    θ_d < 0), then ẋ_d = 0 (P1 phase). The switch latches, so noise on θ̂ cannot toggle it back.
    """

    def __init__(self, params: PrimitiveParams, theta_d_rad: float) -> None:
        self.params = params
        self.theta_d_rad = _checks.finite("theta_d_rad", theta_d_rad, "rad")
        if self.theta_d_rad == 0.0:
            raise ValueError(
                "theta_d_rad must be non-zero for P1+2 (the goal's side sets the direction)")
        self.in_p1 = False

    def update(self, theta_rad: float) -> float:
        """Return ẋ_d [m/s] for the current θ [rad] (θ̂, or the gripping point's reading).

        The reading: ``StepRunning._pivot_reading`` in core/task_step.py.

        Afterwards :attr:`in_p1` tells the phase (:func:`process_model_for` turns it into the
        estimator's model).
        """
        side = math.copysign(1.0, self.theta_d_rad)
        if not self.in_p1 and (_checks.finite("theta_rad", theta_rad, "rad") * side
                               >= self.params.switch_angle_rad):
            self.in_p1 = True
        if self.in_p1:
            return 0.0
        return -side * self.params.x_dot_d_m_per_s


def tip_may_slide(primitive: Primitive | None) -> bool:
    """Whether the tip may move on the surface while ``primitive`` runs (None: no step).

    Not while l changes (S, GS): their rule keeps the tip stuck inside the cone, and l̂'s fast
    change moves the estimated contact point while it stays (the μ_s fit, core/friction.py,
    then counts no slip there). P2 and P1+2 may slip where the true cone is narrower than
    planned: that slip is how μ_s is learnt.
    """
    return primitive is None or Primitive(primitive).value not in MOVES_L


def process_model_for(
    primitive: Primitive, p1_phase: bool = False, theta_rad: float | None = None,
    mu_s: float | None = None,
) -> ProcessModel:
    """Return the estimator's process model while ``primitive`` runs (4.27–4.29).

    Decided here only. S and P2 keep the tip stuck on the surface (SLIDING, 4.28), P1 keeps l
    (PIVOTING, 4.29); P1+2 is SLIDING until it switches (``p1_phase``). Given θ̂ [rad] and μ_s,
    P2 and P1+2 are PIVOTING beyond the friction cone (|θ| > α = atan μ_s): the tip cannot
    stick, so the rod pivots under the normal force before P1+2's sideways motion stops at the
    thesis's −30°; the sliding model would let l̂ run off there (measured: 20 mm during the
    jump).
    """
    p = Primitive(primitive)
    if p is Primitive.G:  # lifting off: nothing touches (STATIC); turning: the weight's moment
        return ProcessModel.GRAVITY if p1_phase else ProcessModel.STATIC
    if p is Primitive.P1 or (p is Primitive.P1_2 and p1_phase):
        return ProcessModel.PIVOTING
    if p in (Primitive.P2, Primitive.P1_2) and theta_rad is not None and mu_s is not None \
            and beyond_friction_cone(theta_rad, mu_s):
        return ProcessModel.PIVOTING
    return ProcessModel.SLIDING


def goal_height(
    primitive: Primitive, l_hat_m: float, theta_hat_rad: float, l_d_m: float, theta_d_rad: float
) -> float:
    """Return ȳ_d [m] for the grasp controller (4.16, 4.20).

    S moves l with θ held, ȳ_d = g(l_d, θ̂); the pivots move θ with l held, ȳ_d = g(l̂, θ_d).
    """
    for name, v, unit in (("l_hat_m", l_hat_m, "m"), ("theta_hat_rad", theta_hat_rad, "rad"),
                          ("l_d_m", l_d_m, "m"), ("theta_d_rad", theta_d_rad, "rad")):
        _checks.finite(name, v, unit)
    if Primitive(primitive) is Primitive.S:
        return height_map(l_d_m, theta_hat_rad)
    return height_map(l_hat_m, theta_d_rad)


class PivotHeightTarget:
    """The height the grip law steers a pivot to, and whether the way there rises.

    The thesis's grip law (4.19) brakes a descent: every P1 and P1+2 of its experiments lowers
    the gripping point, h = l·cos θ. P2 turning |θ| down towards 0 lifts it instead, and there
    the same law holds the rigid grasp (below ȳ_d it reads "past the goal": f_r = f_d,y, which
    the admittance already holds, so e_f ≈ 0 and N stays at N_0 = N_max; measured: P2 from
    10.5° towards 5.9° at l 13.7 cm crept 0.08°/s at 120 N for 100 s). The way is fixed when the
    step starts (θ̂ then; its overshoot must brake, not release): P2 to θ_d on its side (or 0)
    with |θ_d| < |θ̂| rises to ȳ_d = g(l̂, θ_d); P2 across 0 to a goal above rises to the top,
    g(l̂, 0) = l̂, until θ̂ has crossed 0 and then descends to ȳ_d as the thesis's law does;
    everything else descends (S to g(l_d, θ̂), the pivots to g(l̂, θ_d): :func:`goal_height`).
    """

    def __init__(self, primitive: Primitive, theta_start_rad: float, theta_d_rad: float,
                 l_hat_m: float) -> None:
        self.primitive = Primitive(primitive)
        th = _checks.finite("theta_start_rad", theta_start_rad, "rad")
        th_d = _checks.finite("theta_d_rad", theta_d_rad, "rad")
        l_m = _checks.positive("l_hat_m", l_hat_m, "m")
        self.start_rad = th
        self.to_goal = self.primitive is Primitive.P2 and th * th_d >= 0.0 \
            and abs(th_d) < abs(th)  # (θ_d = 0: to the top)
        self.to_top = self.primitive is Primitive.P2 and th * th_d < 0.0 \
            and height_map(l_m, th_d) > height_map(l_m, th)

    def target(self, l_hat_m: float, theta_hat_rad: float, l_d_m: float,
               theta_d_rad: float) -> tuple[float, bool]:
        """Return (height [m], rising) for the estimate (l̂, θ̂) and the goal (l_d, θ_d)."""
        if self.to_top and theta_hat_rad * self.start_rad <= 0.0:
            self.to_top = False  # crossed 0: the descent to θ_d from here (latched)
        if self.to_top:
            return _checks.positive("l_hat_m", l_hat_m, "m"), True
        return goal_height(self.primitive, l_hat_m, theta_hat_rad, l_d_m, theta_d_rad), \
            self.to_goal


class Progress(Enum):
    RUNNING = "running"
    REACHED = "reached"
    OVERSHOOT = "overshoot"


def check_progress(
    primitive: Primitive,
    start: tuple[float, float],
    goal: tuple[float, float],
    current: tuple[float, float],
    l_tol_m: float = 0.002,
    theta_tol_rad: float = math.radians(1.0),
) -> Progress:
    """Check if the primitive's variable (l for S, θ for the pivots) reached the goal or passed it.

    ``start``, ``goal``, ``current`` are (l [m], θ [rad]). The planner should hold on REACHED and
    on OVERSHOOT (MEASURED.md: a loop left descending at the goal creeps).
    """
    idx, tol = (0, l_tol_m) if Primitive(primitive).value in MOVES_L else (1, theta_tol_rad)
    s, g, c = (_checks.finite(n, v[idx])
               for n, v in (("start", start), ("goal", goal), ("current", current)))
    remaining = math.copysign(1.0, g - s) * (g - c) if g != s else -abs(g - c)
    if abs(g - c) <= tol:
        return Progress.REACHED
    return Progress.OVERSHOOT if remaining < 0.0 else Progress.RUNNING
