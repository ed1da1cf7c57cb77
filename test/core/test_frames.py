import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prehensile_push.core import (
    TaskFrame,
    matrix_to_quat,
    quat_from_axis_angle,
    quat_multiply,
    quat_normalize,
    quat_to_matrix,
    torque_at_gripping_point,
)

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(finite, finite, finite).map(np.array)
unit_quat = (
    st.tuples(finite, finite, finite, finite)
    .filter(lambda q: np.linalg.norm(q) > 1e-3)
    .map(lambda q: np.array(q) / np.linalg.norm(q))
)


@given(unit_quat)
def test_quaternion_matrix_round_trip(q):
    r = quat_to_matrix(q)
    assert np.allclose(r.T @ r, np.eye(3), atol=1e-9)
    assert np.isclose(np.linalg.det(r), 1.0)
    q2 = matrix_to_quat(r)
    assert np.allclose(q2, q, atol=1e-7) or np.allclose(q2, -q, atol=1e-7)


@given(unit_quat, unit_quat, vec3)
def test_quaternion_product_composes_rotations(q1, q2, v):
    lhs = quat_to_matrix(quat_multiply(q1, q2)) @ v
    assert np.allclose(lhs, quat_to_matrix(q1) @ quat_to_matrix(q2) @ v, atol=1e-9)
    inverse = q1 * np.array([-1.0, -1.0, -1.0, 1.0])  # the conjugate of a unit quaternion
    assert np.allclose(quat_to_matrix(quat_multiply(q1, inverse)) @ v, v, atol=1e-9)


def test_quaternion_known_values_xyzw_order():
    q = quat_from_axis_angle([0, 0, 1], math.pi / 2)  # 90° about z
    assert np.allclose(q, [0, 0, math.sqrt(0.5), math.sqrt(0.5)])
    assert np.allclose(quat_to_matrix(q) @ [1, 0, 0], [0, 1, 0])
    with pytest.raises(ValueError, match="zero norm"):
        quat_normalize([0, 0, 0, 0])
    with pytest.raises(ValueError, match="finite"):
        quat_to_matrix([0, 0, float("nan"), 1])


def table_frame(origin=None):
    # Horizontal table at z = 0.7 m, grasp axis along world −y, so x̂ = ŷ × ẑ = +x.
    return TaskFrame.from_surface([0.5, 0.0, 0.7], [0, 0, 0, 1], [0.0, -1.0, 0.0], origin_w=origin)


def test_task_axes_from_surface_and_grasp_axis():
    f = table_frame()
    assert np.allclose(f.y_hat_w, [0, 0, 1])  # surface normal
    assert np.allclose(f.z_hat_w, [0, -1, 0])  # grasp axis
    assert np.allclose(f.x_hat_w, np.cross(f.y_hat_w, f.z_hat_w))  # x̂ = ŷ × ẑ
    assert np.allclose(f.x_hat_w, [1, 0, 0])
    # A point 0.12 m above the table has task height y = 0.12.
    p = f.point_to_task([0.6, 0.3, 0.82])
    assert np.allclose(p, [0.1, 0.12, -0.3])


def test_tilted_surface_normal_is_surface_z():
    q = quat_from_axis_angle([1, 0, 0], math.radians(30))
    n = quat_to_matrix(q) @ [0, 0, 1]
    axis = np.cross(n, [1, 0, 0])  # in the surface plane
    f = TaskFrame.from_surface([0, 0, 0], q, axis)
    assert np.allclose(f.y_hat_w, n)
    assert abs(f.z_hat_w @ n) < 1e-12


def test_grasp_axis_slightly_tilted_is_projected_and_strongly_tilted_rejected():
    f = TaskFrame.from_surface([0, 0, 0], [0, 0, 0, 1], [0, 1, 0.05])
    assert np.allclose(f.z_hat_w, [0, 1, 0])
    with pytest.raises(ValueError, match="tilted"):
        TaskFrame.from_surface([0, 0, 0], [0, 0, 0, 1], [0, 1, 1])


def test_origin_is_projected_onto_the_surface():
    f = table_frame(origin=[0.4, 0.2, 1.0])
    assert np.allclose(f.origin_w, [0.4, 0.2, 0.7])


@settings(max_examples=60)
@given(unit_quat, vec3, vec3, vec3)
def test_transforms_round_trip(q, pos, p, s):
    n = quat_to_matrix(q)[:, 2]
    helper = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    axis = np.cross(n, helper)
    f = TaskFrame.from_surface(pos, q, axis)
    assert np.allclose(f.point_to_world(f.point_to_task(p)), p, atol=1e-9)
    assert np.allclose(f.rotation_wt @ f.vector_to_task(s), s, atol=1e-9)
    assert np.isclose(np.linalg.norm(f.vector_to_task(s)), np.linalg.norm(s))
    # Heights are distances to the surface plane.
    assert np.isclose(f.point_to_task(p)[1], (p - pos) @ n, atol=1e-9)


def test_wrench_projection_and_torque_move_match_3d_cross_product():
    f = table_frame()
    sensor = np.array([0.55, 0.0, 0.95])
    grip = np.array([0.55, 0.0, 0.82])  # 13 cm below the sensor
    contact = np.array([0.62, 0.0, 0.70])  # rod tip on the table
    force = np.array([0.18, 0.0, 0.75])  # surface force on the rod
    torque_sensor = np.cross(contact - sensor, force)
    w = f.planar_wrench_at_gripping_point(force, torque_sensor, sensor, grip)
    expected = np.cross(contact - grip, force) @ f.z_hat_w
    assert np.isclose(w.tau_nm, expected)
    # (3.5)/(4.24): τ = r_x f_y − r_y f_x with r = c − g in task coordinates.
    r = f.point_to_task(contact)[:2] - f.point_to_task(grip)[:2]
    assert np.isclose(w.tau_nm, r[0] * w.f_y_n - r[1] * w.f_x_n)
    assert (w.f_x_n, w.f_y_n) == pytest.approx((0.18, 0.75))


def test_torque_at_gripping_point_rejects_nan():
    with pytest.raises(ValueError, match="t_x_m"):
        torque_at_gripping_point(0.1, 0.0, 1.0, float("nan"), 0.0)
    with pytest.raises(ValueError, match="force_w"):
        table_frame().project_wrench([0, float("inf"), 0], [0, 0, 0])
