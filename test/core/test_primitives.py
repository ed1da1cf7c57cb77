import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from prehensile_push.core import (
    P12Switch,
    PivotHeightTarget,
    beyond_friction_cone,
    friction_cone_rad,
    Primitive,
    ProcessModel,
    Progress,
    check_progress,
    default_params,
    goal_height,
    plan_primitives,
    process_model_for,
    sideways_velocity,
)

D = math.radians
MU_S = 0.21  # thesis 5.3.3: α ≈ 12°


def test_table_5_1_defaults():
    s, p1, p12, p2 = (default_params(p)
                      for p in (Primitive.S, Primitive.P1, Primitive.P1_2, Primitive.P2))
    assert (s.x_dot_d_m_per_s, s.y_dot_d_m_per_s, s.f_d_y_n, s.k_p_n_per_n, s.k_i_per_s) == (
        0.0, -0.04, 4.0, 6.0, 15.0)
    assert (s.n_min_n, s.n_max_n, math.degrees(s.gripper_to_normal_rad)) == (
        1.0, 50.0, pytest.approx(45.0))
    assert (p1.y_dot_d_m_per_s, p1.f_d_y_n, p1.k_p_n_per_n, p1.k_i_per_s, p1.n_min_n,
            p1.n_max_n) == (-0.02, 0.75, 300.0, 750.0, 5.0, 120.0)
    assert p12.x_dot_d_m_per_s == 0.005 and p2 == p12
    assert p1.beta_per_s == 0.75
    assert Primitive("P1+2") is Primitive.P1_2
    # The grasp parameters derive from the table.
    assert s.grasp_params().n_max_n == 50.0


def test_p12_switch_for_negative_goal_matches_thesis():
    sw = P12Switch(default_params(Primitive.P1_2), D(-45))
    assert sw.update(D(10)) == 0.005 and not sw.in_p1  # +0.5 cm/s from θ > 0 towards θ_d < 0
    assert sw.update(D(-29)) == 0.005
    assert sw.update(D(-30.5)) == 0.0 and sw.in_p1  # switch at θ = −30°
    assert sw.update(D(-25)) == 0.0  # latched


@given(st.floats(0.2, 1.4), st.floats(-0.5, 0.5))
def test_p12_switch_is_mirror_symmetric(theta_d, theta):
    a = P12Switch(default_params(Primitive.P1_2), theta_d)
    b = P12Switch(default_params(Primitive.P1_2), -theta_d)
    va, vb = a.update(theta), b.update(-theta)
    assert va == -vb


def test_sideways_velocity_sign_from_r_equals_c_minus_g():
    # Tip stuck: moving the gripper +x̂ decreases θ = atan2(x_c − x_g, y_g).
    assert sideways_velocity(D(5), D(-5), 0.005) == 0.005
    assert sideways_velocity(D(-5), D(5), 0.005) == -0.005


def test_process_model_and_goal_height():
    assert process_model_for(Primitive.P1) is ProcessModel.PIVOTING
    assert process_model_for(Primitive.S) is ProcessModel.SLIDING
    assert process_model_for(Primitive.P2) is ProcessModel.SLIDING
    assert process_model_for(Primitive.P1_2, p1_phase=True) is ProcessModel.PIVOTING
    # Beyond the friction cone (α = atan 0.21 ≈ 11.9°) P2 and P1+2 pivot; S never does.
    for primitive in (Primitive.P2, Primitive.P1_2):
        assert process_model_for(primitive, theta_rad=D(-11), mu_s=0.21) is ProcessModel.SLIDING
        assert process_model_for(primitive, theta_rad=D(-13), mu_s=0.21) is ProcessModel.PIVOTING
    assert process_model_for(Primitive.S, theta_rad=D(-13), mu_s=0.21) is ProcessModel.SLIDING
    assert beyond_friction_cone(D(12), 0.21) and not beyond_friction_cone(D(11.8), 0.21)
    assert friction_cone_rad(0.21) == pytest.approx(math.atan(0.21))
    assert Primitive.P1_2.param_key == "P1_2" and Primitive.S.param_key == "S"
    assert goal_height(Primitive.S, 0.156, 0.0, 0.10, 0.0) == pytest.approx(0.10)
    assert goal_height(Primitive.P1, 0.156, D(-20), 0.156, D(-60)) == pytest.approx(0.078)


@pytest.mark.parametrize("primitive, start_deg, goal_deg, rising", [
    (Primitive.P2, 10.5, 5.9, True),  # |θ| down on its side: the gripping point rises
    (Primitive.P2, 10.5, 0.0, True),  # to 0: to the top
    (Primitive.P2, 2.0, -11.0, False),  # across 0 to a lower goal: the thesis's descent
    (Primitive.P2, -3.0, -9.0, False),  # |θ| up on its side
    (Primitive.P1, -46.0, -45.0, False),  # P1 past its goal brakes as the thesis's law does
    (Primitive.P1_2, 5.0, -45.0, False),
    (Primitive.S, 8.0, 8.0, False),
])
def test_a_pivot_towards_0_rises_to_its_goal_height(primitive, start_deg, goal_deg, rising):
    l_m = 0.137
    target = PivotHeightTarget(primitive, D(start_deg), D(goal_deg), l_m)
    height, up = target.target(l_m, D(start_deg), 0.10, D(goal_deg))
    assert up is rising
    assert height == pytest.approx(goal_height(primitive, l_m, D(start_deg), 0.10, D(goal_deg)))
    # the way is the step's: an overshoot past the goal towards 0 still brakes as a rise
    assert target.target(l_m, D(goal_deg) * 0.5, 0.10, D(goal_deg))[1] is rising


def test_a_pivot_across_0_to_a_higher_goal_rises_to_the_top_then_descends():
    l_m = 0.137
    target = PivotHeightTarget(Primitive.P2, D(10.5), D(-7.1), l_m)
    assert target.target(l_m, D(10.5), l_m, D(-7.1)) == (pytest.approx(l_m), True)
    assert target.target(l_m, D(2.0), l_m, D(-7.1)) == (pytest.approx(l_m), True)
    lower = (pytest.approx(l_m * math.cos(D(7.1))), False)
    assert target.target(l_m, D(-0.5), l_m, D(-7.1)) == lower  # crossed 0: the descent
    assert target.target(l_m, D(0.5), l_m, D(-7.1)) == lower  # latched: θ̂'s noise at 0


def test_progress():
    start, goal = (0.156, D(-20)), (0.156, D(-45))
    assert check_progress(Primitive.P1, start, goal, (0.156, D(-30))) is Progress.RUNNING
    assert check_progress(Primitive.P1, start, goal, (0.156, D(-44.5))) is Progress.REACHED
    assert check_progress(Primitive.P1, start, goal, (0.156, D(-47))) is Progress.OVERSHOOT
    assert check_progress(Primitive.S, (0.156, 0), (0.10, 0), (0.097, 0)) is Progress.OVERSHOOT


def test_plans_for_the_thesis_experiments():
    assert plan_primitives((0.156, 0.0), (0.06, 0.0), MU_S).primitives == (Primitive.S,)
    assert plan_primitives((0.156, D(-20)), (0.156, D(-45)), MU_S).primitives == (Primitive.P1,)
    assert plan_primitives((0.156, D(5)), (0.156, D(-60)), MU_S).primitives == (Primitive.P1_2,)
    assert plan_primitives((0.156, D(5)), (0.156, D(-5)), MU_S).primitives == (Primitive.P2,)
    plan = plan_primitives((0.156, D(2)), (0.10, D(-45)), MU_S)
    assert plan.primitives == (Primitive.S, Primitive.P1_2)
    assert plan.steps[0].l_goal_m == 0.10 and plan.steps[1].theta_goal_rad == D(-45)
    assert plan_primitives((0.156, D(-20)), (0.156, D(-20.5)), MU_S).steps == ()  # already there


@pytest.mark.parametrize(
    "state, goal, words",
    [
        ((0.10, 0.0), (0.15, 0.0), "only shortens"),  # (4.1)
        ((0.156, D(-30)), (0.10, D(-30)), "stick"),  # S outside the cone
        ((0.156, D(30)), (0.156, D(-45)), "only P2 does"),  # crossing 0 outside the cone
        ((0.156, D(30)), (0.156, D(-45)), "cross 0"),  # P2 needs |θ| < α
    ],
)
def test_unreachable_goals_say_why(state, goal, words):
    res = plan_primitives(state, goal, MU_S)
    assert not res.reachable and words in res.reason


def test_p1_needs_only_the_rod_beyond_the_cone():
    # Without the torsional information (no node knows μ_t) only |θ| > α is required: −13.2°
    # (α ≈ 11.9°) passes.
    assert plan_primitives((0.156, D(-13.2)), (0.156, D(-45)), MU_S).reachable


def test_a_cone_margin_keeps_the_pivots_off_the_cones_edge():
    # α ≈ 11.9° at μ_s = 0.21: −13.2° is 1.3° beyond it, not the 3° the margin asks for
    assert plan_primitives((0.156, D(-13.2)), (0.156, D(-45)), MU_S,
                           angle_margin_rad=D(1.0)).reachable
    res = plan_primitives((0.156, D(-13.2)), (0.156, D(-45)), MU_S, angle_margin_rad=D(3.0))
    assert not res.reachable and "torsional limit" in res.reason
    res = plan_primitives((0.156, D(10.0)), (0.10, D(10.0)), MU_S, angle_margin_rad=D(3.0))
    assert not res.reachable and "S needs the tip to stick" in res.reason


def test_min_clearance_and_input_validation():
    res = plan_primitives((0.156, D(-20)), (0.156, D(-85)), MU_S, min_clearance_m=0.02)
    assert not res.reachable and "clearance" in res.reason
    with pytest.raises(ValueError, match="mu_s"):
        plan_primitives((0.156, 0.0), (0.1, 0.0), float("nan"))
    with pytest.raises(ValueError, match="goal"):
        plan_primitives((0.156, 0.0), (0.1, D(95)), MU_S)


@given(st.floats(0.05, 0.3), st.floats(-1.4, 1.4), st.floats(0.05, 0.3), st.floats(-1.4, 1.4),
       st.floats(0.0, 1.0))
def test_every_plan_respects_the_primitive_conditions(l_m, th, l_d, th_d, mu):
    res = plan_primitives((l_m, th), (l_d, th_d), mu)
    if not res.reachable:
        assert res.reason
        return
    alpha = math.atan(mu)
    cur_l, cur_th = l_m, th
    for step in res.steps:
        if step.primitive is Primitive.S:
            assert step.l_goal_m < cur_l and abs(cur_th) < alpha  # (4.1), tip sticks
        elif step.primitive is Primitive.P1:
            # (4.2)
            assert step.theta_goal_rad * cur_th > 0
            assert abs(step.theta_goal_rad) > abs(cur_th) > alpha
        elif step.primitive is Primitive.P2:
            assert abs(cur_th) < alpha and abs(step.theta_goal_rad) < alpha  # (4.3)
        elif step.primitive is Primitive.G:  # the weight turns it back: |θ| falls, same side
            assert step.theta_goal_rad * cur_th > 0 and abs(step.theta_goal_rad) < abs(cur_th)
        else:
            assert abs(cur_th) < alpha < abs(step.theta_goal_rad)
        cur_l, cur_th = step.l_goal_m, step.theta_goal_rad
    assert cur_l == pytest.approx(l_d, abs=0.002) and cur_th == pytest.approx(th_d, abs=D(1))
