"""Motion primitives S, P1, P2, P1+2 (thesis 4.1–4.3, 5.3, Table 5.1) and the planner.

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
from .gravity import gravity_pivot_problem, gravity_slide_problem
from .gravity_slide import slide_angle_problem, slide_lengthens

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
        """Return ẋ_d [m/s] for the current θ̂ [rad].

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


# -- planning -------------------------------------------------------------------------------


@dataclass(frozen=True)
class PlanStep:
    """Run ``primitive`` until the rod reaches (l_goal_m [m], theta_goal_rad [rad])."""

    primitive: Primitive
    l_goal_m: float
    theta_goal_rad: float


@dataclass(frozen=True)
class Plan:
    steps: tuple[PlanStep, ...]
    reachable: bool = True

    @property
    def primitives(self) -> tuple[Primitive, ...]:
        return tuple(s.primitive for s in self.steps)


@dataclass(frozen=True)
class Unreachable:
    reason: str
    reachable: bool = False


def slide_shortens(l_m: float, l_d_m: float) -> bool:
    """Whether S can take l [m] to l_d [m]: sliding only shortens l (4.1)."""
    return l_d_m < l_m


def p1_raises(theta_rad: float, theta_d_rad: float) -> bool:
    """Whether θ_d [rad] lies in P1's direction from θ.

    P1 only raises |θ| on the same side (4.2).
    """
    return theta_rad * theta_d_rad > 0.0 and abs(theta_d_rad) > abs(theta_rad)


def p1_pivots(theta_rad: float, mu_s: float, angle_margin_rad: float = 0.0) -> bool:
    """Whether P1 can pivot the rod at θ [rad]: beyond the cone, |θ| > α + margin (4.2)."""
    return abs(theta_rad) > friction_cone_rad(mu_s) + angle_margin_rad


def p2_pivots(theta_rad: float, mu_s: float, angle_margin_rad: float = 0.0) -> bool:
    """Whether P2 (and S: the tip sticks) works at θ [rad]: |θ| < α − margin (4.3)."""
    return abs(theta_rad) < friction_cone_rad(mu_s) - angle_margin_rad


def clearance_problem(l_m: float, theta_rad: float, min_clearance_m: float | None) -> str | None:
    """Why the rod at (l [m], θ [rad]) puts the gripping point too low (None: it does not)."""
    if min_clearance_m is None or height_map(l_m, theta_rad) >= min_clearance_m:
        return None
    return (f"goal height l_d·cos θ_d = {height_map(l_m, theta_rad) * 100:.1f} cm is below the "
            f"minimum clearance {min_clearance_m * 100:.1f} cm")


def lengthen_problem(l_m: float, l_d_m: float, theta_rad: float, rod_weight_n: float | None,
                     mu_grip_max: float, gripper_floor_n: float, mu_s: float | None = None,
                     angle_margin_rad: float = 0.0) -> str | None:
    """Why no primitive raises l [m] to l_d [m] (None: gravity sliding GS can).

    S only shortens l, the pivots keep it; GS needs the rod heavy enough
    (:func:`~prehensile_push.core.gravity.gravity_slide_problem`), its tip sticking on the
    surface, |θ| < α − margin (``mu_s`` None: not checked), and the rod upright
    (:func:`~prehensile_push.core.gravity_slide.slide_angle_problem`).
    """
    slide = gravity_slide_problem(rod_weight_n, theta_rad, mu_grip_max, gripper_floor_n)
    if slide is None and mu_s is not None and not p2_pivots(theta_rad, mu_s, angle_margin_rad):
        slide = (f"sliding under gravity GS needs the tip to stick on the surface, |θ| < α = "
                 f"{math.degrees(friction_cone_rad(mu_s)):.1f}° (θ = "
                 f"{math.degrees(theta_rad):.1f}°)")
    slide = slide or slide_angle_problem(theta_rad)
    if slide is None:
        return None
    return (f"l_d = {l_d_m * 100:.1f} cm > l = {l_m * 100:.1f} cm: sliding S only shortens l "
            f"(4.1), the pivots keep it, and {slide}")


def orientation_problem(primitive: Primitive, gripper_vs_normal_rad: float | None,
                        tolerance_rad: float) -> str | None:
    """Why the grasp cannot run ``primitive`` (None: it can, or the orientation is unknown).

    Each primitive needs the gripper at its angle to the surface normal (Table 5.1,
    PrimitiveParams.gripper_to_normal_rad; S at 45° keeps the sliding rod off the palm); the
    grasp's orientation is an initial condition no primitive changes.
    """
    if gripper_vs_normal_rad is None:
        return None
    required = default_params(primitive).gripper_to_normal_rad
    if abs(gripper_vs_normal_rad - required) <= tolerance_rad:
        return None
    return (f"{Primitive(primitive).value} needs the gripper at {math.degrees(required):.0f}° "
            f"to the surface normal (Table 5.1); the grasp is at "
            f"{math.degrees(gripper_vs_normal_rad):.1f}° (tolerance "
            f"{math.degrees(tolerance_rad):.0f}°)")


def plan_single(
    primitive: Primitive, state: tuple[float, float], goal: tuple[float, float]
) -> Plan | Unreachable:
    """Return the one-step plan running ``primitive`` from ``state`` to ``goal`` (l [m], θ [rad]).

    The operator chose the primitive: only its direction is checked (S only shortens l, P1 only
    raises |θ| on the same side, P1+2 needs θ_d ≠ 0 for its side), not the friction cone that
    :func:`plan_primitives` weighs. S moves l with θ held, the pivots θ with l held.
    """
    p = Primitive(primitive)
    (l, th), (l_d, th_d) = state, goal
    if p is Primitive.S and not slide_shortens(l, l_d):
        return Unreachable(f"S only shortens l (l̂ = {l * 100:.1f} cm, l_d = {l_d * 100:.1f} cm)")
    if p is Primitive.GS and not slide_lengthens(l, l_d):
        return Unreachable(f"GS only raises l (l̂ = {l * 100:.1f} cm, l_d = {l_d * 100:.1f} cm)")
    if p is Primitive.P1 and not p1_raises(th, th_d):
        return Unreachable("P1 only increases |θ| on the same side "
                           f"(θ̂ = {math.degrees(th):.1f}°, θ_d = {math.degrees(th_d):.1f}°)")
    if p is Primitive.P1_2 and th_d == 0.0:
        return Unreachable("P1+2 needs θ_d ≠ 0")
    if p is Primitive.G:
        problem = gravity_pivot_problem(th, th_d, None)
        if problem:
            return Unreachable(problem)
    moves_l = p.value in MOVES_L
    return Plan((PlanStep(p, l_d if moves_l else l, th if moves_l else th_d),))


def plan_primitives(
    state: tuple[float, float],
    goal: tuple[float, float],
    mu_s: float,
    *,
    l_tol_m: float = 0.002,
    theta_tol_rad: float = math.radians(1.0),
    angle_margin_rad: float = 0.0,
    min_clearance_m: float | None = None,
    rod_weight_n: float | None = None,
    mu_grip_max: float = 1.0,
    gripper_floor_n: float = 0.5,
) -> Plan | Unreachable:
    """Plan the ordered primitives from ``state`` to ``goal``, or say why none can.

    ``state`` (l [m], θ [rad]), ``goal`` (l_d [m], θ_d [rad]), surface friction ``mu_s``;
    Unreachable with the reason.

    Order: l first (S works only near θ = 0, and no primitive brings |θ| back below α once it is
    above), then θ with l held. The angle conditions use ``angle_margin_rad`` [rad] around α;
    the sharpened conditions of METHOD.md (S: f_d,y > 2·μ_g·N_min; the pivots' torques against
    τ_max(N_min)) need the fingertips' μ_g and μ_t, which no node is told (module docstring).
    ``min_clearance_m``: reject goals whose gripping-point height l_d·cos θ_d [m] is below it.
    G (gravity) takes |θ| down on the same side where P2 cannot (outside the cone). Raising l
    needs sliding under gravity GS: planned where the rule allows it, else refused with its
    reason (:func:`lengthen_problem`: core.gravity.gravity_slide_problem from the measured
    ``rod_weight_n`` [N], the fingertips' highest plausible ``mu_grip_max`` and the gripper's
    smallest grip ``gripper_floor_n`` [N]; the tip sticking, |θ| < α − margin).
    """
    l_m = _checks.positive("l_m (state)", state[0], "m")
    th = _checks.finite("theta_rad (state)", state[1], "rad")
    l_d = _checks.positive("l_d_m (goal)", goal[0], "m")
    th_d = _checks.finite("theta_d_rad (goal)", goal[1], "rad")
    mu = _checks.non_negative("mu_s", mu_s)
    margin = _checks.non_negative("angle_margin_rad", angle_margin_rad, "rad")
    for name, v in (("theta_rad (state)", th), ("theta_d_rad (goal)", th_d)):
        if abs(v) >= math.pi / 2:
            raise ValueError(
                f"{name} must lie in (−90°, 90°) (rod above the surface), "
                f"got {math.degrees(v):.1f}°"
            )
    alpha = friction_cone_rad(mu)
    deg = math.degrees

    clearance = clearance_problem(l_d, th_d, min_clearance_m)
    if clearance:
        return Unreachable(clearance)

    def p1_ok(angle: float) -> bool:
        return p1_pivots(angle, mu, margin)

    def p2_ok(angle: float) -> bool:
        return p2_pivots(angle, mu, margin)

    steps: list[PlanStep] = []
    if abs(l_d - l_m) > l_tol_m:
        if not slide_shortens(l_m, l_d):
            problem = lengthen_problem(l_m, l_d, th, rod_weight_n, mu_grip_max,
                                       gripper_floor_n, mu, margin)
            if problem:
                return Unreachable(problem)
            steps.append(PlanStep(Primitive.GS, l_d, th))  # the weight slides it out
        elif not p2_ok(th):
            return Unreachable(
                "S needs the tip to stick under the push along the rod, "
                f"|θ| < α = {deg(alpha):.1f}°, but θ = {deg(th):.1f}°; no primitive brings |θ| "
                "back inside the friction cone"
            )
        else:
            steps.append(PlanStep(Primitive.S, l_d, th))
        l_m = l_d

    if abs(th_d - th) > theta_tol_rad:
        same_side = th * th_d > 0.0
        if p1_raises(th, th_d) and p1_ok(th):
            steps.append(PlanStep(Primitive.P1, l_m, th_d))  # (4.2)
        elif p2_ok(th) and p2_ok(th_d):
            steps.append(PlanStep(Primitive.P2, l_m, th_d))  # (4.3)
        elif p2_ok(th) and p1_ok(th_d) and (not same_side or abs(th_d) > abs(th)):
            steps.append(PlanStep(Primitive.P1_2, l_m, th_d))  # 5.3.3
        elif same_side and abs(th_d) < abs(th) and gravity_pivot_problem(th, th_d, None) is None:
            steps.append(PlanStep(Primitive.G, l_m, th_d))  # the weight turns it back
        elif same_side and abs(th_d) < abs(th):
            return Unreachable(
                f"|θ| must fall from {deg(abs(th)):.1f}° to {deg(abs(th_d)):.1f}°: P1 only raises "
                "|θ| (4.2) and P2 works only inside the friction cone "
                f"(|θ| < α = {deg(alpha):.1f}°, 4.3)"
            )
        elif not same_side and not p2_ok(th):
            return Unreachable(
                f"θ must cross 0 (from {deg(th):.1f}° to {deg(th_d):.1f}°), which only P2 does, "
                f"and P2 needs |θ| < α = {deg(alpha):.1f}° (4.3)"
            )
        elif not p1_ok(th) and not p2_ok(th):
            return Unreachable(
                f"at θ = {deg(th):.1f}° neither pivot primitive overcomes the grip's torsional "
                f"limit at N_min (|θ| ≈ α = {deg(alpha):.1f}°): the loop would stall at s = 0"
            )
        else:
            return Unreachable(
                f"θ_d = {deg(th_d):.1f}° lies where neither P1 nor P2 overcomes the grip's "
                f"torsional limit at N_min (around α = {deg(alpha):.1f}°)"
            )
    return Plan(tuple(steps))
