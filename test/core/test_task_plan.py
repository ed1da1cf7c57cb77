"""The task plan (core/task_plan.py): phases, stop rules and set points, without ROS."""
import math

import pytest

from prehensile_push.core import Primitive, ProcessModel, default_params
from prehensile_push.core.task_plan import HOLD, TaskPlan, TaskPlanParams

MS = 1_000_000  # ns
DEG = math.radians
HIGH = 0.15  # gripping point height [m], well above the clearance


def run(task, params, states, t0_ms=0, dt_ms=10, height=HIGH):
    """Feed (l, θ, σ) states at 100 Hz; return the last set point and the next time [ms]."""
    out, t = None, t0_ms
    for state in states:
        out = task.update(t * MS, params, state, True, height)
        t += dt_ms
    return out, t


def estimated(task, params, l_m=0.156, theta=DEG(-20.0)):
    """Take the task through a converged estimation (min_estimation_s = 0.1 s)."""
    return run(task, params, [(l_m, theta, 1e-8)] * 12)


def test_waits_for_a_goal_and_holds():
    task = TaskPlan()
    assert task.update(0, TaskPlanParams(primitive="P1"), None, False, HIGH) == HOLD
    assert task.phase == "waiting"
    assert task.set_goal((None, DEG(-45.0)))
    task.update(0, TaskPlanParams(primitive="P1"), None, False, HIGH)
    assert task.phase == "estimating" and task.start_ns == 0


def test_estimates_with_the_estimation_primitive_until_converged_long_enough():
    params = TaskPlanParams(primitive="auto", estimation_primitive="P1", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-45.0)))
    p1 = default_params(Primitive.P1)
    out, t = run(task, params, [(0.156, DEG(-20.0), 1e-3)] * 50)  # σ too large
    assert task.phase == "estimating"
    assert (out.y_dot_d_m_per_s, out.f_d_y_n) == (p1.y_dot_d_m_per_s, p1.f_d_y_n)
    out, t = run(task, params, [(0.156, DEG(-20.0), 1e-8)] * 10, t)  # 90 ms converged
    assert task.phase == "estimating"
    run(task, params, [(0.156, DEG(-20.0), 1e-8)] * 2, t)
    assert task.phase == "executing" and [s.primitive for s in task.plan] == [Primitive.P1]


def test_without_a_fresh_estimate_it_holds_and_says_why():
    task = TaskPlan((None, DEG(-45.0)))
    params = TaskPlanParams(primitive="P1")
    task.update(0, params, None, False, HIGH)
    out = task.update(10 * MS, params, (0.156, DEG(-20.0), 1e-8), False, HIGH)
    assert out.waiting_for == "estimate" and out.y_dot_d_m_per_s == 0.0


def test_none_estimates_then_ends():
    params = TaskPlanParams(primitive="none", min_estimation_s=0.1)
    task = TaskPlan()
    estimated(task, params)
    assert (task.phase, task.reason) == ("done", "estimated")


@pytest.mark.parametrize("primitive, goal, words", [
    ("P1", (None, DEG(-10.0)), "P1 only increases |θ|"),
    ("S", (0.20, None), "S only shortens l"),
    ("P1+2", (None, 0.0), "P1+2 needs θ_d ≠ 0"),
    ("auto", (None, DEG(30.0)), "which only P2 does"),
    ("G", (None, DEG(-30.0)), "only turns the rod towards hanging"),
])
def test_an_unreachable_goal_is_refused_before_moving(primitive, goal, words):
    params = TaskPlanParams(primitive=primitive, min_estimation_s=0.1)
    task = TaskPlan(goal)
    out, _ = estimated(task, params)
    assert task.phase == "failed" and task.reason.startswith("goal unreachable: ")
    assert words in task.reason and out == HOLD


def test_a_goal_already_met_ends_at_once():
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-20.0)))
    estimated(task, params)
    assert (task.phase, task.reason) == ("done", "already at the goal")


def test_p1_runs_to_the_stop_tolerance_with_the_pivoting_model():
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-45.0)))
    out, t = estimated(task, params)
    assert task.phase == "executing" and task.process_model is ProcessModel.PIVOTING
    assert out.x_dot_d_m_per_s == 0.0 and out.y_dot_d_m_per_s < 0.0
    angles = [DEG(-20.0 - k) for k in range(25)] + [DEG(-44.8)]
    out, _ = run(task, params, [(0.156, a, 1e-8) for a in angles], t)
    assert (task.phase, task.reason) == ("done", "goal reached") and out == HOLD
    assert task.process_model is ProcessModel.STATIC


def test_within_the_goal_tolerance_a_settled_variable_is_reached():
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1, settle_s=0.5)
    task = TaskPlan((None, DEG(-45.0)))
    _, t = estimated(task, params)
    _, t = run(task, params, [(0.156, DEG(-44.5), 1e-8)] * 50, t)  # 0.49 s: still running
    assert task.phase == "executing"
    run(task, params, [(0.156, DEG(-44.5), 1e-8)] * 2, t)
    assert (task.phase, task.reason) == ("done", "goal reached")


def test_overshoot_beyond_the_goal_tolerance_fails():
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-45.0)))
    _, t = estimated(task, params)
    run(task, params, [(0.156, DEG(-47.0), 1e-8)], t)
    assert task.phase == "failed" and task.reason.startswith("overshoot: P1 passed its goal")


def test_no_progress_for_the_stall_timeout_fails():
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1, stall_timeout_s=1.0,
                            stall_push_after_s=0.0)
    task = TaskPlan((None, DEG(-45.0)))
    _, t = estimated(task, params)
    _, t = run(task, params, [(0.156, DEG(-30.0), 1e-8)] * 100, t)
    assert task.phase == "executing"
    run(task, params, [(0.156, DEG(-30.0), 1e-8)] * 2, t)
    assert (task.phase, task.reason) == ("failed", "stalled: P1 made no progress for 1 s")


def test_a_stalled_pivot_pushes_harder_before_it_is_called_stalled():
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1, stall_timeout_s=1.0)
    task = TaskPlan((None, DEG(-45.0)))
    _, t = estimated(task, params)
    f_d = default_params(Primitive.P1).f_d_y_n
    pushes = []
    for _ in range(800):  # 8 s without θ̂ moving
        out, t = run(task, params, [(0.156, DEG(-30.0), 1e-8)], t)
        if task.phase != "executing":
            break
        pushes.append(out.f_d_y_n)
    # × 1.5 every 1.5 s up to × 4, then the stall timeout (1 s) runs out
    assert sorted(set(round(p / f_d, 4) for p in pushes)) == [1.0, 1.5, 2.25, 3.375, 4.0]
    assert (task.phase, task.reason) == ("failed", "stalled: P1 made no progress for 1 s")
    assert 0.99 <= len(pushes) * 0.01 - 4 * 1.5 <= 1.03
    # a gripping point descending by more than 0.5 mm per 1.5 s keeps the primitive's push,
    # whatever θ̂ does (a stuck rod leaves θ̂ to wander)
    task = TaskPlan((None, DEG(-45.0)))
    _, t = estimated(task, params)
    for i in range(300):
        out, t = run(task, params, [(0.156, DEG(-30.0), 1e-8)], t, height=HIGH - 4e-4 * i / 100)
    assert task.phase == "executing" and out.f_d_y_n == pytest.approx(f_d)
    # at the goal's height (g(l̂, θ_d), 4.16) the rod is held still on purpose: no harder push
    task = TaskPlan((None, DEG(-45.0)))
    _, t = estimated(task, params)
    out, _ = run(task, TaskPlanParams(primitive="P1", stop_on_estimate=False),
                 [(0.156, DEG(-44.0), 1e-8)] * 400, t, height=0.156 * math.cos(DEG(-45.0)))
    assert task.phase == "executing" and out.f_d_y_n == pytest.approx(f_d)


def test_p2_near_the_cone_edge_pushes_harder_until_the_gripping_point_rises():
    # P1+2 from 9° with α = 11.9° (μ_s 0.21): the tip slides instead of sticking (measured:
    # the gripper 15 cm along in 30 s, the rod still, the gripping point level)
    params = TaskPlanParams(primitive="P1+2", min_estimation_s=0.1, stall_timeout_s=20.0)
    task = TaskPlan((None, DEG(-45.0)))
    f_d = default_params(Primitive.P1_2).f_d_y_n
    _, t = estimated(task, params, theta=DEG(9.0))
    out, t = run(task, params, [(0.156, DEG(9.0), 1e-8)] * 320, t)  # level for 3.2 s
    assert out.f_d_y_n == pytest.approx(2.25 * f_d) and out.x_dot_d_m_per_s > 0.0
    # the rod turns towards 0: the gripping point rises (h = l·cos θ), the push stays
    rising = [(0.156, DEG(9.0 - 0.02 * i), 1e-8) for i in range(300)]
    heights = [HIGH + 0.156 * (math.cos(DEG(9.0 - 0.02 * i)) - math.cos(DEG(9.0)))
               for i in range(300)]
    for state, h in zip(rising, heights):
        out, t = run(task, params, [state], t, height=h)
    assert out.f_d_y_n == pytest.approx(2.25 * f_d)
    # through 0 the thesis's f_d,y again (the torque is large; a harder push speeds the jump
    # beyond the cone's far edge), and so in P1's phase after the switch
    out, t = run(task, params, [(0.156, DEG(-0.5), 1e-8)], t, height=heights[-1])
    assert out.f_d_y_n == pytest.approx(f_d) and not task.p1_phase
    out, _ = run(task, params, [(0.156, DEG(-31.0), 1e-8)], t, height=heights[-1])
    assert task.p1_phase and out.f_d_y_n == pytest.approx(f_d)


def test_p2_near_zero_keeps_its_push():
    # within half the cone's angle the rise is too small to tell a stall from a turn
    params = TaskPlanParams(primitive="P1+2", min_estimation_s=0.1, stall_timeout_s=20.0)
    task = TaskPlan((None, DEG(-45.0)))
    _, t = estimated(task, params, theta=DEG(4.0))
    out, _ = run(task, params, [(0.156, DEG(4.0), 1e-8)] * 400, t)
    assert out.f_d_y_n == pytest.approx(default_params(Primitive.P1_2).f_d_y_n)


@pytest.mark.parametrize("l_m, reference_m, factor", [
    (0.06, 0.156, 0.156 / 0.06),  # after S in a sequence: the thesis's moment about the grasp
    (0.03, 0.156, 4.0),  # at most stall_push_max_factor
    (0.20, 0.156, 1.0),  # longer than the thesis's grasp: Table 5.1's 0.75 N
    (0.06, 0.0, 1.0),  # 0: never
])
def test_p2_in_a_short_grasp_pushes_with_the_thesis_moment_about_the_grasp(
        l_m, reference_m, factor):
    # measured: at l 5.9 cm and 0.75 N the tip slid along with the gripper for 34 s (the rod
    # turned 0.5°); at 0.156/0.059 × 0.75 N it turned through 0 in 2 s
    params = TaskPlanParams(primitive="P1+2", min_estimation_s=0.1, stall_timeout_s=20.0,
                            pivot_reference_l_m=reference_m)
    task = TaskPlan((None, DEG(-45.0)))
    f_d = default_params(Primitive.P1_2).f_d_y_n
    _, t = estimated(task, params, l_m=l_m, theta=DEG(2.0))
    out, t = run(task, params, [(l_m, DEG(2.0), 1e-8)] * 50, t)
    assert out.f_d_y_n == pytest.approx(factor * f_d) and out.x_dot_d_m_per_s > 0.0
    # the step's start l̂, not each update's: a noisy l̂ leaves the push where it was
    out, t = run(task, params, [(2.0 * l_m, DEG(1.0), 1e-8)], t)
    assert out.f_d_y_n == pytest.approx(factor * f_d)
    # P1's phase after the switch: the thesis's f_d,y (P1 has its own stall rule)
    out, _ = run(task, params, [(l_m, DEG(-31.0), 1e-8)], t)
    assert task.p1_phase and out.f_d_y_n == pytest.approx(f_d)


def test_s_alone_stops_when_it_pivots_the_rod_out_of_the_friction_cone():
    params = TaskPlanParams(primitive="S", min_estimation_s=0.1)
    task = TaskPlan((0.10, None))
    _, t = estimated(task, params, theta=DEG(2.0))
    run(task, params, [(0.150, DEG(2.0 + 0.1 * i), 1e-8) for i in range(150)], t)
    assert task.phase == "failed" and task.reason.startswith("S turned the rod out of the "
                                                             "friction cone: θ̂ 2.0° → 16.9°")


def test_the_height_reading_of_theta_cancels_the_surface_offset_and_l_error():
    from prehensile_push.core.geometry import angle_from_height_change
    l_true, offset = 0.157, 0.002  # the published surface 2 mm low: every height reads 2 mm more
    h = [l_true * math.cos(DEG(a)) + offset for a in (8.0, -17.0, -30.0)]
    for height, angle in ((h[1], 17.0), (h[2], 30.0)):
        by_height = math.degrees(angle_from_height_change(DEG(8.0), h[0], height))
        assert by_height == pytest.approx(angle, abs=0.3)
    assert angle_from_height_change(DEG(8.0), h[0], h[0] * 1.02) == 0.0  # clipped, not NaN
    with pytest.raises(ValueError, match="height0_m"):
        angle_from_height_change(0.0, 0.0, 0.1)


def test_p12_switches_on_the_gripping_point_s_descent_when_the_estimate_trails():
    # beyond the cone's far edge the rod jumps; θ̂ stays near 0 in the sliding model while the
    # gripping point falls (measured: θ̂ −5° → +1°, the rod −16° → −52°)
    params = TaskPlanParams(primitive="P1+2", min_estimation_s=0.1, stall_timeout_s=20.0)
    task = TaskPlan((None, DEG(-45.0)))
    l_m = 0.156
    h0 = l_m * math.cos(DEG(3.0))
    _, t = run(task, params, [(l_m, DEG(3.0), 1e-8)] * 12, height=h0)  # estimated, started
    # θ̂ on the start side: the height is not read for the switch (a fall there is the rod
    # turning away: the test above)
    out, t = run(task, params, [(l_m, DEG(2.0), 1e-8)] * 5, t, height=l_m * math.cos(DEG(7.0)))
    assert not task.p1_phase and out.x_dot_d_m_per_s > 0.0
    out, t = run(task, params, [(l_m, DEG(-1.0), 1e-8)] * 5, t, height=h0)  # through 0
    assert not task.p1_phase and task.process_model is ProcessModel.SLIDING
    out, t = run(task, params, [(l_m, DEG(-1.0), 1e-8)], t, height=l_m * math.cos(DEG(20.0)))
    assert not task.p1_phase and task.process_model is ProcessModel.PIVOTING  # beyond α
    out, _ = run(task, params, [(l_m, DEG(1.0), 1e-8)], t, height=l_m * math.cos(DEG(33.0)))
    assert task.p1_phase and out.x_dot_d_m_per_s == 0.0


def test_p2_that_turns_the_rod_away_on_its_start_side_stops_and_says_so():
    # pushed near the cone's edge the rod can pass it on its start side; θ̂ does not see it
    # (measured: θ̂ 8–10° while the rod went from 9° to 70°), the gripping point's fall does
    params = TaskPlanParams(primitive="P1+2", min_estimation_s=0.1, stall_timeout_s=20.0)
    task = TaskPlan((None, DEG(-45.0)))
    l_m = 0.156
    h0 = l_m * math.cos(DEG(9.0))
    _, t = run(task, params, [(l_m, DEG(9.0), 1e-8)] * 12, height=h0)
    _, t = run(task, params, [(l_m, DEG(9.0), 1e-8)] * 5, t, height=l_m * math.cos(DEG(13.0)))
    assert task.phase == "executing"  # inside 5° of the start: not yet
    # 5° and more past the start but only 4 mm lower: the harder push's compliance alone can
    # lower the gripping point 2 mm (measured), so not yet either
    _, t = run(task, params, [(l_m, DEG(9.0), 1e-8)] * 5, t, height=h0 - 0.004)
    assert task.phase == "executing"
    out, _ = run(task, params, [(l_m, DEG(9.0), 1e-8)], t, height=l_m * math.cos(DEG(18.0)))
    assert task.phase == "failed" and out == HOLD
    assert task.reason.startswith("P1+2 turned the rod away on its start side")
    assert "|θ| ≈ 18° from 9.0°" in task.reason and "only G brings it back" in task.reason


def test_timeout_and_clearance_end_the_task():
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1, timeout_s=0.5)
    task = TaskPlan((None, DEG(-45.0)))
    run(task, params, [(0.156, DEG(-20.0), 1e-3)] * 60)
    assert (task.phase, task.reason) == ("failed", "timeout after 0 s")
    task = TaskPlan((None, DEG(-45.0)))
    run(task, TaskPlanParams(primitive="P1"), [(0.156, DEG(-20.0), 1e-3)] * 3, height=0.02)
    assert task.phase == "failed" and "minimum clearance (2.0 cm" in task.reason


def test_p12_moves_sideways_then_switches():
    params = TaskPlanParams(primitive="P1+2", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-45.0)))
    out, t = estimated(task, params, theta=DEG(5.0))
    assert out.x_dot_d_m_per_s == pytest.approx(0.005) and not task.p1_phase
    out, _ = run(task, params, [(0.156, DEG(-31.0), 1e-8)], t)
    assert out.x_dot_d_m_per_s == 0.0 and task.p1_phase
    assert task.process_model is ProcessModel.PIVOTING


def test_auto_runs_its_steps_in_order():
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.10, DEG(-45.0)))
    _, t = estimated(task, params, theta=DEG(-5.0))
    assert [s.primitive for s in task.plan] == [Primitive.S, Primitive.P1_2]
    assert task.active_primitive(params) is Primitive.S
    _, t = run(task, params, [(0.1001, DEG(-5.0), 1e-8)], t)  # S reached: estimate again
    assert task.phase == "estimating" and task.active_primitive(params) is Primitive.P1
    _, t = run(task, params, [(0.1001, DEG(-5.0), 1e-8)] * 12, t)  # then on to P1+2
    assert task.step_index == 1 and task.active_primitive(params) is Primitive.P1_2


def test_a_goal_is_ignored_while_running_and_restarts_after_the_end():
    params = TaskPlanParams(primitive="none", min_estimation_s=0.1)
    task = TaskPlan()
    task.update(0, params, None, False, HIGH)
    assert task.phase == "estimating" and not task.set_goal((None, DEG(-45.0)))
    estimated(task, params)
    assert task.phase == "done" and task.set_goal((None, DEG(-45.0)))
    assert (task.phase, task.reason, task.plan) == ("estimating", "", [])


def test_params_refuse_unknown_primitives():
    with pytest.raises(ValueError, match="primitive"):
        TaskPlanParams(primitive="P3")
    with pytest.raises(ValueError, match="estimation_primitive"):
        TaskPlanParams(estimation_primitive="auto")


def test_without_the_estimate_stop_the_plan_runs_past_the_goal_until_its_timeout():
    """stop_on_estimate=False: reaching θ_d on the estimate ends nothing; the timeout does."""
    import math as _math
    from prehensile_push.core.task_plan import TaskPlan, TaskPlanParams
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.0, stop_on_estimate=False,
                            timeout_s=5.0)
    plan = TaskPlan((None, _math.radians(-45.0)))
    state = (0.156, _math.radians(-5.0), 1e-9)  # P1 turns θ further from 0 on its side
    t = 0
    for _ in range(50):  # converge the estimation, start executing
        plan.update(t, params, state, True, 0.15)
        t += 10_000_000
    assert plan.phase == "executing"
    at_goal = (0.156, _math.radians(-45.0), 1e-9)
    for _ in range(100):
        out = plan.update(t, params, at_goal, True, 0.12)
        t += 10_000_000
    assert plan.phase == "executing" and out.y_dot_d_m_per_s < 0.0  # still pivoting
    while t < 6_000_000_000:
        plan.update(t, params, at_goal, True, 0.12)
        t += 10_000_000
    assert plan.phase == "failed" and "timeout" in plan.reason


@pytest.mark.parametrize("primitive, grasp_deg, refused", [
    ("S", 45.0, False), ("S", 0.0, True), ("P1", 0.0, False), ("P1", 45.0, True),
    ("P1", 8.0, False), ("P1+2", -30.0, True)])
def test_refuses_a_primitive_the_grasps_orientation_cannot_run(primitive, grasp_deg, refused):
    """Table 5.1: S runs with the gripper at 45° to the normal, the pivots at 0° (± 10°)."""
    params = TaskPlanParams(primitive=primitive, min_estimation_s=0.1)
    goal = (0.10, None) if primitive == "S" else (None, DEG(-45.0))
    task = TaskPlan(goal)
    t = 0
    for _ in range(12):
        task.update(t * MS, params, (0.156, DEG(-20.0), 1e-8), True, HIGH, DEG(grasp_deg))
        t += 10
    if refused:
        assert task.phase == "failed" and task.reason.startswith("refused: ")
        assert f"{primitive} needs the gripper at" in task.reason and task.plan == []
    else:
        assert task.phase == "executing", task.reason


def test_gripper_orientation_is_the_inverse_of_the_simulators_grasp():
    """TaskFrame.gripper_vs_normal_rad reads back the angle sim_bridge's gripper is set to."""
    import numpy as np

    from prehensile_push.core import TaskFrame
    from sim_bridge.floats import rot
    from sim_bridge.task_frame import gripper_quaternion
    surface_q = np.array([0.0, math.sin(0.02), 0.0, math.cos(0.02)])  # a tilted table
    for angle_deg in (-45.0, 0.0, 30.0, 45.0):
        R = rot(gripper_quaternion(surface_q, DEG(angle_deg), 0.3))
        frame = TaskFrame.from_surface(np.zeros(3), surface_q, R[:, 1])
        assert math.degrees(frame.gripper_vs_normal_rad(R[:, 0])) == pytest.approx(angle_deg)


def _executing_p1(params):
    task = TaskPlan((None, DEG(-45.0)))
    task.update(0, params, None, False, HIGH)
    _out, t = estimated(task, params)
    assert task.phase == "executing"
    return task, t


def test_an_estimate_lost_mid_task_is_not_trusted_when_it_returns():
    """A restarted estimator starts from its prior: estimate again, then plan from there."""
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1)
    task, t = _executing_p1(params)
    for _ in range(100):  # 1 s without an estimate
        out = task.update(t * MS, params, None, False, HIGH)
        t += 10
    assert task.phase == "executing" and out.waiting_for == "estimate"
    p1 = default_params(Primitive.P1)
    out = task.update(t * MS, params, (0.20, DEG(5.0), 1e-2), True, HIGH)  # a fresh prior
    assert task.phase == "estimating" and task.reestimations == 1
    assert "re-estimating" in task.reason and "1.0 s" in task.reason
    assert (out.y_dot_d_m_per_s, out.f_d_y_n) == (p1.y_dot_d_m_per_s, p1.f_d_y_n)
    assert task.process_model is ProcessModel.STATIC
    run(task, params, [(0.156, DEG(-30.0), 1e-8)] * 12, t + 10)  # converged again
    assert task.phase == "executing" and task.plan[0].primitive is Primitive.P1


def test_a_short_gap_in_the_estimate_does_not_restart_the_task():
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1)
    task, t = _executing_p1(params)
    for _ in range(20):  # 0.2 s: below reestimate_after_gap_s
        task.update(t * MS, params, None, False, HIGH)
        t += 10
    task.update(t * MS, params, (0.156, DEG(-20.5), 1e-8), True, HIGH)
    assert task.phase == "executing" and task.reestimations == 0


def test_a_clock_that_goes_back_mid_task_means_estimating_again():
    """The clock source restarted (a new simulated world): nothing measured before holds."""
    params = TaskPlanParams(primitive="P1", min_estimation_s=0.1, timeout_s=5.0)
    task, t = _executing_p1(params)  # started at 0
    _out, t = run(task, params, [(0.156, DEG(-20.5), 1e-8)] * 280, t)  # on to 2.92 s
    task.update((t - 60) * MS, params, (0.156, DEG(-20.5), 1e-8), True, HIGH)  # a reordering
    assert task.phase == "executing"
    task.update(10 * MS, params, (0.156, DEG(-20.5), 1e-8), True, HIGH)  # back by 2.9 s
    assert task.phase == "estimating" and "clock went back 2.9 s" in task.reason
    # the timeout keeps counting across the jump: 5 s after the task began
    task.update(1900 * MS, params, (0.156, DEG(-20.5), 1e-8), True, HIGH)
    assert task.phase != "failed"
    task.update(2150 * MS, params, (0.156, DEG(-20.5), 1e-8), True, HIGH)
    assert task.phase == "failed" and task.reason.startswith("timeout")


@pytest.mark.parametrize("factor", [0.5, 1.0])
def test_the_estimation_presses_at_two_levels(factor):
    """f_d,y and factor × f_d,y in turn, each for the period, from each round's start."""
    params = TaskPlanParams(primitive="P1", estimation_low_press_factor=factor,
                            estimation_press_period_s=1.0)
    task = TaskPlan((None, DEG(-45.0)))
    f_d = default_params(Primitive.P1).f_d_y_n
    presses = [task.update(t * 10 * MS, params, (0.156, DEG(-20.0), 1e-3), True, HIGH).f_d_y_n
               for t in range(400)]  # 4 s, σ not converged
    assert task.phase == "estimating"
    # the first step starts the estimation (HOLD), its clock at the second (10 ms)
    assert presses[1:101] == [f_d] * 100 and presses[201:301] == [f_d] * 100
    assert presses[101:201] == [f_d * factor] * 100 and presses[301:] == [f_d * factor] * 99
