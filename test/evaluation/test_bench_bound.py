"""The estimator bench's Cramér–Rao bound: σ_z of one sample, checked by Monte Carlo.

bench_run.z_noise_sigma_m propagates the simulated ATI's per-axis white noise through a
linearisation; here the same noise goes sample by sample through the core's own chain (the
planar wrench at the gripping point, 4.25, and z of 4.26), and the spread must agree.
"""
import numpy as np

from prehensile_push.bench_run import ESTIMATION, z_noise_sigma_m
from prehensile_push.core import TaskFrame
from prehensile_push.core.estimator import virtual_measurement
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario
from sim_bridge.floats import rot
from sim_bridge.scenario_world import world_config
from sim_bridge.world import SimWorld


def test_z_noise_sigma_matches_monte_carlo_through_the_core():
    scenario = load_scenario(scenario_file(ESTIMATION))
    sigma_z = z_noise_sigma_m(scenario)
    config = world_config(scenario)
    world = SimWorld(config)
    s_pos, s_quat = world.wrist_sensor_pose()
    g_pos, g_quat = world.gripping_point_pose()
    surface_pos, surface_quat = world.surface_pose()
    world.close()
    R = rot(s_quat)
    frame = TaskFrame.from_surface(surface_pos, surface_quat, rot(g_quat)[:, 1])
    r_y = -float(frame.point_to_task(g_pos)[1])
    ati = config.ati
    sigma = np.array([*ati.noise_force_n, *ati.noise_torque_nm])
    rng = np.random.default_rng(0)
    f_y = 0.75
    # the noiseless wrench of a vertical push f_y at r_x = 0, expressed about the sensor
    y_hat = frame.rotation_wt[:, 1]
    base_f = f_y * y_hat
    base_t = np.cross(g_pos - s_pos, base_f)
    z = []
    for noise in rng.standard_normal((4000, 6)) * sigma:
        f_w = base_f + R @ noise[:3]
        t_w = base_t + R @ noise[3:]
        planar = frame.planar_wrench_at_gripping_point(f_w, t_w, s_pos, g_pos)
        z.append(virtual_measurement(planar.f_x_n, planar.f_y_n, planar.tau_nm, r_y))
    measured = float(np.std(z))
    print(f"\nσ_z per sample: linearised {sigma_z * 1e3:.2f} mm, "
          f"Monte Carlo {measured * 1e3:.2f} mm")
    assert abs(measured / sigma_z - 1.0) < 0.05
