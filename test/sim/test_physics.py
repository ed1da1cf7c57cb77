"""Physics validation of the simulated world (issue 4).

Each test asserts a measured number and prints it (run with ``-s`` to see them).
"""
import numpy as np
import pytest

from sim_bridge.config import MATERIALS, WorldConfig
from sim_bridge.world import SimWorld


def make(rigid_arm: bool = False, **kw) -> SimWorld:
    cfg = WorldConfig().noiseless()
    if rigid_arm:  # grasp-only tests: keep the arm out of the measurement
        cfg.arm.cartesian_stiffness_n_m = None
    for k, v in kw.items():
        setattr(cfg, k, v)
    return SimWorld(cfg)


def push_to_force(w: SimWorld, f_d: float, y_dot: float = -0.02, x_dot: float = 0.0,
                  seconds: float = 1.5, gamma: float = 20.0, log=None):
    """Run a minimal 100 Hz damping-control loop on the (pre-filtered) true contact force.

    Equilibrium law ẏ = ẏ_d(1 − f_y/f_d) (METHOD.md), plus a constant sideways rate — for physics
    tests only.
    """
    g, q = w.gripping_point_pose()
    T = w.task_frame()
    cmd = g.copy()
    f_hat, v = 0.0, 0.0
    for i in range(int(seconds / w.dt_s)):
        f_y = w.ground_truth().contact_force[1]
        f_hat += gamma * (f_y - f_hat) * w.dt_s
        if i % 10 == 0:
            v = y_dot * float(np.clip(1.0 - f_hat / f_d, -1.0, 1.0))
        cmd = cmd + (v * T[:, 1] + x_dot * T[:, 0]) * w.dt_s
        w.command_pose(cmd, q)
        w.step()
        if log is not None:
            log.append(w.ground_truth())
    return cmd, q


def hold(w, cmd, q, seconds):
    for _ in range(int(seconds / w.dt_s)):
        w.command_pose(cmd, q)
        w.step()


# 1 -----------------------------------------------------------------------------------------------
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
def test_breakaway_torque_follows_the_soft_finger_law(material):
    """τ_max = μ_t·N^(1+γ) (config.py: γ = 1/4 from the tips' Hertzian patch), point by point."""
    grips = [10.0, 40.0, 80.0, 120.0]
    taus, models = zip(*[breakaway_torque(N, material) for N in grips])
    taus, models = np.array(taus), np.array(models)
    exponent = float(np.polyfit(np.log(grips), np.log(taus), 1)[0])
    gamma = MATERIALS[material].torsion_gamma
    print(f"\n[{material}] break-away torque {np.round(taus, 4)} N·m at N = {grips}; model "
          f"{np.round(models, 4)}; fitted exponent {exponent:.3f} (model 1 + γ = {1 + gamma:.3f})")
    np.testing.assert_allclose(taus, models, rtol=0.10)  # each point within 10 % of μ_t·N^(1+γ)
    assert abs(exponent - (1.0 + gamma)) < 0.05


# 2 -----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("N", [5.0, 40.0])
def test_translational_breakaway_is_2_mu_N(N):
    w = make(rigid_arm=True, gravity_m_s2=0.0, initial_grip_n=N, settle_s=0.2)
    d = -w.task_frame()[:, 1]  # along the (vertical) rod, out of the grasp
    model = 2 * w.material.tip_mu_g * N
    rate = 2.0 * model
    # rod relative to the gripper (the arm itself is compliant)
    s0 = w.ground_truth().grasp_slide_m
    F = 0.0
    for i in range(1500):
        F = rate * i * w.dt_s
        w.apply_external_force(F * d, w.rod_pose()[0])
        w.step()
        if abs(w.ground_truth().grasp_slide_m - s0) > 0.0002:
            break
    w.close()
    print(f"\nN = {N}: translational break-away {F:.3f} N, 2·μ_g·N = {model:.3f} N "
          f"(ratio {F / model:.3f})")
    assert abs(F / model - 1.0) < 0.10


# 3 -----------------------------------------------------------------------------------------------
def test_static_push_wrench_matches_contact_and_eq_4_24():
    w = make(initial_theta_rad=np.radians(-10.0), initial_grip_n=120.0)
    cmd, q = push_to_force(w, 2.0, y_dot=-0.02, seconds=1.5)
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
    print(f"\nstatic push: wrist f = ({a[0]:.4f}, {a[1]:.4f}) N, "
          f"table f = ({a[2]:.4f}, {a[3]:.4f}) N; "
          f"wrist τ_z = {a[4]:.5f} N·m, (4.24)+(4.25) = {a[5]:.5f} N·m (τ at g = {a[6]:.5f})")
    assert a[3] > 1.0
    assert np.hypot(a[0] - a[2], a[1] - a[3]) < 0.05 * np.hypot(a[2], a[3])
    assert abs(a[4] - a[5]) < 0.05 * abs(a[5])


# 4 -----------------------------------------------------------------------------------------------
def test_rod_held_at_n_max_under_p1_force_and_in_free_space():
    w = make(initial_theta_rad=np.radians(-45.0), initial_grip_n=120.0)
    gt0 = w.ground_truth()
    # free space, 2 s (gravity on): no drift in the grasp
    hold(w, *w.gripping_point_pose(), 2.0)
    gt1 = w.ground_truth()
    free_ang = np.degrees(abs(gt1.grasp_angle_rad - gt0.grasp_angle_rad))
    free_slide = 1000 * abs(gt1.grasp_slide_m - gt0.grasp_slide_m)
    # P1 contact force (f_y = 0.75 N) held for 5 s at N_max
    log = []
    push_to_force(w, 0.75, y_dot=-0.02, seconds=1.0)
    gt2 = w.ground_truth()
    push_to_force(w, 0.75, y_dot=-0.02, seconds=5.0, log=log)
    gt3 = w.ground_truth()
    fy = np.mean([g.contact_force[1] for g in log[-1000:]])
    ang = np.degrees(abs(gt3.grasp_angle_rad - gt2.grasp_angle_rad))
    slide = 1000 * abs(gt3.grasp_slide_m - gt2.grasp_slide_m)
    depth = w.gripper.tip_depth.mean()
    w.close()
    print(f"\nfree space 2 s at 120 N: {free_ang:.4f}°, {free_slide:.4f} mm; "
          f"P1 push (f_y = {fy:.3f} N, θ = {np.degrees(gt3.theta_rad):.2f}°) 5 s at 120 N: "
          f"{ang:.4f}°, {slide:.4f} mm; tip deformation "
          f"{depth * 1000:.3f} mm vs √(N/k) = {np.sqrt(120 / 3.2e7) * 1000:.3f} mm")
    assert abs(fy - 0.75) < 0.05
    assert ang < 0.2 and slide < 0.5
    assert free_ang < 0.2 and free_slide < 0.5
    assert abs(depth / np.sqrt(120 / 3.2e7) - 1) < 0.05  # soft tip: f = k·Δx²


def test_free_space_no_drift_at_light_grip():
    w = make(initial_theta_rad=0.0, initial_grip_n=5.0)
    gt0 = w.ground_truth()
    hold(w, *w.gripping_point_pose(), 3.0)
    gt1 = w.ground_truth()
    w.close()
    slide = 1000 * abs(gt1.grasp_slide_m - gt0.grasp_slide_m)
    ang = np.degrees(abs(gt1.grasp_angle_rad - gt0.grasp_angle_rad))
    print(f"\nfree space 3 s at 5 N, rod vertical: {ang:.4f}°, {slide:.4f} mm")
    assert ang < 0.2 and slide < 0.5


# 5 -----------------------------------------------------------------------------------------------
def test_cartesian_controller_tracks_2cm_s_ramp():
    w = make()
    g, q = w.gripping_point_pose()
    n = w.task_frame()[:, 1]
    errs = []
    for i in range(2000):
        cmd = g + n * 0.02 * (i + 1) * w.dt_s  # 2 cm/s along +ŷ, free space
        w.command_pose(cmd, q)
        w.step()
        errs.append(w.tracking_error_m())
    w.close()
    errs = np.array(errs)
    print(f"\nramp 2 cm/s along ŷ: max tracking error {errs[50:].max() * 1000:.4f} mm, "
          f"mean {errs[50:].mean() * 1000:.4f} mm")
    assert errs[50:].max() < 0.001


# 6 -----------------------------------------------------------------------------------------------
def test_p1_pivots_toward_larger_theta_with_light_grip():
    w = make(initial_theta_rad=np.radians(25.0), initial_grip_n=5.0)
    th0 = w.ground_truth().theta_rad
    push_to_force(w, 0.75, y_dot=-0.02, seconds=2.5)
    gt = w.ground_truth()
    w.close()
    print(f"\nP1 physics: θ {np.degrees(th0):.2f}° → {np.degrees(gt.theta_rad):.2f}° "
          f"(axis {np.degrees(gt.axis_theta_rad):.2f}°),"
          f" f_y = {gt.contact_force[1]:.3f} N, grip 5 N")
    assert gt.in_contact
    assert np.degrees(gt.theta_rad - th0) > 5.0


def test_p2_pivots_through_zero_inside_friction_cone():
    w = make(initial_theta_rad=np.radians(5.0), initial_grip_n=5.0)
    alpha = np.degrees(np.arctan(w.cfg.table.mu_s))
    push_to_force(w, 0.75, y_dot=-0.02, seconds=1.6)  # touch down (2 cm clearance)
    gt0 = w.ground_truth()
    log = []
    push_to_force(w, 0.75, y_dot=-0.02, x_dot=0.01, seconds=2.5, log=log)
    gt = w.ground_truth()
    w.close()
    th = np.degrees([g.theta_rad for g in log])
    tip_slip = 1000 * abs(np.dot(gt.contact_point_world - gt0.contact_point_world,
                                 [1.0, 0.0, 0.0]))
    print(f"\nP2 physics: θ {np.degrees(gt0.theta_rad):.2f}° → {th[-1]:.2f}° "
          f"(α = {alpha:.1f}°), tip slip on the table"
          f" {tip_slip:.2f} mm over a 25 mm sideways motion")
    assert np.degrees(gt0.theta_rad) > 2.0 and th[-1] < -2.0 and np.max(np.abs(th)) < alpha
    assert tip_slip < 3.0
