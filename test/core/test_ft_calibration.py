import numpy as np
import pytest

from prehensile_push.core import (
    STANDARD_GRAVITY_W, calibrate, quat_from_axis_angle, quat_to_matrix,
)


def random_rotation(rng):
    return quat_to_matrix(quat_from_axis_angle(rng.normal(size=3), rng.uniform(0, np.pi)))


def synth(rng, n_poses, force_noise=0.06 / np.sqrt(1000), torque_noise=0.002 / np.sqrt(1000)):
    bias_f, bias_t = np.array([1.2, -0.7, 3.1]), np.array([0.05, -0.02, 0.011])
    mass, com = 0.93, np.array([0.004, -0.002, 0.061])  # PR2-gripper-like payload
    rots = np.array([random_rotation(rng) for _ in range(n_poses)])
    forces, torques = [], []
    for r in rots:
        f_g = mass * r.T @ STANDARD_GRAVITY_W
        forces.append(bias_f + f_g + rng.normal(0, force_noise, 3))  # 1 s means of 1 kHz samples
        torques.append(bias_t + np.cross(com, f_g) + rng.normal(0, torque_noise, 3))
    return (np.array(forces), np.array(torques), rots), (bias_f, bias_t, mass, com)


def test_recovers_bias_mass_and_centre_of_mass():
    rng = np.random.default_rng(4)
    data, (bias_f, bias_t, mass, com) = synth(rng, 12)
    cal = calibrate(*data)
    assert cal.mass_kg == pytest.approx(mass, abs=2e-3)
    assert np.allclose(cal.force_bias_n, bias_f, atol=5e-3)
    assert np.allclose(cal.torque_bias_nm, bias_t, atol=5e-4)
    assert np.allclose(cal.com_m, com, atol=1e-3)
    assert cal.rms_force_residual_n < 0.01


def test_compensation_leaves_only_the_external_wrench():
    rng = np.random.default_rng(7)
    data, (bias_f, bias_t, mass, com) = synth(rng, 10, 0.0, 0.0)
    cal = calibrate(*data)
    r = random_rotation(rng)
    f_ext, t_ext = np.array([0.18, -0.3, 0.75]), np.array([0.01, 0.02, -0.03])
    f_g = mass * r.T @ STANDARD_GRAVITY_W
    f, t = cal.compensate(bias_f + f_g + f_ext, bias_t + np.cross(com, f_g) + t_ext, r)
    assert np.allclose(f, f_ext, atol=1e-9) and np.allclose(t, t_ext, atol=1e-9)


def test_degenerate_pose_sets_and_bad_input_are_rejected():
    rng = np.random.default_rng(1)
    data, _ = synth(rng, 6)
    axis_rots = np.array([quat_to_matrix(quat_from_axis_angle([0, 0, 1], a))
                          for a in np.linspace(0, 3, 6)])
    with pytest.raises(ValueError, match="non-coplanar"):
        calibrate(data[0], data[1], axis_rots)  # rotations about gravity only: g_S never changes
    bad = data[0].copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        calibrate(bad, data[1], data[2])
    with pytest.raises(ValueError, match="expected"):
        calibrate(data[0][:, :2], data[1], data[2])
