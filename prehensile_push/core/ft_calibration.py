"""Wrist F/T sensor calibration: bias and payload gravity (Kubus et al. 2008, static case).

What the thesis's setup ran before every experiment (5.1.3). Model of a static reading in the
sensor frame S, with g_S = R_WSᵀ·g_W the gravity acceleration seen by the sensor [m/s²]:

    f_raw = b_f + m·g_S                                     [N]
    τ_raw = b_τ + c × (m·g_S) = b_τ − [g_S]ₓ·(m·c)          [N·m]

with b_f, b_τ the biases, m the payload (gripper) mass [kg] and c its centre of mass in S [m].
This is linear in φ = (m, m·c, b_f, b_τ) (10 unknowns); stacking K ≥ 3 orientations with
non-coplanar gravity directions gives an over-determined least-squares problem (Kubus et al.
use recursive total least squares; with known orientations the batch ordinary least squares
here is the same estimator without recursion). :meth:`FTCalibration.compensate` removes bias
and gravity: what is left is the external wrench, in the sensor's sign convention, frame S.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _checks

STANDARD_GRAVITY_W = np.array([0.0, 0.0, -9.80665])


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True, eq=False)
class FTCalibration:
    """A fitted F/T compensation.

    force_bias_n (3) [N], torque_bias_nm (3) [N·m], mass_kg [kg], com_m (3) [m] in the sensor
    frame, gravity_w (3) [m/s²]; rms residuals [N], [N·m] of the fit.
    """

    force_bias_n: np.ndarray
    torque_bias_nm: np.ndarray
    mass_kg: float
    com_m: np.ndarray
    gravity_w: np.ndarray
    rms_force_residual_n: float = 0.0
    rms_torque_residual_nm: float = 0.0

    def compensate(
        self, raw_force_n: np.ndarray, raw_torque_nm: np.ndarray, rotation_world_sensor: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the external (force [N], torque [N·m]) in the sensor frame from a raw reading.

        Given the sensor's orientation R_WS (maps sensor-frame vectors to world).
        """
        f = _checks.vector("raw_force_n", raw_force_n, 3, "N")
        t = _checks.vector("raw_torque_nm", raw_torque_nm, 3, "N·m")
        g_s = _checks.matrix3("rotation_world_sensor", rotation_world_sensor).T @ self.gravity_w
        f_grav = self.mass_kg * g_s
        return (f - self.force_bias_n - f_grav,
                t - self.torque_bias_nm - np.cross(self.com_m, f_grav))


def calibrate(
    raw_forces_n: np.ndarray,
    raw_torques_nm: np.ndarray,
    rotations_world_sensor: np.ndarray,
    gravity_w: np.ndarray = STANDARD_GRAVITY_W,
) -> FTCalibration:
    """Least-squares bias, mass and centre of mass from K static readings.

    raw_forces_n (K, 3) [N], raw_torques_nm (K, 3) [N·m]: mean readings with nothing touching the
    tool; rotations_world_sensor (K, 3, 3): R_WS at each pose; gravity_w [m/s²]. Needs K ≥ 3 poses
    whose gravity directions in S are not coplanar (ValueError otherwise).
    """
    f = np.asarray(raw_forces_n, dtype=float)
    t = np.asarray(raw_torques_nm, dtype=float)
    rots = np.asarray(rotations_world_sensor, dtype=float)
    k = f.shape[0] if f.ndim == 2 else -1
    if f.shape != (k, 3) or t.shape != (k, 3) or rots.shape != (k, 3, 3):
        raise ValueError(
            "expected raw_forces_n (K,3) [N], raw_torques_nm (K,3) [N·m], "
            "rotations_world_sensor (K,3,3); "
            f"got {f.shape}, {t.shape}, {rots.shape}"
        )
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(t))):
        raise ValueError("calibration readings contain NaN or inf")
    g_w = _checks.vector("gravity_w", gravity_w, 3, "m/s²")
    g_s = np.array([_checks.matrix3(f"rotations_world_sensor[{i}]", r).T @ g_w
                    for i, r in enumerate(rots)])
    if k < 3 or np.linalg.matrix_rank(g_s, tol=1e-3 * np.linalg.norm(g_w)) < 3:
        raise ValueError(
            "need at least 3 poses with non-coplanar gravity directions in the sensor frame")

    # φ = (m, m·c_x, m·c_y, m·c_z, b_f(3), b_τ(3))
    a = np.zeros((6 * k, 10))
    for i, g in enumerate(g_s):
        a[6 * i:6 * i + 3, 0] = g
        a[6 * i:6 * i + 3, 4:7] = np.eye(3)
        a[6 * i + 3:6 * i + 6, 1:4] = -_skew(g)
        a[6 * i + 3:6 * i + 6, 7:10] = np.eye(3)
    y = np.column_stack([f, t]).reshape(-1)
    phi, *_ = np.linalg.lstsq(a, y, rcond=None)
    m = float(phi[0])
    if m <= 0.0:
        raise ValueError(f"estimated payload mass {m:.4f} kg is not positive: check the "
                         "orientations/gravity sign")
    res = (y - a @ phi).reshape(k, 6)
    return FTCalibration(
        force_bias_n=phi[4:7],
        torque_bias_nm=phi[7:10],
        mass_kg=m,
        com_m=phi[1:4] / m,
        gravity_w=g_w,
        rms_force_residual_n=float(np.sqrt(np.mean(res[:, :3] ** 2))),
        rms_torque_residual_nm=float(np.sqrt(np.mean(res[:, 3:] ** 2))),
    )
