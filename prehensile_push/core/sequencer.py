"""Plans from any start (issue 14 item 3; thesis 6.2): sequences of S, P1, P2, P1+2 and G.

The thesis constrains its starts so that its primitives reach the goal ("we constraint our
initial conditions such that its possible to reach the desired object pose", 6.2). Here both l_d
and θ_d are given and the start is any grasped (l̂, θ̂): a breadth-first search over short
sequences in which every step passes its primitive's applicability rules, each kept in one place
(core.planning: direction, friction cone, clearance, the grasp's orientation; core.gravity: G).

What each primitive can do (the search's moves; α = atan μ_s, m the cone margin):
  * S: l down to l_d with θ held, only inside the cone, |θ| < α − m (4.1), and in a sequence
    only within a fraction f of it, |θ| ≤ f·(α − m) (TaskPlanParams.slide_cone_fraction);
  * P1: |θ| up on its side, from beyond the cone, |θ| > α + m (4.2);
  * P2: inside the cone, either side, through 0 (4.3);
  * P1+2: from inside the cone to beyond it, on either side (5.3.3);
  * G: |θ| down on its side, off the surface (core/gravity.py).
So from beyond the cone the only way back in is G: a shorter l from there is G into the cone, S,
then a pivot out to θ_d. (P1 cannot bring the rod to "an intermediate θ where S works": it only
raises |θ|, and S needs |θ| < α.)

Surface primitives first: G is planned only where no sequence of S, P1, P2 and P1+2 reaches the
goal, because its turn does not yet meet its accuracy target (README "Gravity pivoting (G)":
the turns overshoot). An intermediate angle is aimed at ±w, w = (α − m)/2, the middle of the
cone's half: S and P2 work there, and a turn that overshoots towards 0 still lands inside.
The task plan re-plans after each primitive from the new estimate, so only the first step of a
plan is ever run as planned.
"""
from __future__ import annotations

import math

from . import _checks
from .gravity import gravity_pivot_problem
from .planning import (
    Plan, PlanStep, Unreachable, clearance_problem, lengthen_problem, orientation_problem,
    p1_pivots, p1_raises, p2_pivots, slide_shortens,
)
from .primitives import Primitive, friction_cone_rad

SURFACE = (Primitive.S, Primitive.P1, Primitive.P2, Primitive.P1_2)
#: no start needs more than G, S and a pivot out (module docstring); one spare step
MAX_STEPS = 4


def step_problem(
    primitive: Primitive,
    state: tuple[float, float],
    target: tuple[float, float],
    mu_s: float,
    *,
    angle_margin_rad: float = 0.0,
    min_clearance_m: float | None = None,
    gripper_vs_normal_rad: float | None = None,
    orientation_tolerance_rad: float = math.radians(10.0),
    slide_cone_fraction: float = 1.0,
) -> str | None:
    """Why ``primitive`` cannot take the rod from ``state`` to ``target`` (None: it can).

    States are (l [m], θ [rad]); μ_s the surface's friction; the grasp's orientation against
    the normal [rad] (None: unknown, not checked) with its tolerance [rad]; S only where
    |θ| ≤ ``slide_cone_fraction`` × (α − margin) (1: anywhere the tip sticks, 4.1).
    """
    p = Primitive(primitive)
    (l_m, th), (l_t, th_t) = state, target
    deg, m = math.degrees, angle_margin_rad
    problem = orientation_problem(p, gripper_vs_normal_rad, orientation_tolerance_rad)
    if problem:
        return problem
    if p is Primitive.S:
        if th_t != th:
            return "S holds θ"
        if not slide_shortens(l_m, l_t):
            return "S only shortens l (4.1)"
        if not p2_pivots(th, mu_s, m):
            return (f"S needs the tip to stick, |θ| < α = {deg(friction_cone_rad(mu_s)):.1f}° "
                    f"(θ = {deg(th):.1f}°)")
        bound = slide_cone_fraction * (friction_cone_rad(mu_s) - m)
        if abs(th) > bound + 1e-12:
            return (f"S slides only within {slide_cone_fraction:g} of the friction cone, "
                    f"|θ| ≤ {deg(bound):.1f}° (θ = {deg(th):.1f}°)")
    elif l_t != l_m:
        return f"{p.value} holds l"
    elif p is Primitive.P1 and not (p1_raises(th, th_t) and p1_pivots(th, mu_s, m)):
        return "P1 only raises |θ| on its side, from beyond the friction cone (4.2)"
    elif p is Primitive.P2 and not (p2_pivots(th, mu_s, m) and p2_pivots(th_t, mu_s, m)):
        return "P2 works only inside the friction cone (4.3)"
    elif p is Primitive.P1_2 and not (p2_pivots(th, mu_s, m) and p1_pivots(th_t, mu_s, m)
                                      and (th * th_t < 0.0 or abs(th_t) > abs(th))):
        return "P1+2 goes from inside the friction cone to beyond it (5.3.3)"
    elif p is Primitive.G:
        problem = gravity_pivot_problem(th, th_t, None)
        if problem:
            return problem
    return clearance_problem(l_t, th_t, min_clearance_m)


def _moves(primitive: Primitive, state: tuple[float, float], goal: tuple[float, float],
           waypoint_rad: float, l_tol_m: float,
           theta_tol_rad: float) -> list[tuple[float, float]]:
    """Return the targets a step of ``primitive`` may aim at from ``state``: the goal's, or ±w.

    P2 may also aim at 0, where S slides if its band (``slide_cone_fraction``) is narrower than
    w; G does not: it turns the rod towards hanging and overshoots towards 0 (module docstring).
    """
    (l_m, th), (l_d, th_d) = state, goal
    if primitive is Primitive.S:
        return [(l_d, th)] if abs(l_m - l_d) > l_tol_m else []
    angles = (th_d, waypoint_rad, -waypoint_rad) + ((0.0,) if primitive is Primitive.P2 else ())
    return [(l_m, a) for a in dict.fromkeys(angles) if abs(a - th) > theta_tol_rad]


def _search(state, goal, allowed, rules: dict, mu_s: float, l_tol_m: float,
            theta_tol_rad: float, waypoint_rad: float) -> tuple[PlanStep, ...] | None:
    """Breadth-first: the shortest sequence of ``allowed`` primitives (None: none reaches)."""
    def at_goal(s):
        return abs(s[0] - goal[0]) <= l_tol_m and abs(s[1] - goal[1]) <= theta_tol_rad

    if at_goal(state):
        return ()
    frontier, seen = [(state, ())], {state}
    for _ in range(MAX_STEPS):
        nxt = []
        for s, steps in frontier:
            for p in allowed:
                for t in _moves(p, s, goal, waypoint_rad, l_tol_m, theta_tol_rad):
                    if t in seen or step_problem(p, s, t, mu_s, **rules) is not None:
                        continue
                    path = steps + (PlanStep(p, t[0], t[1]),)
                    if at_goal(t):
                        return path
                    seen.add(t)
                    nxt.append((t, path))
        frontier = nxt
    return None


def plan_sequence(
    state: tuple[float, float],
    goal: tuple[float, float],
    mu_s: float,
    *,
    l_tol_m: float = 0.002,
    theta_tol_rad: float = math.radians(1.0),
    angle_margin_rad: float = 0.0,
    min_clearance_m: float | None = None,
    gripper_vs_normal_rad: float | None = None,
    orientation_tolerance_rad: float = math.radians(10.0),
    use_gravity: bool = True,
    rod_weight_n: float | None = None,
    mu_grip_max: float = 1.0,
    gripper_floor_n: float = 0.5,
    gravity_problem: str | None = None,
    slide_cone_fraction: float = 1.0,
) -> Plan | Unreachable:
    """Plan a sequence from ``state`` to ``goal`` (both (l [m], θ [rad])), or say why none can.

    ``use_gravity`` False keeps G out of the sequences, and so does ``gravity_problem``: why G
    cannot work in this grasp, as measured (:func:`~prehensile_push.core.gravity.
    turned_away_in_contact`), named in the verdict; ``rod_weight_n`` [N], ``mu_grip_max``,
    ``gripper_floor_n`` [N] go to the gravity-sliding rule of a longer l_d (as in
    :func:`~prehensile_push.core.planning.plan_primitives`); the rest as :func:`step_problem`.
    """
    fraction = _checks.finite("slide_cone_fraction", slide_cone_fraction)
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"slide_cone_fraction must lie in [0, 1], got {fraction}")
    l_m = _checks.positive("l_m (state)", state[0], "m")
    th = _checks.finite("theta_rad (state)", state[1], "rad")
    l_d = _checks.positive("l_d_m (goal)", goal[0], "m")
    th_d = _checks.finite("theta_d_rad (goal)", goal[1], "rad")
    _checks.non_negative("mu_s", mu_s)
    margin = _checks.non_negative("angle_margin_rad", angle_margin_rad, "rad")
    for name, v in (("theta_rad (state)", th), ("theta_d_rad (goal)", th_d)):
        if abs(v) >= math.pi / 2:
            raise ValueError(f"{name} must lie in (−90°, 90°) (rod above the surface), "
                             f"got {math.degrees(v):.1f}°")
    problem = clearance_problem(l_d, th_d, min_clearance_m)
    if problem:
        return Unreachable(problem)
    first: tuple[PlanStep, ...] = ()
    if l_d > l_m + l_tol_m:  # only the weight raises l (GS), first: it needs the tip to stick
        problem = lengthen_problem(l_m, l_d, th, rod_weight_n, mu_grip_max, gripper_floor_n,
                                   mu_s, margin)
        if problem:
            return Unreachable(problem)
        first, l_m = (PlanStep(Primitive.GS, l_d, th),), l_d
    rules = dict(angle_margin_rad=margin, min_clearance_m=min_clearance_m,
                 gripper_vs_normal_rad=gripper_vs_normal_rad,
                 orientation_tolerance_rad=orientation_tolerance_rad,
                 slide_cone_fraction=fraction)
    waypoint = 0.5 * max(friction_cone_rad(mu_s) - margin, 0.0)
    use_gravity = use_gravity and gravity_problem is None
    for allowed in (SURFACE, SURFACE + (Primitive.G,)) if use_gravity else (SURFACE,):
        steps = _search((l_m, th), (l_d, th_d), allowed, rules, mu_s, l_tol_m, theta_tol_rad,
                        waypoint)
        if steps is not None:
            return Plan(first + steps)
    return Unreachable(_verdict((l_m, th), (l_d, th_d), mu_s, l_tol_m, theta_tol_rad,
                                use_gravity, rules, gravity_problem))


def _verdict(state, goal, mu_s: float, l_tol_m: float, theta_tol_rad: float,
             use_gravity: bool, rules: dict, gravity_problem: str | None = None) -> str:
    """Return why no sequence reaches ``goal``: the first rule that blocks every one."""
    (l_m, th), (l_d, th_d) = state, goal
    deg, margin = math.degrees, rules["angle_margin_rad"]
    grasp, tol = rules["gripper_vs_normal_rad"], rules["orientation_tolerance_rad"]
    if l_d < l_m - l_tol_m:
        problem = orientation_problem(Primitive.S, grasp, tol)
        if problem:
            return f"l must shorten, which only S does, and {problem}"
    pivots = (Primitive.P1, Primitive.P2, Primitive.P1_2) + ((Primitive.G,) if use_gravity else ())
    blocked = [orientation_problem(p, grasp, tol) for p in pivots]
    if abs(th_d - th) > theta_tol_rad and all(blocked):
        return f"θ must move, which only the pivots do, and {blocked[0]}"
    alpha = friction_cone_rad(mu_s)
    if not p1_pivots(th_d, mu_s, margin) and not p2_pivots(th_d, mu_s, margin):
        return (f"θ_d = {deg(th_d):.1f}° lies at the friction cone's edge (α = {deg(alpha):.1f}° "
                f"± {deg(margin):.1f}°) where neither pivot overcomes the grip's torsional limit"
                + (" and G comes only from larger |θ| on its side" if use_gravity else ""))
    if not use_gravity and not p2_pivots(th, mu_s, margin) and (
            l_d < l_m - l_tol_m or th * th_d < 0.0 or abs(th_d) < abs(th)):
        return (f"from θ = {deg(th):.1f}°, outside the friction cone (α = {deg(alpha):.1f}°), "
                "only G (gravity) brings |θ| back, and "
                + (gravity_problem or "G is not used in sequences here"))
    return (f"no sequence of up to {MAX_STEPS} of S, P1, P2, P1+2"
            + (", G" if use_gravity else "") + f" reaches (l_d, θ_d) = ({l_d * 100:.1f} cm, "
            f"{deg(th_d):.1f}°) from ({l_m * 100:.1f} cm, {deg(th):.1f}°)"
            + (f" ({gravity_problem})" if gravity_problem else ""))


def l_within_estimate(l_hat_m: float, l_d_m: float, band_m: float) -> float:
    """Return the l to plan from: l_d where it lies above l̂ by at most ``band_m`` [m], else l̂.

    Only a longer l_d is moved: a shorter one is what S does, by the measured descent, and is
    planned as it is; a longer one would need GS (the weight), which the 14 g rod cannot use,
    while the estimate itself cannot tell it from l̂.
    """
    if math.isfinite(band_m) and band_m > 0.0 and l_hat_m < l_d_m <= l_hat_m + band_m:
        return l_d_m
    return l_hat_m


def plan_task_sequence(params, state: tuple[float, float], goal: tuple[float, float],
                       gripper_vs_normal_rad: float | None,
                       l_sigma_m: float = 0.0,
                       gravity_problem: str | None = None) -> Plan | Unreachable:
    """Run :func:`plan_sequence` with the task plan's settings (a TaskPlanParams).

    ``l_sigma_m``: l̂'s standard deviation [m]; an l_d above l̂ by at most
    ``params.l_goal_sigmas`` of it is planned as reached in l (:func:`l_within_estimate`);
    ``gravity_problem``: why G cannot work in this grasp, as the task measured it (or None).
    Bad input gives its reason as an Unreachable: a node must not crash on it.
    """
    state = (l_within_estimate(state[0], goal[0], params.l_goal_sigmas * l_sigma_m), state[1])
    try:
        return plan_sequence(
            state, goal, params.surface_mu, l_tol_m=params.tolerance_l_m,
            theta_tol_rad=params.tolerance_theta_rad, angle_margin_rad=params.cone_margin_rad,
            min_clearance_m=params.min_clearance_m, gripper_vs_normal_rad=gripper_vs_normal_rad,
            orientation_tolerance_rad=params.orientation_tolerance_rad,
            use_gravity=params.sequence_gravity, rod_weight_n=params.rod_weight_n,
            mu_grip_max=params.mu_grip_max, gripper_floor_n=params.gripper_floor_n,
            gravity_problem=gravity_problem, slide_cone_fraction=params.slide_cone_fraction)
    except ValueError as exc:
        return Unreachable(str(exc))
