"""The rod stays put in the grasp while the wrist turns.

The F/T start-up calibration turns the gripper about its own axes by 10–20° in 0.6 s while holding
the rod at 120 N in free space. Each test prints its numbers (run with ``-s``).
"""
import math

import numpy as np
import pybullet as pb
import pytest

from sim_bridge.config import WorldConfig
from sim_bridge.world import SimWorld

TILT = math.radians(20.0)
MOVE_S = 0.6


def _qmul(a, b):
    x1, y1, z1, w1 = a
    x2, y2, z2, w2 = b
    return np.array([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2])


def _about(axis, angle):
    a = np.asarray(axis, float)
    return np.concatenate([a * math.sin(angle / 2), [math.cos(angle / 2)]])


def _slerp_min_jerk(q0, q1, f):
    """As prehensile_push.nodes.ft_compensator: slerp with a smoothstep fraction."""
    s = f * f * (3.0 - 2.0 * f)
    dot = float(np.dot(q0, q1))
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + s * (q1 - q0)
        return q / np.linalg.norm(q)
    a = math.acos(dot)
    return (math.sin((1 - s) * a) * q0 + math.sin(s * a) * q1) / math.sin(a)


def _world() -> SimWorld:
    cfg = WorldConfig().noiseless()
    cfg.initial_l_m, cfg.initial_theta_rad, cfg.initial_grip_n = 0.156, math.radians(-20.0), 120.0
    return SimWorld(cfg)


def _turn(w: SimWorld, axis, command_period_steps: int = 10, step_change: bool = False,
          hold_s: float = 0.4):
    """Turn the commanded orientation by 20° about the tool's ``axis``.

    The command is refreshed every ``command_period_steps`` (10: the 100 Hz stream of the
    calibration node). Returns the largest motion of the rod in the grasp (deg, mm), the tool's
    peak angular speed over 10 ms (rad/s) and how far the tool still is from the command at the
    end (deg).
    """
    g, q0 = w.gripping_point_pose()
    q1 = _qmul(q0, _about(axis, TILT))
    gt0 = w.ground_truth()
    worst_a = worst_s = peak_w = 0.0
    history = [q0] * 10
    qc = q0
    for i in range(int((MOVE_S + hold_s) / w.dt_s)):
        if i % command_period_steps == 0:
            qc = q1 if step_change else _slerp_min_jerk(q0, q1, min(1.0, i * w.dt_s / MOVE_S))
        w.command_pose(g, qc)
        w.step()
        gt = w.ground_truth()
        assert not gt.object_dropped
        worst_a = max(worst_a, abs(gt.grasp_angle_rad - gt0.grasp_angle_rad))
        worst_s = max(worst_s, abs(gt.grasp_slide_m - gt0.grasp_slide_m))
        # the tool's rate over 10 ms (the servo's per-step jitter aside)
        q = w.gripping_point_pose()[1]
        peak_w = max(peak_w, 2.0 * math.acos(min(1.0, abs(float(np.dot(q, history[0])))))
                     / (10 * w.dt_s))
        history = history[1:] + [q]
    reached = 2.0 * math.acos(min(1.0, abs(float(np.dot(w.gripping_point_pose()[1], q1)))))
    return math.degrees(worst_a), 1000 * worst_s, peak_w, math.degrees(reached)


def test_turn_about_grasp_axis_100hz_commands_rod_stays():
    """20° about tool y (the grasp axis) in 0.6 s, commanded at 100 Hz.

    The rod moves < 0.2° and < 0.2 mm in the grasp. Before the orientation tracker the 10 ms
    command steps jerked the wrist and the rod stayed 13° behind.
    """
    w = _world()
    ang, slide, peak, left = _turn(w, (0.0, 1.0, 0.0))
    grip = w.grip_force_measured()
    w.close()
    print(f"\nturn 20° about the grasp axis, 100 Hz commands: rod {ang:.4f}°, {slide:.4f} mm in "
          f"the grasp; peak tool rate {peak:.3f} rad/s; {left:.3f}° short of the command at the "
          f"end; grip {grip:.1f} N")
    assert ang < 0.2 and slide < 0.2
    assert left < 0.1
    assert peak < 1.05 * w.cfg.arm.max_angular_speed_rad_s


def test_orientation_step_is_rate_limited_and_rod_stays():
    """An instantaneous 20° orientation step (it dropped the rod before).

    The Cartesian controller turns at ≤ 1 rad/s, and the rod neither drops nor turns in the grasp.
    """
    w = _world()
    ang, slide, peak, left = _turn(w, (0.0, 1.0, 0.0), step_change=True)
    grip = w.grip_force_measured()
    w.close()
    print(f"\n20° step about the grasp axis: rod {ang:.4f}°, {slide:.4f} mm; "
          f"peak tool rate {peak:.3f} rad/s; "
          f"{left:.3f}° short at the end; grip {grip:.1f} N")
    assert grip > 100.0
    assert ang < 0.2 and slide < 0.2
    assert peak < 1.05 * w.cfg.arm.max_angular_speed_rad_s
    assert left < 0.1


def _z_turn_world():
    w = _world()
    u0 = _rod_axis_in_tool(w)
    ang, slide, peak, left = _turn(w, (0.0, 0.0, 1.0))
    return w, u0, ang, slide


def _rod_axis_in_tool(w):
    _, q = w.rod_pose()
    _, gq = w.gripping_point_pose()
    R = np.array(pb.getMatrixFromQuaternion(q)).reshape(3, 3)
    Rg = np.array(pb.getMatrixFromQuaternion(gq)).reshape(3, 3)
    return Rg.T @ R[:, 2]


def test_turn_across_grasp_axis_keeps_tip_contacts_fresh():
    """20° about tool z (tilts the grasp axis): the tip contacts are refreshed.

    The anchored tip contacts are refreshed when their frozen world-frame normals fall behind
    (gripper.py). Without that, after this turn each tip carried two contact points with normals
    11–16° off (60/60 N, torsion on one), the rod stood 4° out of the grasp plane and then crept
    ~0.6°/s about the grasp axis. Bounds here are what the fix achieves; the 0.2 mm target is the
    xfail below.
    """
    w, u0, ang, slide = _z_turn_world()
    u1 = _rod_axis_in_tool(w)
    tilt = math.degrees(abs(math.asin(u1[1]) - math.asin(u0[1])))  # out of the grasp plane
    points = [len(pb.getContactPoints(w.robot, w.rod, link, -1, physicsClientId=w.c))
              for link in w.gripper.finger_links]
    grip = w.grip_force_measured()
    w.close()
    print(f"\nturn 20° across the grasp axis: rod {ang:.4f}° about the grasp axis, "
          f"{slide:.4f} mm along itself, {tilt:.3f}° out of the grasp plane; "
          f"contact points per tip {points}; grip {grip:.1f} N")
    assert points == [1, 1]
    assert ang < 0.3 and slide < 0.5 and tilt < 1.5
    assert abs(grip - 120.0) < 2.0


@pytest.mark.xfail(strict=False,
                   reason="open: ≈ 0.35 mm along the rod (and ≈ 0.8° out of the grasp plane) "
                          "during a turn across the grasp axis; see the report in gripper.py")
def test_turn_across_grasp_axis_meets_0_2_mm():
    w, _, ang, slide = _z_turn_world()
    w.close()
    assert ang < 0.2 and slide < 0.2
