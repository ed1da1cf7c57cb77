"""The rod's own inertia in the wrist reading, against a known acceleration (issue 9, item 1).

The gripper shakes the held rod up and down in free space (2 cm at 2 Hz, peak 3.2 m/s²); the
sensor's reading with the rod's inertia on, minus the same world's with it off, must be the rod's
−m·a (its centre of mass's acceleration from its positions, by second differences), through the
sensor model's 10 Hz low-pass.
"""
import math

import numpy as np

from sim_bridge.config import WorldConfig
from sim_bridge.floats import rot
from sim_bridge.world import SimWorld

AMPLITUDE_M, FREQUENCY_HZ, SECONDS = 0.02, 2.0, 1.5


def _shake(rod_inertia: bool):
    config = WorldConfig(initial_clearance_m=0.10).noiseless()
    config.ati.rod_inertia = rod_inertia
    world = SimWorld(config)
    g0, q = world.gripping_point_pose()
    normal = world.task_frame()[:, 1]
    forces, centres = [], []
    for k in range(int(SECONDS / world.dt_s)):
        t = (k + 1) * world.dt_s
        world.command_pose(g0 + AMPLITUDE_M * math.sin(2 * math.pi * FREQUENCY_HZ * t) * normal, q)
        world.step()
        force, _ = world.wrist_wrench_true()
        _, s_quat = world.wrist_sensor_pose()
        forces.append(rot(s_quat) @ force)  # world frame (the mount error is off: noiseless)
        pos, quat = world.rod_pose()
        centres.append(pos + rot(quat)[:, 2] * world._rod_com_z)
    dt, cutoff = world.dt_s, config.ati.inertia_filter_hz
    mass = world.rod_mass
    world.close()
    return np.array(forces), np.array(centres), dt, cutoff, mass


def test_rod_inertia_is_minus_m_a_low_passed():
    on, centres, dt, cutoff, mass = _shake(True)
    off, centres_off, _, _, _ = _shake(False)
    assert np.abs(centres - centres_off).max() < 1e-12  # the term is the sensor's only
    acceleration = np.zeros_like(centres)
    acceleration[1:-1] = (centres[2:] - 2 * centres[1:-1] + centres[:-2]) / dt ** 2
    a = 1.0 - math.exp(-2 * math.pi * cutoff * dt)
    expected, state = np.zeros_like(acceleration), np.zeros(3)
    for k in range(1, len(acceleration)):  # the sensor differences velocities: one step later
        state = state + a * (-mass * acceleration[k - 1] - state)
        expected[k] = state
    measured = on - off
    window = slice(len(measured) // 3, len(measured) - 2)
    error = measured[window] - expected[window]
    rms_expected = float(np.sqrt(np.mean(np.sum(expected[window] ** 2, axis=1))))
    rms_error = float(np.sqrt(np.mean(np.sum(error ** 2, axis=1))))
    peak = float(np.abs(measured[window]).max())
    print(f"\nrod {mass * 1000:.1f} g shaken {AMPLITUDE_M * 100:.0f} cm at {FREQUENCY_HZ} Hz: "
          f"inertial force RMS {rms_expected * 1000:.1f} mN (peak measured {peak * 1000:.1f} mN), "
          f"error against −m·a low-passed {rms_error * 1000:.2f} mN RMS")
    assert rms_expected > 0.015  # the shake is large enough to see (≈ m·A·ω²/√2)
    assert rms_error < 0.15 * rms_expected
