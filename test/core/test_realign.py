"""Re-aligning the gripper to a found surface (core/realign.py): the target orientation, the
turn between, and the held rod's tip along it."""
import math

import numpy as np
import pytest

from prehensile_push.core.frames import TaskFrame
from prehensile_push.core.quaternion import matrix_to_quat
from prehensile_push.core.realign import (
    APPROACH_IN_TOOL, GRASP_IN_TOOL, aligned_rotation, grasp_axis_tilt_rad,
    gripper_to_normal_rad, lowest_tip_height_m, rotation_angle_rad, tip_height_m, turn_between,
    turned_about_grasp_axis, within_grasp_tilt,
)

#: the tool square to a flat table: approach down, grasp axis along world y
SQUARE = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def tilted(tilt_deg: float, axis_deg: float) -> np.ndarray:
    """The normal of a table tilted about a horizontal axis at ``axis_deg`` from world x."""
    a = math.radians(axis_deg)
    axis = np.array([math.cos(a), math.sin(a), 0.0])
    t = math.radians(tilt_deg)
    return math.cos(t) * np.array([0.0, 0.0, 1.0]) + math.sin(t) * np.cross(axis, [0, 0, 1])


def test_the_angle_is_the_task_frames():
    """One rule: the angle against the normal is TaskFrame.gripper_vs_normal_rad's."""
    n = tilted(7.0, 30.0)
    rotation = turn_between(SQUARE, aligned_rotation(SQUARE, tilted(-4.0, 70.0), 0.3), 0.6)
    frame = TaskFrame.from_surface(np.zeros(3), np.array(matrix_to_quat(
        aligned_rotation(SQUARE, n, 0.0) @ SQUARE.T @ np.eye(3))), rotation @ GRASP_IN_TOOL)
    assert abs(frame.y_hat_w @ n - 1.0) < 1e-9
    assert gripper_to_normal_rad(rotation, n) == pytest.approx(
        frame.gripper_vs_normal_rad(rotation @ APPROACH_IN_TOOL), abs=1e-12)


@pytest.mark.parametrize("tilt_deg,axis_deg", [(10.0, 90.0), (-10.0, 90.0), (10.0, 0.0),
                                               (-10.0, 0.0), (7.0, 45.0)])
@pytest.mark.parametrize("angle_deg", [0.0, 45.0])
def test_the_aligned_tool_holds_the_angle_with_the_grasp_axis_in_the_plane(tilt_deg, axis_deg,
                                                                           angle_deg):
    """The 10° cases: square to the nominal table, the grasp is 10° off the normal (about the
    grasp axis) or its axis 10° out of the plane (about x̂); aligned, both are zero."""
    n = tilted(tilt_deg, axis_deg)
    start = aligned_rotation(SQUARE, np.array([0.0, 0.0, 1.0]), math.radians(angle_deg))
    before = gripper_to_normal_rad(start, n)
    out_of_plane = math.degrees(math.asin(abs(start @ GRASP_IN_TOOL @ n)))
    rotation = aligned_rotation(start, n, math.radians(angle_deg))
    assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    assert gripper_to_normal_rad(rotation, n) == pytest.approx(math.radians(angle_deg), abs=1e-12)
    assert abs(rotation @ GRASP_IN_TOOL @ n) < 1e-12
    assert (rotation @ GRASP_IN_TOOL) @ (start @ GRASP_IN_TOOL) > 0.9  # its sense kept
    turn = math.degrees(rotation_angle_rad(start, rotation))
    if axis_deg == 90.0:  # about the grasp axis: the turn is the tilt, in the plane
        assert math.degrees(before - math.radians(angle_deg)) == pytest.approx(-tilt_deg, abs=1e-9)
        assert turn == pytest.approx(abs(tilt_deg), abs=1e-9)
    if axis_deg == 0.0 and angle_deg == 0.0:  # about x̂: the grasp axis's tilt out of the plane
        assert out_of_plane == pytest.approx(abs(tilt_deg), abs=1e-9)
        assert turn == pytest.approx(abs(tilt_deg), abs=1e-9)
    # about the table's tilt (oblique: a little more, the grasp axis kept as near as it goes)
    assert turn <= abs(tilt_deg) * 1.001


def test_the_turn_runs_about_one_axis_from_start_to_end():
    start = SQUARE
    end = aligned_rotation(SQUARE, tilted(10.0, 45.0), 0.0)
    total = rotation_angle_rad(start, end)
    assert np.allclose(turn_between(start, end, 0.0), start)
    assert np.allclose(turn_between(start, end, 1.0), end)
    for fraction in (0.25, 0.5, 0.8):
        middle = turn_between(start, end, fraction)
        assert rotation_angle_rad(start, middle) == pytest.approx(fraction * total, abs=1e-9)
        assert rotation_angle_rad(middle, end) == pytest.approx((1 - fraction) * total, abs=1e-9)
    assert np.allclose(turn_between(start, start, 0.5), start)


def test_the_tip_swings_with_the_turn_and_its_lowest_point_is_found():
    """The rod hangs 15 cm below the gripping point, 20° off the approach axis; turning the
    tool 10° about the grasp axis towards the rod's vertical lowers the tip by l·(cos 10° −
    cos 20°), and the lowest point on a turn across the vertical is the rod's full length."""
    length = 0.15
    r_tool = length * np.array([math.cos(math.radians(20.0)), 0.0, math.sin(math.radians(20.0))])
    g, n, o = np.array([0.0, 0.0, 0.2]), np.array([0.0, 0.0, 1.0]), np.zeros(3)
    before = tip_height_m(g, SQUARE, r_tool, n, o)
    assert before == pytest.approx(0.2 - length * math.cos(math.radians(20.0)))

    def about_grasp(deg):
        return aligned_rotation(SQUARE, n, math.radians(deg))

    toward = min((about_grasp(d) for d in (10.0, -10.0)),
                 key=lambda r: tip_height_m(g, r, r_tool, n, o))
    drop = before - tip_height_m(g, toward, r_tool, n, o)
    assert drop == pytest.approx(length * (math.cos(math.radians(10.0))
                                           - math.cos(math.radians(20.0))), abs=1e-9)
    across = [about_grasp(d) for d in (60.0, -60.0)]
    lowest = lowest_tip_height_m(g, across[0], across[1], r_tool, n, o, samples=61)
    assert lowest == pytest.approx(0.2 - length, abs=1e-6)
    assert lowest < min(tip_height_m(g, r, r_tool, n, o) for r in across) - 0.01


def test_a_grasp_axis_along_the_normal_has_no_task_plane():
    with pytest.raises(ValueError):
        gripper_to_normal_rad(SQUARE, SQUARE @ GRASP_IN_TOOL)


@pytest.mark.parametrize("tilt_deg,axis_deg", [(10.0, 90.0), (-10.0, 90.0), (10.0, 0.0),
                                               (7.0, 45.0), (-10.0, 30.0)])
@pytest.mark.parametrize("angle_deg", [0.0, 45.0])
def test_a_turn_about_the_grasp_axis_sets_the_angle_and_leaves_the_axis(tilt_deg, axis_deg,
                                                                        angle_deg):
    n = tilted(tilt_deg, axis_deg)
    start = aligned_rotation(SQUARE, np.array([0.0, 0.0, 1.0]), math.radians(angle_deg))
    rotation = turned_about_grasp_axis(start, n, math.radians(angle_deg))
    assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    assert gripper_to_normal_rad(rotation, n) == pytest.approx(math.radians(angle_deg), abs=1e-12)
    assert np.allclose(rotation @ GRASP_IN_TOOL, start @ GRASP_IN_TOOL, atol=1e-12)
    assert (rotation @ APPROACH_IN_TOOL) @ n < 0.0  # the approach axis into the surface
    # the turn is the angle's error (about the grasp axis: the tilt; about x̂: none at 0°)
    error = abs(gripper_to_normal_rad(start, n) - math.radians(angle_deg))
    turn = rotation_angle_rad(start, rotation)
    assert turn == pytest.approx(error, abs=math.radians(0.5))
    if axis_deg == 90.0:
        assert math.degrees(turn) == pytest.approx(abs(tilt_deg), abs=1e-9)


@pytest.mark.parametrize("tilt_deg,axis_deg", [(10.0, 0.0), (-10.0, 0.0), (10.2, 0.0),
                                               (9.0, 30.0), (5.0, 0.0), (10.0, 90.0)])
@pytest.mark.parametrize("angle_deg", [0.0, 45.0])
def test_a_grasp_axis_past_the_limit_is_turned_to_it(tilt_deg, axis_deg, angle_deg):
    """The least turn into the plane that leaves the axis at 7°, where the frame takes it."""
    n, limit = tilted(tilt_deg, axis_deg), math.radians(7.0)
    start = aligned_rotation(SQUARE, np.array([0.0, 0.0, 1.0]), math.radians(angle_deg))
    about = turned_about_grasp_axis(start, n, math.radians(angle_deg))
    rotation = within_grasp_tilt(start, n, math.radians(angle_deg), limit)
    before = grasp_axis_tilt_rad(about, n)
    if before <= limit:
        assert np.array_equal(rotation, about)  # nothing beyond the turn about the axis
        return
    assert math.degrees(grasp_axis_tilt_rad(rotation, n)) == pytest.approx(7.0, abs=0.3)
    assert gripper_to_normal_rad(rotation, n) == pytest.approx(math.radians(angle_deg),
                                                               abs=math.radians(0.3))
    assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    TaskFrame.from_surface(np.zeros(3), matrix_to_quat(_frame_of(n)), rotation @ GRASP_IN_TOOL)
    if before > math.radians(10.0):  # as it was, the task frame refused it
        with pytest.raises(ValueError, match="out of the surface plane"):
            TaskFrame.from_surface(np.zeros(3), matrix_to_quat(_frame_of(n)),
                                   about @ GRASP_IN_TOOL)


def _frame_of(normal: np.ndarray) -> np.ndarray:
    """A rotation whose z axis is ``normal`` (a surface pose's orientation)."""
    z = normal / np.linalg.norm(normal)
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def test_the_kept_angle_is_the_set_up_one_within_the_band():
    from prehensile_push.core.realign import kept_angle_rad
    d = math.radians
    assert kept_angle_rad(0.0, d(10.0), 0.0) == 0.0  # all the way back
    assert kept_angle_rad(0.0, d(10.0), d(5.0)) == pytest.approx(d(5.0))
    assert kept_angle_rad(0.0, d(-3.0), d(5.0)) == pytest.approx(d(-3.0))  # within: no turn
    assert kept_angle_rad(d(45.0), d(32.0), d(5.0)) == pytest.approx(d(40.0))
