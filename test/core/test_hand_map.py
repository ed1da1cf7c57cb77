import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from prehensile_push.core import HandMode, RodState, apply_hand_map, contact_vector_from_state

angles = st.floats(-1.3, 1.3)
lengths = st.floats(0.05, 0.3)
small = st.floats(-0.01, 0.01)


def rod(l_m, theta_rad):
    """The rod at (l [m], θ [rad])."""
    return RodState(*contact_vector_from_state(l_m, theta_rad))


@given(lengths, angles, small, small)
def test_sliding_keeps_the_contact_point_fixed(l_m, th, dx, dy):
    s = rod(l_m, th)
    out = apply_hand_map(s, dx, dy, HandMode.SLIDING)
    if out.feasible:
        # c = g + r is unchanged when g moves by (dx, dy): (4.28) with Δr_x = −Δx_g.
        assert out.state.r_x_m + dx == pytest.approx(s.r_x_m, abs=1e-12)
        assert out.state.r_y_m + dy == pytest.approx(s.r_y_m, abs=1e-12)


@given(lengths, st.floats(0.05, 1.3), st.floats(-0.01, 0.0), small)
def test_pivoting_keeps_length_and_sign(l_m, th, dy, dx):
    for sign in (1, -1):
        s = rod(l_m, sign * th)
        out = apply_hand_map(s, dx, dy, HandMode.PIVOTING)
        if out.feasible:
            assert out.state.l_m == pytest.approx(l_m, rel=1e-9)
            assert math.copysign(1, out.state.theta_rad) == sign
            # descending raises |θ| (P1)
            assert abs(out.state.theta_rad) >= abs(s.theta_rad) - 1e-12


def test_pivoting_matches_linearised_4_29_for_small_steps():
    s = rod(0.16, math.radians(-30))
    dy = -1e-5
    out = apply_hand_map(s, 0.0, dy, HandMode.PIVOTING)
    lin = math.copysign(1, s.r_x_m) * s.r_y_m / math.sqrt(0.16**2 - s.r_y_m**2) * dy  # (4.29)
    assert out.state.r_x_m - s.r_x_m == pytest.approx(lin, rel=1e-3)
    assert out.tip_slip_m == pytest.approx(lin, rel=1e-3)  # the tip slides outwards on the surface


def test_rigid_mode_and_infeasible_moves():
    s = rod(0.16, 0.2)
    up = apply_hand_map(s, 0.01, 0.005, HandMode.RIGID)
    assert up.state == s and up.tip_height_m == 0.005 and up.feasible
    down = apply_hand_map(s, 0.0, -0.001, HandMode.RIGID)
    assert not down.feasible and "rigid" in down.note
    assert not apply_hand_map(s, 0.0, -0.2, HandMode.SLIDING).feasible  # gripper into the surface
    lift = apply_hand_map(rod(0.16, 0.0), 0.0, 0.01, HandMode.PIVOTING)
    assert lift.tip_height_m == pytest.approx(0.01) and lift.state.l_m == pytest.approx(0.16)


def test_rejects_non_finite():
    with pytest.raises(ValueError, match="dx_m"):
        apply_hand_map(RodState(0.0, -0.1), float("nan"), 0.0, HandMode.SLIDING)
    with pytest.raises(ValueError, match="r_x_m"):
        RodState(float("inf"), -0.1)
