"""Planning one primitive, and the applicability rules every plan uses (thesis 4.1–4.3, 5.3).

Each rule lives here once: direction (S only shortens l, P1 only raises |θ|), the friction cone
(P1 beyond it, P2 and S inside), the minimum clearance, the grasp's orientation (Table 5.1), and
the gravity rules' entry points (core/gravity.py, core/gravity_slide.py). `plan_primitives`
(one goal, `auto`) and the sequencer (core/sequencer.py, both goals) call the same functions; the
primitives themselves, their parameters and their progress are in core/primitives.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import _checks
from .gravity import gravity_pivot_problem, gravity_slide_problem
from .gravity_slide import slide_angle_problem, slide_lengthens
from .geometry import height_map
from .primitives import MOVES_L, Primitive, default_params, friction_cone_rad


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
