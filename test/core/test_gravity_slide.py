"""Gravity sliding GS (core/gravity_slide.py, issue 14 item 2): raising l by the rod's weight."""
import math

import pytest

from prehensile_push.core import Primitive, ProcessModel
from prehensile_push.core.gravity_slide import (
    SlideGrip, SlideGripParams, SlideTimeline, slide_lengthens, slide_start_grip_n,
)
from prehensile_push.core.planning import Plan, Unreachable, plan_primitives, plan_single
from prehensile_push.core.sequencer import plan_sequence
from prehensile_push.core.task_plan import HOLD, TaskPlan, TaskPlanParams

DEG = math.radians
MS = 1_000_000
WOOD_ROD_N = 0.01398 * 9.80665  # the 14 g wooden rod
HEAVY_ROD_N = 0.28 * 9.80665  # the gs_heavy_to_22cm scenario's


def test_the_heavy_rod_is_planned_gs_the_light_one_refused_with_the_floor():
    heavy = plan_primitives((0.16, 0.0), (0.22, 0.0), 0.21, rod_weight_n=HEAVY_ROD_N)
    assert isinstance(heavy, Plan) and heavy.primitives == (Primitive.GS,)
    assert heavy.steps[0].l_goal_m == 0.22
    light = plan_primitives((0.16, 0.0), (0.22, 0.0), 0.21, rod_weight_n=WOOD_ROD_N,
                            mu_grip_max=0.8)
    assert isinstance(light, Unreachable)
    assert "0.086 N" in light.reason and "under the gripper's floor 0.5 N" in light.reason
    unmeasured = plan_primitives((0.16, 0.0), (0.22, 0.0), 0.21, rod_weight_n=None)
    assert isinstance(unmeasured, Unreachable) and "not measured" in unmeasured.reason


def test_gs_needs_the_tip_to_stick():
    # outside the friction cone the tip would slide on the surface instead of the rod in the grasp
    result = plan_primitives((0.16, DEG(20.0)), (0.22, DEG(20.0)), 0.21, rod_weight_n=HEAVY_ROD_N)
    assert isinstance(result, Unreachable) and "tip to stick" in result.reason


def test_gs_needs_the_rod_upright():
    # inside the cone (α = 11.9°) the tip sticks, but a slipping grasp cannot hold it up at 5°
    result = plan_primitives((0.16, DEG(-5.0)), (0.22, DEG(-5.0)), 0.21,
                             rod_weight_n=HEAVY_ROD_N)
    assert isinstance(result, Unreachable) and "upright within 1.0°" in result.reason
    assert isinstance(plan_primitives((0.16, DEG(-1.5)), (0.22, DEG(-1.5)), 0.21,
                                      rod_weight_n=HEAVY_ROD_N), Unreachable)
    assert isinstance(plan_primitives((0.16, DEG(-0.9)), (0.22, DEG(-0.9)), 0.21,
                                      rod_weight_n=HEAVY_ROD_N), Plan)


def test_gs_only_raises_l_and_comes_before_the_pivots():
    assert slide_lengthens(0.16, 0.22) and not slide_lengthens(0.22, 0.16)
    assert isinstance(plan_single(Primitive.GS, (0.22, 0.0), (0.16, 0.0)), Unreachable)
    single = plan_single(Primitive.GS, (0.16, 0.01), (0.22, DEG(-30.0)))
    assert single.steps[0].l_goal_m == 0.22 and single.steps[0].theta_goal_rad == 0.01
    both = plan_primitives((0.16, 0.0), (0.22, DEG(5.0)), 0.21, rod_weight_n=HEAVY_ROD_N)
    assert both.steps[0].theta_goal_rad == 0.0  # the slide first, upright; then θ
    assert both.primitives == (Primitive.GS, Primitive.P2)
    sequence = plan_sequence((0.16, 0.0), (0.22, DEG(-40.0)), 0.21, rod_weight_n=HEAVY_ROD_N)
    assert isinstance(sequence, Plan) and sequence.primitives[0] is Primitive.GS
    assert isinstance(plan_sequence((0.16, 0.0), (0.22, DEG(-40.0)), 0.21,
                                    rod_weight_n=WOOD_ROD_N), Unreachable)


def test_the_timeline_unloads_holds_then_rises():
    line = SlideTimeline(unload_s=1.0, release_s=3.0, rise_m_per_s=0.01)
    x_dot, y_dot, f_d = line.set_point(0.5, DEG(-5.0))
    assert x_dot == 0.0 and y_dot < 0.0 and f_d == 0.75  # the reaction to 0.75 N
    assert line.set_point(2.0) == (0.0, 0.0, 0.0)  # the arm holds while the grip lets go
    assert line.set_point(4.0) == (0.0, 0.01, 0.0)
    # at θ < 0 the tip lies towards −x̂: away from it along the rod is +x̂ as the arm rises
    x_dot, y_dot, _ = line.set_point(4.0, DEG(-5.0))
    assert x_dot == pytest.approx(0.01 * math.tan(DEG(5.0))) and y_dot == 0.01
    with pytest.raises(ValueError, match="unload_m_per_s"):
        SlideTimeline(unload_m_per_s=0.01)


def test_the_start_grip_holds_at_the_lowest_plausible_friction():
    params = SlideGripParams()
    start = slide_start_grip_n(params, HEAVY_ROD_N, 0.0, 0.3)
    assert start == pytest.approx(HEAVY_ROD_N / 0.6)
    assert slide_start_grip_n(params, None, 0.0, 0.3) == params.n_max_n
    assert slide_start_grip_n(params, 1e-4, 0.0, 0.3) == params.n_floor_n


def test_the_grip_follows_the_reaction_and_holds_when_told_or_blind():
    grip = SlideGrip(SlideGripParams(reaction_n=1.25), 5.0)
    assert grip.step(0.02, 0.75) < 5.0  # the grip carries too much: lower it
    n = grip.grip_n
    assert grip.step(0.02, 2.0) > n  # too little: raise it
    n = grip.grip_n
    assert grip.step(0.02, 0.1, active=False) == n
    assert grip.step(0.02, float("nan")) == n and grip.step(0.02, None) == n
    for _ in range(10_000):
        grip.step(0.02, 0.0)  # the tip lifted off: down, but never below the floor
    assert grip.grip_n == 0.5


def _slide(weight_n: float, mu_g: float, seconds: float = 20.0):
    """A rod on the surface under a rising grasp: the grip carries min(W, 2·μ_g·N)."""
    params = SlideGripParams()
    grip = SlideGrip(params, slide_start_grip_n(params, weight_n, 0.0, 0.3))
    f_lag, gamma, dt, grips, reactions = 0.75, 3.0, 0.02, [], []
    for _ in range(int(seconds / dt)):
        reaction = max(weight_n - 2.0 * mu_g * grip.grip_n, 0.0)
        f_lag += gamma * dt * (reaction - f_lag)  # the grasp node's γ = 3 s⁻¹ filter
        grip.step(dt, f_lag)
        grips.append(grip.grip_n)
        reactions.append(reaction)
    return grips, reactions


@pytest.mark.parametrize("mu_g", [0.3, 0.8, 1.0])
def test_the_heavy_rod_slides_with_its_tip_on_the_surface(mu_g):
    grips, reactions = _slide(HEAVY_ROD_N, mu_g)
    assert reactions[-1] == pytest.approx(1.25, abs=0.02)  # the reference reaction
    assert min(grips) >= 0.5
    assert min(reactions[len(reactions) // 4:]) > 0.5  # once released the tip never lifts


def test_the_light_rod_cannot_slide_above_the_floor():
    grips, reactions = _slide(WOOD_ROD_N, 0.8)
    assert grips[-1] == 0.5 and reactions[-1] == 0.0  # its weight is carried at the floor


def test_task_plan_unloads_releases_rises_and_stops_at_l_d():
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1, rod_weight_n=HEAVY_ROD_N)
    task = TaskPlan((0.22, None))
    t = 0

    def feed(length, n=1):
        nonlocal t
        out = None
        for _ in range(n):
            out = task.update(t * MS, params, (length, 0.0, 1e-8), True, length)
            t += 10
        return out

    feed(0.16, 12)
    out = feed(0.16)
    assert task.phase == "executing" and task.current_step.primitive is Primitive.GS
    assert out.y_dot_d_m_per_s < 0.0 and out.f_d_y_n == 0.75  # unload
    assert task.process_model is ProcessModel.SLIDING  # the tip sticks, l grows
    assert feed(0.16, 150) == HOLD  # release: the arm holds (1.5 s of the 3 s)
    out = feed(0.16, 250)
    assert out.y_dot_d_m_per_s == 0.01 and task.phase == "executing"  # no stall: it rises
    length = 0.16
    while task.phase == "executing" and length < 0.23:
        length += 0.0001
        out = feed(length)
    assert task.phase == "done" and out == HOLD
    assert length == pytest.approx(0.22, abs=0.0006)  # the stop tolerance
