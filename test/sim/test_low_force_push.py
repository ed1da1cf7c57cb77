"""The rod pushing on the table at the pivoting primitives' low force (f_y ≈ 0.75 N), noiseless.

The wrist wrench the estimator works from must be steady and consistent with the contact
(world.py, sensors.py).

Before the fix (seed 6a856da) the rod–table contact chattered (present every other 1 ms step) at
some angles, the per-sample wrench had a std of 20–48 N on f_y, and a γ = 30 1/s low-pass of it —
what the controllers use — left the friction cone and put the virtual measurement
z = (τ + r_y·f_x)/f_y centimetres off r_x.
"""
import math

import numpy as np
import pybullet as pb
import pytest

from prehensile_push.core import TaskFrame
from sim_bridge.config import RodConfig, WorldConfig
from sim_bridge.world import SimWorld

GAMMA = 30.0  # 1/s, the controllers' wrench low-pass
F_D = 0.75  # N


def planar_wrench(w: SimWorld):
    """Return the compensated wrist wrench as the planar (f_x, f_y, τ) at the gripping point.

    Compensated: true minus the static payload; in the task frame built from the surface and the
    tool's y axis.
    """
    f, t = w.wrist_wrench_true()
    fp, tp = w.payload_wrench(True)
    s_pos, s_q = w.wrist_sensor_pose()
    Rs = np.array(pb.getMatrixFromQuaternion(s_q)).reshape(3, 3)
    g, gq = w.gripping_point_pose()
    Rg = np.array(pb.getMatrixFromQuaternion(gq)).reshape(3, 3)
    sp, sq = w.surface_pose()
    T = TaskFrame.from_surface(sp, sq, Rg[:, 1])
    pw = T.planar_wrench_at_gripping_point(Rs @ (f - fp), Rs @ (t - tp), s_pos, g)
    return np.array([pw.f_x_n, pw.f_y_n, pw.tau_nm])


@pytest.mark.parametrize("theta_deg", [-40.0, -20.0, 0.0, 20.0, 40.0])
def test_low_force_push_wrench_is_steady_and_consistent(theta_deg):
    cfg = WorldConfig(initial_l_m=0.16, initial_theta_rad=math.radians(theta_deg),
                      rod=RodConfig(length_m=0.30)).noiseless()
    w = SimWorld(cfg)
    dt = w.dt_s
    a = 1.0 - math.exp(-GAMMA * dt)  # exact ZOH gain of the first-order low-pass
    g, q = w.gripping_point_pose()
    n = w.task_frame()[:, 1]
    cmd = g.copy()
    filt = np.zeros(3)
    # descend on the filtered wrist f_y (the damping law of the primitives, ≤ 2 cm/s), command
    # every step
    for _ in range(4000):
        filt += a * (planar_wrench(w) - filt)
        cmd = cmd - 0.02 * float(np.clip(1.0 - filt[1] / F_D, -1.0, 1.0)) * n * dt
        w.command_pose(cmd, q)
        w.step()
    # hold the command
    rows = []
    for _ in range(1000):
        w.command_pose(cmd, q)
        w.step()
        s = planar_wrench(w)
        filt += a * (s - filt)
        gt = w.ground_truth()
        rows.append([*s, *filt, gt.r_task[0], gt.r_task[1], float(gt.in_contact)])
    w.close()
    A = np.array(rows)
    s, fl, rx, ry, contact = A[:, 0:3], A[:, 3:6], A[:, 6], A[:, 7], A[:, 8]
    mu = cfg.table.mu_s
    # 1 s averages: z from the averaged wrench matches the true r_x
    fx, fy, tau = s.mean(axis=0)
    z_avg = (tau + ry.mean() * fx) / fy
    # the low-passed wrench over the last 0.5 s, sample by sample
    last = slice(-500, None)
    z_f = (fl[last, 2] + ry[last] * fl[last, 0]) / fl[last, 1]
    cone = np.abs(fl[last, 0]) / fl[last, 1]
    print(f"\nθ = {theta_deg:+.0f}°: contact fraction {contact.mean():.3f}; f_y mean {fy:.4f} N, "
          f"per-sample std f_x {s[:, 0].std():.4f} N, f_y {s[:, 1].std():.4f} N, "
          f"τ {s[:, 2].std():.5f} N·m; z_avg − r_x {1000 * (z_avg - rx.mean()):+.4f} mm; "
          f"filtered: max |f_x|/f_y {cone.max():.3f} (μ_s {mu}), "
          f"max |z − r_x| {1000 * np.max(np.abs(z_f - rx[last])):.4f} mm")
    assert contact.mean() > 0.99
    assert abs(fy - F_D) < 0.05
    assert abs(z_avg - rx.mean()) < 0.0005
    assert np.all(fl[last, 1] > 0.5 * F_D)
    assert np.all(cone <= mu + 0.05)
    assert np.max(np.abs(z_f - rx[last])) < 0.001
