"""Sensor models: the ATI Mini45 wrist F/T sensor and the Optoforce OMD 3-axis fingertips.

The *true* wrench is computed in world.py from the physics, never from PyBullet's joint reaction
forces (``enableJointForceTorqueSensor`` reports wrong values for multibodies, bullet3 #3204):

    wrench on the sensor = Σ (external forces on everything beyond the sensor)
                         = weight of palm, fingers and frames (known link masses and centres of mass)
                         + what the rod exerts on the tips
                         + any contact of the gripper links with the table (from getContactPoints).

What the rod exerts on the tips includes the tips' *spinning-friction torques*, which PyBullet's
contact queries do not report. It is therefore reconstructed from the rod's own Newton–Euler balance:
the rod is a single rigid body whose velocity change over the step is exactly the total impulse,
so  F_grasp→rod = m·Δv/Δt − m·g − F_table − F_perturbation  and likewise for the torque about its centre
of mass (I·Δω/Δt + ω×Iω minus the moments of table contacts and perturbations). The rod's reaction
−F_grasp→rod acts on the gripper. Quasi-static consequence, as the method assumes: once the gripper's
weight and the rod's weight are compensated, the wrist force equals the surface force on the rod.
The gripper's own inertia (m·a of the palm) is included by finite differences of the palm velocity.

Reading convention: the wrench that the tool side exerts on the sensor, in the sensor frame
(``l_force_torque_link``: z along the approach axis out of the tool plate, x along the grasp axis
towards the left finger, ATI's convention). A hanging gripper reads its weight; pushing the rod
onto the table reads the table's reaction (f along +normal).

ATI model (this module): raw = true + bias + drift + noise, clipped at the calibrated range.
  bias: constant, drawn once from the seed (or given), as an unbiased sensor would show it;
  drift: a slow first-order Gauss–Markov process (time constant ``drift_tau_s``), the thermal drift;
  noise: white Gaussian with σ = the published resolution per axis;
  saturation: clip at the range (±145 N Fxy, ±290 N Fz, ±5 N·m for the SI-145-5 calibration).
Optoforce model: 3-axis force on each dome in its own frame (z = inward normal, compression positive),
sampled at 100 Hz (held in between), white noise, clipped at the range. KNOWN ISSUE: with the tips'
friction anchors the reported *lateral* (x, y) components carry a locked-in internal shear (±5–20 N in
opposite directions on the two tips, not in equilibrium with the rod's weight) and the rod settles
tilted ~2.5° out of the task plane; the normal (z) components are right. Use z only.
"""
from typing import Tuple

import numpy as np


class AtiMini45:
    def __init__(self, cfg, rng: np.random.Generator, dt_s: float):
        self.cfg, self.rng, self.dt = cfg, rng, dt_s
        bf = cfg.bias_force_n if cfg.bias_force_n is not None else rng.normal(0, cfg.bias_sigma_force_n, 3)
        bt = cfg.bias_torque_nm if cfg.bias_torque_nm is not None else rng.normal(0, cfg.bias_sigma_torque_nm, 3)
        self.bias = np.concatenate([np.asarray(bf, float), np.asarray(bt, float)])
        self.drift = np.zeros(6)
        self.sigma = np.concatenate([cfg.noise_force_n, cfg.noise_torque_nm]).astype(float)
        self.range = np.concatenate([cfg.range_force_n, cfg.range_torque_nm]).astype(float)
        self.drift_sigma = np.array([cfg.drift_sigma_force_n] * 3 + [cfg.drift_sigma_torque_nm] * 3)
        self.last = np.zeros(6)
        # per-step path (update_floats): drift and noise from pre-drawn blocks of standard normals, plain floats
        self._a = float(np.exp(-dt_s / cfg.drift_tau_s))
        self._b = float(np.sqrt(1 - self._a * self._a))
        self._drift_l = [0.0] * 6
        self._ds = [float(v) for v in self.drift_sigma]
        self._sg = [float(v) for v in self.sigma]
        self._bias_l = [float(v) for v in self.bias]
        self._range_l = [float(v) for v in self.range]
        self._block, self._k = [], 0

    def update_floats(self, true_force, true_torque) -> Tuple[np.ndarray, np.ndarray]:
        """Same model as ``update`` for plain 3-sequences (the 1 kHz path: no numpy on 6-vectors). The
        standard normals come from the same generator, drawn 1024 steps at a time."""
        w = [true_force[0], true_force[1], true_force[2], true_torque[0], true_torque[1], true_torque[2]]
        if self.cfg.enabled_noise:
            if self._k >= len(self._block):
                self._block, self._k = self.rng.standard_normal((1024, 12)).tolist(), 0
            z = self._block[self._k]
            self._k += 1
            a, b, d, ds, sg = self._a, self._b, self._drift_l, self._ds, self._sg
            for i in range(6):
                d[i] = a * d[i] + b * ds[i] * z[i]
                w[i] += d[i] + sg[i] * z[6 + i]
        bias, rng_ = self._bias_l, self._range_l
        for i in range(6):
            v = w[i] + bias[i]
            w[i] = -rng_[i] if v < -rng_[i] else (rng_[i] if v > rng_[i] else v)
        self.last = np.array(w)  # (the drift state of this path lives in _drift_l)
        return self.last[:3], self.last[3:]

    def update(self, true_force: np.ndarray, true_torque: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        w = np.concatenate([true_force, true_torque])
        if self.cfg.enabled_noise:
            a = np.exp(-self.dt / self.cfg.drift_tau_s)
            self.drift = a * self.drift + np.sqrt(1 - a * a) * self.drift_sigma * self.rng.standard_normal(6)
            w = w + self.drift + self.sigma * self.rng.standard_normal(6)
        w = np.clip(w + self.bias, -self.range, self.range)
        self.last = w
        return w[:3].copy(), w[3:].copy()


class Optoforce:
    def __init__(self, cfg, rng: np.random.Generator):
        self.cfg, self.rng = cfg, rng
        self.period = 1.0 / cfg.rate_hz
        self.next_t = 0.0
        self.last = np.zeros(3)
        self.stamp = 0.0

    def update(self, t: float, true_force_tip: np.ndarray) -> bool:
        """Sample at the sensor's rate; returns True when a new sample was taken."""
        if t + 1e-9 < self.next_t:
            return False
        self.next_t = t + self.period
        f = np.asarray(true_force_tip, float).copy()
        if self.cfg.enabled_noise:
            f = f + np.asarray(self.cfg.noise_n) * self.rng.standard_normal(3)
        f[:2] = np.clip(f[:2], -self.cfg.range_xy_n, self.cfg.range_xy_n)
        f[2] = np.clip(f[2], 0.0 if not self.cfg.enabled_noise else -1.0, self.cfg.range_z_n)
        self.last, self.stamp = f, t
        return True
