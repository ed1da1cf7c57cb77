"""Plans from any start (core/sequencer.py; issue 14 item 3): the sequences and the verdicts."""
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prehensile_push.core import Primitive, plan_primitives
from prehensile_push.core.sequencer import plan_sequence, step_problem
from prehensile_push.core.task_plan import TaskPlan, TaskPlanParams

D = math.radians
MU_S = 0.21  # α ≈ 11.9°
MS = 1_000_000  # ns
S, P1, P2, P12, G = Primitive.S, Primitive.P1, Primitive.P2, Primitive.P1_2, Primitive.G


def kinds(plan):
    return plan.primitives


@pytest.mark.parametrize("start, goal, expected", [
    ((0.156, D(2)), (0.10, D(-45)), (S, P12)),  # the thesis's pair: S, then P1+2 through 0
    ((0.156, D(-5)), (0.10, D(-20)), (S, P12)),  # same side, out of the cone
    ((0.156, D(-14)), (0.156, D(-40)), (P1,)),  # P1 alone
    ((0.156, D(8)), (0.12, D(-6)), (S, P2)),  # inside the cone on both ends
    ((0.156, D(-20)), (0.156, D(-20.5)), ()),  # already there
])
def test_surface_sequences_where_the_thesis_planned_them(start, goal, expected):
    assert kinds(plan_sequence(start, goal, MU_S)) == expected


@pytest.mark.parametrize("start, goal, expected", [
    # beyond the cone, l must shorten: G back into the cone (its middle), S, P1+2 out again
    ((0.156, D(-30)), (0.10, D(-45)), (G, S, P12)),
    ((0.156, D(-30)), (0.156, D(40)), (G, P12)),  # across 0 from beyond the cone
    ((0.156, D(-30)), (0.156, D(-15)), (G,)),  # |θ| down on its side
    ((0.156, D(-30)), (0.12, D(-5)), (G, S)),  # G straight to θ_d inside the cone, then S
])
def test_g_only_where_no_surface_sequence_reaches(start, goal, expected):
    plan = plan_sequence(start, goal, MU_S)
    assert kinds(plan) == expected
    refused = plan_sequence(start, goal, MU_S, use_gravity=False)
    assert not refused.reachable and "only G" in refused.reason
    g = plan.steps[0]
    if len(plan.steps) > 1 and plan.steps[1].primitive is S:
        # the intermediate angle lies inside the cone, where S works
        assert abs(g.theta_goal_rad) < math.atan(MU_S)


def test_the_intermediate_angle_is_the_middle_of_the_cones_half_on_the_rods_side():
    plan = plan_sequence((0.156, D(-30)), (0.10, D(-45)), MU_S, angle_margin_rad=D(2.0))
    assert plan.steps[0].theta_goal_rad == pytest.approx(-0.5 * (math.atan(MU_S) - D(2.0)))
    assert [s.l_goal_m for s in plan.steps] == [0.156, 0.10, 0.10]


@pytest.mark.parametrize("grasp_deg, tolerance_deg, goal, words", [
    (0.0, 10.0, (0.10, D(-45)), "l must shorten, which only S does, and S needs the gripper at "
                                "45°"),
    (45.0, 10.0, (0.156, D(-45)), "θ must move, which only the pivots do, and P1 needs the "
                                  "gripper at 0°"),
    (45.0, 10.0, (0.10, D(-45)), "θ must move"),  # S alone cannot turn it
])
def test_the_grasps_orientation_is_a_fixed_initial_condition(
        grasp_deg, tolerance_deg, goal, words):
    res = plan_sequence((0.156, D(2)), goal, MU_S, gripper_vs_normal_rad=D(grasp_deg),
                        orientation_tolerance_rad=D(tolerance_deg))
    assert not res.reachable and words in res.reason


def test_at_45_degrees_s_alone_runs_and_a_wide_tolerance_lets_one_grasp_run_both():
    res = plan_sequence((0.156, D(2)), (0.10, D(2.5)), MU_S, gripper_vs_normal_rad=D(45))
    assert kinds(res) == (S,)
    res = plan_sequence((0.156, D(2)), (0.10, D(-45)), MU_S, gripper_vs_normal_rad=0.0,
                        orientation_tolerance_rad=D(45))
    assert kinds(res) == (S, P12)


@pytest.mark.parametrize("start, goal, kw, words", [
    ((0.10, 0.0), (0.15, D(-30)), {}, "sliding S only shortens l"),
    ((0.156, D(-20)), (0.156, D(-85)), {"min_clearance_m": 0.02}, "clearance"),
    # θ_d on the cone's edge with a margin: neither pivot; G only from larger |θ| on its side
    ((0.156, D(2)), (0.156, math.atan(MU_S)), {"angle_margin_rad": D(2)}, "cone's edge"),
])
def test_unreachable_goals_say_why(start, goal, kw, words):
    res = plan_sequence(start, goal, MU_S, **kw)
    assert not res.reachable and words in res.reason


def test_in_a_sequence_s_slides_only_within_a_fraction_of_the_cone():
    # random goals, draw 7: (13.7 cm, 10.6°) to (5.7 cm, −7.1°), near the edge (α 11.9°)
    start, goal = (0.137, D(10.6)), (0.057, D(-7.1))
    assert kinds(plan_sequence(start, goal, MU_S)) == (S, P2)  # the whole cone: S first
    plan = plan_sequence(start, goal, MU_S, slide_cone_fraction=0.6)
    assert kinds(plan) == (P2, S)  # across 0 to θ_d, inside 0.6 of the cone, then S there
    assert plan.steps[1].theta_goal_rad == pytest.approx(D(-7.1))
    why = step_problem(S, start, (0.057, D(10.6)), MU_S, slide_cone_fraction=0.6)
    assert why.startswith("S slides only within 0.6 of the friction cone, |θ| ≤ 7.1°")
    # a goal S cannot take from beyond the band: the pivot aims at 0 first
    plan = plan_sequence((0.137, D(10.6)), (0.06, D(10.6)), MU_S, slide_cone_fraction=0.25)
    assert kinds(plan) == (P2, S, P2) and plan.steps[0].theta_goal_rad == 0.0
    with pytest.raises(ValueError, match="slide_cone_fraction"):
        plan_sequence(start, goal, MU_S, slide_cone_fraction=1.5)


def test_the_cones_edge_is_reached_by_g_from_beyond_it():
    edge = -math.atan(MU_S)
    plan = plan_sequence((0.156, D(-30)), (0.156, edge), MU_S, angle_margin_rad=D(2))
    assert kinds(plan) == (G,)


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="goal"):
        plan_sequence((0.156, 0.0), (0.1, D(95)), MU_S)
    with pytest.raises(ValueError, match="mu_s"):
        plan_sequence((0.156, 0.0), (0.1, 0.0), float("nan"))


def _steps_are_applicable(start, plan, mu, margin):
    state = start
    for step in plan.steps:
        target = (step.l_goal_m, step.theta_goal_rad)
        assert step_problem(step.primitive, state, target, mu, angle_margin_rad=margin) is None
        state = target
    return state


@settings(max_examples=300, deadline=None)
@given(st.floats(0.05, 0.3), st.floats(-1.4, 1.4), st.floats(0.05, 0.3), st.floats(-1.4, 1.4),
       st.floats(0.05, 1.0), st.sampled_from([0.0, D(2.0)]))
def test_every_sequence_passes_each_rule_and_extends_the_one_shot_planner(
        l_m, th, l_d, th_d, mu, margin):
    res = plan_sequence((l_m, th), (l_d, th_d), mu, angle_margin_rad=margin)
    old = plan_primitives((l_m, th), (l_d, th_d), mu, angle_margin_rad=margin)
    if old.reachable:  # whatever the thesis's plan reaches, a sequence reaches, as short
        assert res.reachable and len(res.steps) <= len(old.steps)
    if not res.reachable:
        assert res.reason
        return
    end = _steps_are_applicable((l_m, th), res, mu, margin)
    assert end[0] == pytest.approx(l_d, abs=0.002) and end[1] == pytest.approx(th_d, abs=D(1))
    if G in res.primitives:  # G only where no surface sequence reaches
        assert not plan_sequence((l_m, th), (l_d, th_d), mu, angle_margin_rad=margin,
                                 use_gravity=False).reachable


# -- in the task plan: re-planned after each primitive from the new estimate -----------------


def _feed(task, params, states, t_ms, height=0.15):
    for state in states:
        task.update(t_ms * MS, params, state, True, height)
        t_ms += 10
    return t_ms


def test_after_s_the_rest_is_planned_from_the_new_estimate():
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    assert params.reestimate_after_slide  # the default
    task = TaskPlan((0.10, D(-45.0)))
    t = _feed(task, params, [(0.156, D(-3.0), 1e-8)] * 12, 0)
    assert [s.primitive for s in task.plan] == [S, P12] and task.current_step.primitive is S
    # S reached l_d: estimated again (the press tells the bias S held from r_x) ...
    t = _feed(task, params, [(0.1002, D(-14.0), 1e-8)], t)
    assert task.phase == "estimating" and [s.primitive for s in task.plan] == [S]
    # ... the rod turned to −14°, beyond the cone: P1 now, not P1+2
    t = _feed(task, params, [(0.1002, D(-14.0), 1e-8)] * 12, t)
    assert [s.primitive for s in task.plan] == [S, P1] and task.step_index == 1
    assert task.phase == "executing" and task.current_step.theta_goal_rad == D(-45.0)
    _feed(task, params, [(0.1002, D(-44.9), 1e-8)], t)
    assert (task.phase, task.reason) == ("done", "goal reached")


def test_a_rest_no_sequence_reaches_fails_with_the_reason():
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1, sequence_gravity=False)
    task = TaskPlan((0.10, D(-45.0)))
    t = _feed(task, params, [(0.156, D(-3.0), 1e-8)] * 12, 0)
    _feed(task, params, [(0.1002, D(20.0), 1e-8)] * 13, t)  # S left it beyond the cone, across 0
    assert task.phase == "failed" and task.reason.startswith("re-planned after S: ")
    assert "only G" in task.reason


def test_an_s_that_pivots_the_rod_out_of_the_cone_stops_and_is_planned_on_from_there():
    # measured: a rod G had left at −13.7° (α 11.6°) pivoted to −84° in S's 4 N push, and S ran
    # on for 30 s; now S stops 5° beyond α and the rest is planned from a fresh estimate
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.10, D(-45.0)))
    t = _feed(task, params, [(0.156, D(-3.0), 1e-8)] * 12, 0)
    assert task.current_step.primitive is S
    t = _feed(task, params, [(0.150, D(-16.0), 1e-8)], t)  # 4.1° beyond α = 11.9°: on
    assert task.phase == "executing" and task.current_step.primitive is S
    t = _feed(task, params, [(0.150, D(-17.5), 1e-8)], t)
    assert task.phase == "estimating" and "S turned the rod out of the friction cone" \
        in task.reason and "−3.0° → −17.5°" in task.reason.replace("-", "−")
    # the rest from there: l still to shorten, so G back into the cone first, then S again
    _feed(task, params, [(0.150, D(-17.5), 1e-8)] * 12, t)
    assert [s.primitive for s in task.plan] == [S, G, S, P12] and task.phase == "executing"


def test_refused_before_moving_with_the_grasps_orientation():
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.10, D(-45.0)))
    for k in range(12):
        task.update(k * 10 * MS, params, (0.156, D(2.0), 1e-8), True, 0.15, 0.0)
    assert task.phase == "failed" and task.reason.startswith("goal unreachable: l must shorten")


def test_an_overshoot_in_a_sequence_is_planned_on_from_where_it_left_the_rod():
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.10, D(-45.0)))
    t = _feed(task, params, [(0.156, D(-3.0), 1e-8)] * 12, 0)
    _feed(task, params, [(0.09, D(-3.0), 1e-8)] * 13, t)  # S slid 1 cm past l_d: no way back
    assert task.phase == "failed" and task.reason.startswith("re-planned after S: l_d = 10.0 cm")


@pytest.mark.parametrize("past_deg", [0.1, 5.0])  # reached, and overshot by 5°: both touch
def test_g_then_the_touch_then_s_in_one_task(past_deg):
    """Beyond the cone with a shorter l_d: G turns it in, the touch re-plans, S runs."""
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.20, D(-5.0)))
    l, t = 0.27, 0
    t = _feed(task, params, [(l, D(-40.0), 1e-8)] * 13, t, height=0.2)
    assert [s.primitive for s in task.plan] == [G, S] and task.sub_phase == "lift"
    t = _feed(task, params, [(l, D(-40.0), 1e-8)] * 101, t, height=0.4)  # lifted, settled
    assert task.sub_phase == "turn"
    goal = task.current_step.theta_goal_rad  # 0.6 of the way (k not measured yet)
    assert math.degrees(goal) == pytest.approx(-40.0 + 0.6 * 35.0)
    t = _feed(task, params, [(l, goal + D(past_deg), 1e-8)], t, height=0.4)
    assert task.phase == "estimating" and task.gravity_round == 1
    # the touch found −8°: inside the cone, so no more G; beyond S's band (0.6 of the cone,
    # 7.1°), so P2 to −5° first (towards 0: the rising grip law), then S there
    _feed(task, params, [(l, D(-8.0), 1e-8)] * 13, t, height=0.25)
    assert task.phase == "executing", task.reason
    assert [s.primitive for s in task.plan] == [G, P2, S]  # the G turn stays in the status
    assert task.current_step.primitive is P2 and task.step_index == 1
    assert task.plan[2].theta_goal_rad == pytest.approx(D(-5.0))


@pytest.mark.parametrize("variance_m2, planned", [(4.9e-6, True), (1e-8, False)])
def test_a_longer_l_d_within_two_sigma_of_l_hat_counts_as_reached(variance_m2, planned):
    """l_d 4 mm above l̂: within 2 σ of a 2.2 mm σ the estimate cannot tell them apart (P1
    only), outside 2 σ of a 0.1 mm σ it is longer than l, which no surface primitive makes."""
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.160, D(-40.0)))
    _feed(task, params, [(0.156, D(-14.0), variance_m2)] * 12, 0)
    if planned:
        assert task.phase == "executing" and [s.primitive for s in task.plan] == [P1]
    else:
        assert task.phase == "failed" and "l_d = 16.0 cm" in task.reason


def test_the_l_band_moves_only_a_longer_goal_and_only_within_it():
    from prehensile_push.core.sequencer import l_within_estimate
    assert l_within_estimate(0.100, 0.104, 0.005) == 0.104  # longer, within: reached in l
    assert l_within_estimate(0.100, 0.106, 0.005) == 0.100  # longer, outside: as it is
    assert l_within_estimate(0.100, 0.096, 0.005) == 0.100  # shorter: S's, as it is
    assert l_within_estimate(0.100, 0.104, float("nan")) == 0.100


# -- a G turn that went away: the touch measures whether the rod is held below its COM -------


def _turn_away(task, params, length, touch_deg=None, t=0):
    """G then S from −40°: lift, turn, θ̂ 11° the wrong way for 0.07 s, touch at ``touch_deg``
    (None: not yet)."""
    t = _feed(task, params, [(length, D(-40.0), 1e-8)] * 13, t, height=0.2)
    assert [s.primitive for s in task.plan] == [G, S]
    t = _feed(task, params, [(length, D(-40.0), 1e-8)] * 101, t, height=0.4)  # lifted, settled
    assert task.sub_phase == "turn"
    turn = [(length, D(-40.0), 1e-8)] + [(length, D(-51.0), 1e-8)] * 7
    t = _feed(task, params, turn, t, height=0.4)
    assert task.phase == "estimating" and "turned away from θ_d" in task.reason
    if touch_deg is None:
        return t
    return _feed(task, params, [(length, D(touch_deg), 1e-8)] * 13, t, height=0.25)


def test_a_turn_away_confirmed_in_contact_leaves_g_out_and_says_why():
    """Held below its centre of mass: the touch finds |θ| up, G is left out, no way back."""
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.20, D(-5.0)))
    _turn_away(task, params, 0.27, -52.0)
    assert task.phase == "failed" and task.reason.startswith("re-planned after G: from θ = -52.0°")
    assert "G turned this rod away from hanging (measured in contact: θ̂ -40.0° → -52.0°)" \
        in task.reason and "below its centre of mass" in task.reason
    assert task.gravity_problem is not None and [s.primitive for s in task.plan] == [G]


def test_a_turn_away_the_touch_does_not_confirm_was_the_estimate_and_g_goes_on():
    """The touch finds |θ| down (the off-surface θ̂ erred): G stays, another turn is planned."""
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.20, D(-5.0)))
    _turn_away(task, params, 0.27, -33.0)
    assert task.gravity_problem is None and task.phase == "executing", task.reason
    assert [s.primitive for s in task.plan][:2] == [G, G] and task.current_step.primitive is G


def test_a_measured_gravity_problem_keeps_g_out_of_the_search_and_in_the_verdict():
    why = "G turned this rod away from hanging (…): it is held below its centre of mass"
    assert kinds(plan_sequence((0.27, D(-40)), (0.20, D(-5)), MU_S)) == (G, S)
    result = plan_sequence((0.27, D(-40)), (0.20, D(-5)), MU_S, gravity_problem=why)
    assert result.reason.endswith("only G (gravity) brings |θ| back, and " + why)
    # goals the surface primitives reach are planned as before
    assert kinds(plan_sequence((0.27, D(-40)), (0.27, D(-50)), MU_S, gravity_problem=why)) \
        == (P1,)


def test_a_turn_away_whose_touch_finds_no_surface_fails_saying_the_rod_fell_flat():
    """Fallen near flat the tip cannot reach the surface before the gripper's clearance."""
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.20, D(-5.0)))
    t = _turn_away(task, params, 0.27)
    assert task.phase == "estimating"
    task.update(t * MS, params, (0.27, D(-52.0), 1e-8), True, 0.0199)
    assert task.phase == "failed" and "found no surface above the minimum clearance" \
        in task.reason and "|θ| > 86°" in task.reason
    assert "below its centre of mass" in task.reason and task.gravity_problem is not None
    assert [s.primitive for s in task.plan] == [G]


def test_two_unconfirmed_turn_aways_leave_g_out_as_too_weak_to_steer():
    """Each stop the touch does not confirm lets G run again, but only once."""
    params = TaskPlanParams(primitive="auto", min_estimation_s=0.1)
    task = TaskPlan((0.20, D(-5.0)))
    t = _turn_away(task, params, 0.27, -41.0)  # |θ| up 1°: the estimate's error, G again
    assert task.gravity_problem is None and task.current_step.primitive is G
    t = _feed(task, params, [(0.27, D(-41.0), 1e-8)] * 101, t, height=0.4)  # lifted, settled
    assert task.sub_phase == "turn"
    turn = [(0.27, D(-41.0), 1e-8)] + [(0.27, D(-52.0), 1e-8)] * 7
    t = _feed(task, params, turn, t, height=0.4)
    assert task.phase == "estimating"
    _feed(task, params, [(0.27, D(-42.0), 1e-8)] * 13, t, height=0.25)
    assert task.phase == "failed" and "went away from θ_d 2 times" in task.reason
    assert "not confirmed in contact" in task.reason and "re-planned after G" in task.reason
