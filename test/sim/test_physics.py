"""Physics validation of the simulated world (issue 4). Each test asserts a measured number and prints it
(run with ``-s`` to see them)."""
import numpy as np
import pytest

from sim_bridge.config import WorldConfig
from sim_bridge.world import SimWorld


def make(rigid_arm: bool = False, **kw) -> SimWorld:
    cfg = WorldConfig().noiseless()
    if rigid_arm:  # grasp-only tests: keep the arm out of the measurement
        cfg.arm.cartesian_stiffness_n_m = None
    for k, v in kw.items():
        setattr(cfg, k, v)
    return SimWorld(cfg)


def push_to_force(w: SimWorld, f_d: float, y_dot: float = -0.01, dx: float = 0.0, max_s: float = 3.0,
                  settle_s: float = 0.0, hold_band: float = 0.0):
    """A minimal damping-control descent on the true contact force (equilibrium law ẏ = ẏ_d(1 − f_y/f_d)),
    for physics tests only; stops when f_y is within the band (or runs max_s)."""
    g, q = w.gripping_point_pose()
    T = w.task_frame()
    cmd = g.copy()
    for i in range(int(max_s / w.dt_s)):
        f_y = max(w.ground_truth().contact_force[1], 0.0)
        s = np.clip(1.0 - f_y / f_d, -1.0, 1.0)
        cmd = cmd + (y_dot * s * T[:, 1] + dx * T[:, 0]) * w.dt_s
        w.command_pose(cmd, q)
        w.step()
        if hold_band and abs(f_y - f_d) < hold_band and i * w.dt_s > settle_s:
            break
    return cmd, q


def hold(w, cmd, q, seconds):
    for _ in range(int(seconds / w.dt_s)):
        w.command_pose(cmd, q)
        w.step()


# 1 ---------------------------------------------------------------------------------------------------
def breakaway_torque(N: float, material: str = "wood") -> tuple:
    w = make(rigid_arm=True, gravity_m_s2=0.0, initial_grip_n=N, material=material, settle_s=0.2)
    z = w.task_frame()[:, 2]
    model = w.gripper.torsion_limit(N)
    rate = 2.0 * model  # N·m/s: break expected after 0.5 s
    a0 = w.ground_truth().grasp_angle_rad
    tau = 0.0
    for i in range(1500):
        tau = rate * i * w.dt_s
        w.apply_external_force(np.zeros(3), None, torque_world=tau * z)
        w.step()
        if abs(w.ground_truth().grasp_angle_rad - a0) > np.radians(0.05):
            break
    w.close()
    return tau, model


@pytest.mark.parametrize("material", ["wood", "pla"])
def test_breakaway_torque_linear_in_grip(material):
    grips = [10.0, 40.0, 80.0, 120.0]
    taus, models = zip(*[breakaway_torque(N, material) for N in grips])
    taus, models = np.array(taus), np.array(models)
    slope = float(np.sum(taus * np.array(grips)) / np.sum(np.array(grips) ** 2))
    print(f"\n[{material}] break-away torque {np.round(taus, 4)} N·m at N = {grips}; model {np.round(models, 4)};"
          f" slope {slope * 1000:.3f} mN·m/N (model μ_t = {models[0] / grips[0] * 1000:.3f})")
    np.testing.assert_allclose(taus, models, rtol=0.10)  # each point within 10 % of μ_t·N (γ = 0)
    assert abs(slope / (models[0] / grips[0]) - 1.0) < 0.05


# 2 ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("N", [5.0, 40.0])
def test_translational_breakaway_is_2_mu_N(N):
    w = make(rigid_arm=True, gravity_m_s2=0.0, initial_grip_n=N, settle_s=0.2)
    d = -w.task_frame()[:, 1]  # along the (vertical) rod, out of the grasp
    model = 2 * w.material.tip_mu_g * N
    rate = 2.0 * model
    s0 = w.ground_truth().grasp_slide_m  # rod relative to the gripper (the arm itself is compliant)
    F = 0.0
    for i in range(1500):
        F = rate * i * w.dt_s
        w.apply_external_force(F * d, w.rod_pose()[0])
        w.step()
        if abs(w.ground_truth().grasp_slide_m - s0) > 0.0002:
            break
    w.close()
    print(f"\nN = {N}: translational break-away {F:.3f} N, 2·μ_g·N = {model:.3f} N (ratio {F / model:.3f})")
    assert abs(F / model - 1.0) < 0.10


# 3 ---------------------------------------------------------------------------------------------------
def test_static_push_wrench_matches_contact_and_eq_4_24():
    w = make(initial_theta_rad=np.radians(-20.0), initial_grip_n=120.0)
    cmd, q = push_to_force(w, 2.0, y_dot=-0.02, max_s=2.0)
    hold(w, cmd, q, 0.3)
    acc = []
    for _ in range(300):
        w.command_pose(cmd, q)
        w.step()
        T = w.task_frame()
        s_pos, s_quat = w.wrist_sensor_pose()
        import pybullet as pb
        Rs = np.array(pb.getMatrixFromQuaternion(s_quat)).reshape(3, 3)
        f_raw, t_raw = w.wrist_wrench_raw()
        f_pl, t_pl = w.payload_wrench(include_rod=True)
        f_task = T.T @ (Rs @ (f_raw - f_pl))  # compensated, in the task frame
        t_task = T.T @ (Rs @ (t_raw - t_pl))
        gt = w.ground_truth()
        g, _ = w.gripping_point_pose()
        t_vec = T.T @ (g - s_pos)  # sensor -> gripping point
        rx, ry = gt.r_task
        fx, fy = gt.contact_force[0], gt.contact_force[1]
        tau_g = rx * fy - ry * fx  # (4.24)
        tau_w = tau_g + (t_vec[0] * fy - t_vec[1] * fx)  # (4.25) solved for the wrist torque
        acc.append([f_task[0], f_task[1], fx, fy, t_task[2], tau_w, tau_g])
    a = np.mean(np.array(acc), axis=0)
    w.close()
    print(f"\nstatic push: wrist f = ({a[0]:.4f}, {a[1]:.4f}) N, table f = ({a[2]:.4f}, {a[3]:.4f}) N; "
          f"wrist τ_z = {a[4]:.5f} N·m, (4.24)+(4.25) = {a[5]:.5f} N·m (τ at g = {a[6]:.5f})")
    assert a[3] > 1.0
    assert np.hypot(a[0] - a[2], a[1] - a[3]) < 0.05 * np.hypot(a[2], a[3])
    assert abs(a[4] - a[5]) < 0.05 * abs(a[5])
