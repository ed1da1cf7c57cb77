import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from prehensile_push.core import GraspController, GraspParams, height_map, reference_force

P1 = GraspParams()  # Table 5.1, P1


def test_starts_rigid_at_n0_equal_n_max():
    g = GraspController(P1)
    assert g.grip_force_n == 120.0
    assert GraspController(GraspParams(n_0_n=30.0)).grip_force_n == 30.0


def test_reference_force_clamped_and_equal_to_desired_at_the_goal():
    # (4.19) f_r = f_d (1 − β(ȳ_d − y)/ẏ_d), clamped to [0, f_d].
    assert reference_force(0.75, 0.75, -0.02, 0.11, 0.11) == pytest.approx(0.75)
    assert reference_force(0.75, 0.75, -0.02, 0.11, 0.12) == pytest.approx(
        0.75 * (1 - 0.75 * -0.01 / -0.02))
    assert reference_force(0.75, 0.75, -0.02, 0.11, 0.20) == 0.0  # far above: let go
    assert reference_force(0.75, 0.75, -0.02, 0.11, 0.10) == 0.75  # below the goal: full brake


def test_a_rising_reference_mirrors_the_descents_range_above_f_d():
    # the gripping point below the goal height on a way that rises: f_r from (4.19), in
    # [f_d, 2·f_d]; above the goal height (past it): f_d, the brake
    assert reference_force(0.75, 0.75, -0.02, 0.11, 0.11, rising=True) == pytest.approx(0.75)
    assert reference_force(0.75, 0.75, -0.02, 0.11, 0.10, rising=True) == pytest.approx(
        0.75 * (1 + 0.75 * 0.01 / 0.02))
    assert reference_force(0.75, 0.75, -0.02, 0.20, 0.10, rising=True) == 1.5
    assert reference_force(0.75, 0.75, -0.02, 0.11, 0.12, rising=True) == 0.75


def test_a_rising_pivot_lets_go_of_the_rigid_grasp_and_brakes_past_its_goal():
    # P2 turning |θ| towards 0: the admittance holds f_y = f_d,y while the rod does not turn.
    # The thesis's law reads the goal above as "past it" and keeps N_0 = N_max; the rising
    # form lets go, and once past the goal height a rod still pushing up is braked.
    f_d = 3.0
    params = GraspParams(f_d_y_n=f_d)
    descent, rising = GraspController(params), GraspController(params)
    for _ in range(100):  # 2 s, the goal 1.6 mm above (P2 10.5° → 5.9° at l 13.7 cm)
        held = descent.step(0.02, f_d, 0.1347, 0.1363)
        loose = rising.step(0.02, f_d, 0.1347, 0.1363, rising=True)
    assert held.grip_force_n == 120.0
    assert loose.grip_force_n == params.n_min_n and loose.force_error_n < 0.0
    grip = rising.grip_force_n
    for _ in range(10):  # past the goal height, the rod still pushing the gripper up
        out = rising.step(0.02, 1.5 * f_d, 0.1370, 0.1363, rising=True)
    assert out.grip_force_n > grip + 10.0


def test_height_map():
    assert height_map(0.16, math.radians(60)) == pytest.approx(0.08)  # (4.20)


def test_pi_direction_and_value():
    g = GraspController(GraspParams(n_0_n=50.0))
    # f_y below the reference → the rod yields too easily → grip rises (4.21–4.23).
    out = g.step(0.02, 0.70, 0.11, 0.11)
    assert out.force_error_n == pytest.approx(0.05)
    assert out.grip_force_n == pytest.approx(300 * 0.05 + 50.0 + 750 * 0.05 * 0.02)
    out = g.step(0.02, 0.75, 0.11, 0.11)  # at the reference: the integral holds the grip
    assert out.grip_force_n == pytest.approx(50.0 + 750 * 0.05 * 0.02)
    out = g.step(0.02, 0.80, 0.11, 0.11)  # above it: the grip falls
    assert out.grip_force_n < 50.0


def test_missing_estimate_gives_n_max_and_resumes_from_it():
    g = GraspController(P1)
    g.step(0.02, 0.75, 0.14, 0.11)
    out = g.step(0.02, 0.75, 0.14, None)
    assert out.holding and out.grip_force_n == 120.0
    # resumes from N_max
    assert g.step(0.02, 0.75, 0.14, 0.14).grip_force_n == pytest.approx(120.0)


def test_anti_windup_recovers_quickly_after_long_saturation():
    g = GraspController(P1)
    for _ in range(500):  # 10 s demanding more than N_max
        g.step(0.02, 0.0, 0.11, 0.11)
    assert g.grip_force_n == 120.0
    steps = 0
    while g.step(0.02, 0.75 + 0.2, 0.11, 0.11).grip_force_n >= 120.0:
        steps += 1
        assert steps < 3  # no wound-up integral to unwind


def test_grip_reaches_n_min_under_a_steady_negative_error():
    """Far above the goal f_r = 0: the grip goes to N_min and stays there, not a step above.

    S (Table 5.1: K_p 6, K_i 15, N_min 1 N) with the rod sliding at f_y = 3.9 N: the old
    conditional integration froze the integral one step short and held 2.15 N.
    """
    g = GraspController(GraspParams(f_d_y_n=4.0, y_dot_d_m_per_s=-0.04, k_p_n_per_n=6.0,
                                    k_i_per_s=15.0, n_min_n=1.0, n_max_n=50.0))
    grips = [g.step(0.02, 3.89, 0.15, 0.06).grip_force_n for _ in range(200)]
    assert grips[-1] == pytest.approx(1.0)
    assert all(n == pytest.approx(1.0) for n in grips[-50:])
    # ... and leaves it as soon as the error turns
    assert g.step(0.02, 0.0, 0.0601, 0.06).grip_force_n > 1.0


@given(
    st.lists(
        st.tuples(st.floats(-2.0, 10.0), st.floats(0.01, 0.3),
                  st.one_of(st.none(), st.floats(0.0, 0.3))),
        min_size=1,
        max_size=100,
    ),
    st.floats(0.0, 1000.0),
    st.floats(0.0, 3000.0),
)
def test_grip_always_within_bounds(samples, kp, ki):
    g = GraspController(GraspParams(k_p_n_per_n=kp, k_i_per_s=ki))
    for f_y, y, y_goal in samples:
        n = g.step(0.02, f_y, y, y_goal).grip_force_n
        assert 5.0 <= n <= 120.0


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_inputs_rejected(bad):
    g = GraspController(P1)
    for args in ((bad, 0.5, 0.1, 0.1), (0.02, bad, 0.1, 0.1), (0.02, 0.5, bad, 0.1),
                 (0.02, 0.5, 0.1, bad)):
        with pytest.raises(ValueError, match="finite|must be"):
            g.step(*args)
    assert g.grip_force_n == 120.0


def test_params_validation():
    with pytest.raises(ValueError, match="n_max_n"):
        GraspParams(n_min_n=10.0, n_max_n=5.0)
    with pytest.raises(ValueError, match="y_dot_d_m_per_s"):
        GraspParams(y_dot_d_m_per_s=0.02)
    with pytest.raises(ValueError, match="n_0_n"):
        GraspParams(n_0_n=200.0)
