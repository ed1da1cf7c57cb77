"""Sliding S at the physics level (noiseless, no nodes).

The rod pushed along its axis against the table with the gripper at 45° (Table 5.1) and a light
grip slides in the grasp, its tip stuck on the table, without tilting or dropping.

The failure this guards against (s_to_10cm / s_to_6cm before the fix): with the grip at
N_min = 1 N the rod slid from 15.6 to 11.3 cm, then its axis tilted (−6°) and the world reported
object_dropped. Cause: a *round* rod pinched between two spherical tips squeezes out sideways
while it slides (config.RodConfig, world.py): each tip pushes along the line of centres, so a
sideways offset δ gives 2N·δ/(R_tip + r) outwards, and during the axial slip Coulomb friction
opposes a sideways motion only with the slip's sideways share — the offset grows by e every few
millimetres of slide, independent of N and of the speed. The rod now has a square section where
it is held (flat faces to the tips: a sphere on a face pushes along the face normal, the pinch is
neutral) and keeps its rounded tip for the table contact.
"""
import math

import numpy as np
import pytest

from sim_bridge.config import RodConfig, WorldConfig
from sim_bridge.world import SimWorld

F_D = 4.0  # N, Table 5.1 (S)
Y_DOT = -0.04  # m/s


def _world(section: str) -> SimWorld:
    cfg = WorldConfig(rod=RodConfig(length_m=0.30, section=section), initial_l_m=0.156,
                      initial_theta_rad=0.0, gripper_vs_normal_rad=math.radians(45.0),
                      initial_grip_n=50.0).noiseless()
    return SimWorld(cfg)


def _push(w: SimWorld, seconds: float, cmd, q, l_stop: float = 0.0, log=None):
    """Push under damping control on the (pre-filtered) true f_y at 100 Hz.

    ẏ = ẏ_d·(1 − f_y/f_d) (METHOD.md).
    """
    n = w.task_frame()[:, 1]
    f_hat, v = 0.0, 0.0
    if log is not None and log:
        f_hat = log[-1].contact_force[1]
    for i in range(int(seconds / w.dt_s)):
        gt = w.ground_truth()
        f_hat += 20.0 * (gt.contact_force[1] - f_hat) * w.dt_s
        if i % 10 == 0:
            v = Y_DOT * float(np.clip(1.0 - f_hat / F_D, -1.0, 1.0))
        cmd = cmd + v * n * w.dt_s
        w.command_pose(cmd, q)
        w.step()
        if log is not None:
            log.append(gt)
        if gt.object_dropped or gt.l_m < l_stop:
            break
    return cmd


def _slide(section: str, grip_n: float, seconds: float = 3.0):
    w = _world(section)
    g, q = w.gripping_point_pose()
    log = []
    cmd = _push(w, 2.0, g.copy(), q, log=log)  # rigid grasp (50 N): touch down, f_y → 4 N
    gt0 = w.ground_truth()
    w.command_grip_force(grip_n)
    log = [gt0]
    _push(w, seconds, cmd, q, l_stop=0.065, log=log)
    gt1 = w.ground_truth()
    w.close()
    tilt = max(abs(math.degrees(g_.axis_theta_rad - gt0.axis_theta_rad)) for g_ in log)
    f_y = np.mean([g_.contact_force[1] for g_ in log[len(log) // 2:]])
    return gt0, gt1, tilt, f_y, log


@pytest.mark.parametrize("grip_n", [1.0, 2.0, 3.0])
def test_s_rod_slides_in_grasp_without_tilting_or_dropping(grip_n):
    gt0, gt1, tilt, f_y, log = _slide("square", grip_n)
    slid = 1000 * (gt0.l_m - gt1.l_m)
    dropped = any(g_.object_dropped for g_ in log)
    mu_g = 0.8
    print(f"\nS physics, grip {grip_n} N, gripper 45°: l {100 * gt0.l_m:.2f} → "
          f"{100 * gt1.l_m:.2f} cm (slid {slid:.1f} mm),"
          f" max axis tilt {tilt:.3f}°, f_y {f_y:.2f} N (2·μ_g·N = {2 * mu_g * grip_n:.2f} N), "
          f"dropped {dropped}")
    assert gt0.in_contact and abs(gt0.contact_force[1] - F_D) < 0.2
    assert not dropped and gt1.in_contact
    assert tilt < 1.0
    # the push exceeds the grasp's translational limit: it slides
    if 2 * mu_g * grip_n < F_D - 0.5:
        assert slid > (50.0 if grip_n <= 1.0 else 10.0)
    else:  # 3 N: 2·μ_g·N = 4.8 N > the 4 N push: the grasp holds
        assert abs(slid) < 1.0


def test_round_rod_squeezes_out_of_spherical_tips_while_sliding():
    """The mechanism, kept on record: the capsule rod (section "round") at 1 N tilts out of the
    grasp within a few centimetres of slide (measured before the fix: off-axis offset e-folding
    every 6–8 mm of slide)."""
    gt0, gt1, tilt, f_y, log = _slide("round", 1.0, seconds=3.5)
    dropped = any(g_.object_dropped for g_ in log)
    print(f"\nround rod, 1 N: l {100 * gt0.l_m:.2f} → {100 * gt1.l_m:.2f} cm, "
          f"max axis tilt {tilt:.2f}°, dropped {dropped}")
    assert tilt > 1.0 or dropped
