"""Sensor models: the ATI Mini45 wrist F/T sensor and the Optoforce OMD 3-axis fingertips.

The *true* wrench (:class:`WristWrench`, called by world.py each step) is computed from the
physics, never from PyBullet's joint reaction forces (``enableJointForceTorqueSensor`` reports
wrong values for multibodies, bullet3 #3204):

    wrench on the sensor = Σ (external forces on everything beyond the sensor, rod included)
                         = the rod's other loads: the table contacts (getContactPoints, each
                           force at its point), the rod's weight at its centre, perturbations
                           and tool forces at their points (and pure torques)
                         + weight of palm, fingers and frames (known link masses, each at its
                           centre of mass)
                         − their inertia Σ m_k·a_k (low-passed, below)
                         + any contact of the gripper links with the table (normally none)
  all moments about the sensor origin. The seed-003 viscous spin torque is a rod/palm pair:
  internal, it cancels.

The rod's own inertia (−m·a_c at its centre of mass, −I·α) is added to the sensor's reading
only, through the links' low-pass (``add_rod_inertia``; tested against the rod's measured
acceleration, test/sim/test_rod_inertia.py); the arm's compliance keeps the quasi-static rod:

Quasi-static rod (why, measured): the rod's mass is ~14 g, its inertial force at the speeds of the
experiments is far below the sensor's resolution, so F_grasp→rod = −(F_table + m·g + F_ext) and the
torque likewise from the table contact points and the perturbation point. A first model used the
rod's full Newton–Euler balance instead (m·Δv/Δt, I·Δω/Δt by differences of the rod's velocities,
minus the contacts). Its pieces come from different moments of the step: getContactPoints reports
the impulse the solver applied this step next to the contact distance *after* it (−0.028 mm / force
0, +0.032 mm / force 0.99 N in alternate steps), and any sub-µm vibration of the rod in the grasp
becomes m·Δv/Δt. At f_y ≈ 0.75 N the rod and the arm ran a period-2 limit cycle (contact present
every other step) and the per-sample f_y had a std of 20–48 N with the right mean; a γ = 30 1/s
low-pass of it was biased (|f_x|/f_y outside the friction cone, the virtual measurement z off r_x
by centimetres). The same quasi-static force also drives the arm's Cartesian compliance (arm.py),
where the rod's m·Δv/Δt fed the oscillation.

Link inertia: the links beyond the sensor (palm 0.58 kg, fingers 0.1 kg each) carry −m_k·a_k with
a_k by differences of each link's velocity, through a first-order low-pass at ``inertia_filter_hz``
(10 Hz by default; None: unfiltered, 0: weights only). Unfiltered, the position-servoed arm's
400–500 Hz jitter (≈ 0.05 m/s², nanometres) adds ±0.04 N per sample and, through the compliance's
20 Hz response to friction events, up to 1 mm of z error after the controllers' filter; at 10 Hz
that is < 0.2 mm, while the inertia of commanded (rate-limited) motion, e.g. a wrist turn, is kept
with a 16 ms lag. Quasi-static consequence, as the method assumes: once the gripper's weight and
the rod's weight are compensated, the wrist force equals the surface force on the rod sample by
sample (up to the links' inertia), not only on average.

Reading convention: the wrench that the tool side exerts on the sensor, in the sensor frame
(``l_force_torque_link``: z along the approach axis out of the tool plate, x along the grasp axis
towards the left finger, ATI's convention). A hanging gripper reads its weight; pushing the rod
onto the table reads the table's reaction (f along +normal).

ATI model (this module): raw = true + bias + drift + noise, clipped at the calibrated range.
  bias: constant, drawn once from the seed (or given), as an unbiased sensor would show it;
  drift: a slow first-order Gauss–Markov process (time constant ``drift_tau_s``), the thermal
    drift;
  noise: white Gaussian with σ = the published resolution per axis;
  saturation: clip at the range (±145 N Fxy, ±290 N Fz, ±5 N·m for the SI-145-5 calibration).
Optoforce model: 3-axis force on each dome in its own frame (z = inward normal, compression
positive), sampled at 100 Hz (held in between), white noise, clipped at the range. KNOWN ISSUE:
with the tips' friction anchors the reported *lateral* (x, y) components carry a locked-in internal
shear (±5–20 N in opposite directions on the two tips, not in equilibrium with the rod's weight)
and the rod settles tilted ~2.5° out of the task plane; the normal (z) components are right. Use z
only.
"""
from itertools import chain
from typing import Tuple

import numpy as np

from .floats import cross, cx, mat, mul, mul_t, rot


class WristWrench:
    """The true wrench on the wrist sensor, per step, in plain floats (the model above).

    ``link_masses`` [kg] of the links beyond the sensor in the order of the link states given to
    :meth:`add_links`; ``gravity`` (world, m/s²); ``inertia_filter_hz``: the links' inertia
    low-pass (None: unfiltered, 0: weights only); ``dt_s``: the physics step.
    """

    def __init__(self, link_masses, gravity, inertia_filter_hz, dt_s: float) -> None:
        self.masses = [float(m) for m in link_masses]
        self.g = tuple(gravity)
        self.dt_s = dt_s
        fi = inertia_filter_hz
        self.inertia_on = fi is None or fi > 0.0  # None: unfiltered, 0: no inertia term
        self.inertia_a = 1.0 if fi is None or fi <= 0.0 \
            else 1.0 - float(np.exp(-2.0 * np.pi * fi * dt_s))
        self.inertia = [0.0] * 6  # filtered inertial wrench of the links (world, about the sensor)
        self._v_prev, self._v_reset = None, -1  # link velocities of the last step
        self.mount = None  # mount error (mount_error()): None = the sensor is where the model says
        self.rod_inertia = [0.0] * 6  # the rod's filtered inertial wrench (add_rod_inertia)
        self._rod_prev = None  # (v, w, reset count) of the rod after the last step

    def rod_load(self, s_pos, rod_pos, rod_q, rod_mass: float, rod_com_z: float, rod_table, ext,
                 grip_table, tau_ext):
        """Force and torque (world, about the sensor at ``s_pos``) of the quasi-static rod.

        What the rod exerts on the gripper is the sum of the other forces on the rod: its weight
        at its centre of mass (``rod_com_z`` along its axis from ``rod_pos``), the table contacts
        ``rod_table`` and pushes ``ext`` [(point, force)], the pure torque ``tau_ext``, and any
        gripper link touching the table (``grip_table``, normally none). Returns lists [F], [T].
        """
        g = self.g
        sx, sy, sz = s_pos
        F = [rod_mass * g[0], rod_mass * g[1], rod_mass * g[2]]
        rc = rod_pos
        if rod_com_z:
            Rr, zc = mat(rod_q), rod_com_z
            rc = (rod_pos[0] + Rr[0][2] * zc, rod_pos[1] + Rr[1][2] * zc,
                  rod_pos[2] + Rr[2][2] * zc)
        Tq = list(cx((rc[0] - sx, rc[1] - sy, rc[2] - sz), F))
        for pt, f in chain(((pt, f) for pt, f, _ in rod_table), ext,
                           ((pt, f) for pt, f, _ in grip_table)):
            F[0] += f[0]
            F[1] += f[1]
            F[2] += f[2]
            mm = cx((pt[0] - sx, pt[1] - sy, pt[2] - sz), f)
            Tq[0] += mm[0]
            Tq[1] += mm[1]
            Tq[2] += mm[2]
        Tq[0] += tau_ext[0]
        Tq[1] += tau_ext[1]
        Tq[2] += tau_ext[2]
        return F, Tq

    def add_links(self, F, Tq, s_pos, link_states, reset_count: int) -> None:
        """Add the links' weights and their low-passed inertia to ``F``, ``Tq`` (in place).

        Each link's weight acts at its centre of mass, its inertia is −m_k·a_k with a_k by
        differences of the link's own velocity (``link_states``: PyBullet getLinkStates with
        velocities); a new ``reset_count`` (the arm was reset) restarts the differences.
        """
        g = self.g
        sx, sy, sz = s_pos
        lv_prev = self._v_prev
        first = lv_prev is None or self._v_reset != reset_count
        inv_dt = 1.0 / self.dt_s
        Fi = [0.0, 0.0, 0.0]
        Ti = [0.0, 0.0, 0.0]
        lv = []
        for k, (mk, st) in enumerate(zip(self.masses, link_states)):
            com, v1 = st[0], st[6]
            lv.append(v1)
            r_k = (com[0] - sx, com[1] - sy, com[2] - sz)
            fk = (mk * g[0], mk * g[1], mk * g[2])
            mm = cx(r_k, fk)
            F[0] += fk[0]
            F[1] += fk[1]
            F[2] += fk[2]
            Tq[0] += mm[0]
            Tq[1] += mm[1]
            Tq[2] += mm[2]
            if not first:
                v0 = lv_prev[k]
                fk = (-mk * (v1[0] - v0[0]) * inv_dt, -mk * (v1[1] - v0[1]) * inv_dt,
                      -mk * (v1[2] - v0[2]) * inv_dt)
                mm = cx(r_k, fk)
                Fi[0] += fk[0]
                Fi[1] += fk[1]
                Fi[2] += fk[2]
                Ti[0] += mm[0]
                Ti[1] += mm[1]
                Ti[2] += mm[2]
        self._v_prev, self._v_reset = lv, reset_count
        if self.inertia_on:
            if first:
                self.inertia[:] = [0.0] * 6
            self._low_pass_add(self.inertia, None if first else Fi + Ti, F, Tq)

    def _low_pass_add(self, state: list, raw, F, Tq) -> None:
        """Low-pass ``raw`` (6 floats, None: hold) into ``state``; add ``state`` to F, Tq.

        The first-order filter at ``inertia_filter_hz`` that the links' and the rod's inertia
        share (plain floats: the 1 kHz path).
        """
        if raw is not None:
            ai = self.inertia_a
            for i in range(6):
                state[i] += ai * (raw[i] - state[i])
        F[0] += state[0]
        F[1] += state[1]
        F[2] += state[2]
        Tq[0] += state[3]
        Tq[1] += state[4]
        Tq[2] += state[5]

    def add_rod_inertia(self, F, Tq, s_pos, rod_pos, rod_q, rod_com_z: float, v, w,
                        inertia_diag, mass: float, reset_count: int) -> None:
        """Add the rod's low-passed inertia to the sensor's ``F``, ``Tq`` (in place).

        −m·a_c at the rod's centre of mass and −I·α (world frame, I from the body's principal
        inertia ``inertia_diag`` turned by ``rod_q``), a_c and α by differences of the rod's
        velocities ``v`` (base, world) and ``w`` after the step, through the same low-pass as the
        links' inertia (``inertia_filter_hz``), as a real sensor's bandwidth smooths them. The
        arm's compliance does not see this term (see the module docstring: the rod's m·Δv/Δt
        fed the arm's oscillation); the sensor does.
        """
        R = mat(rod_q)
        if rod_com_z:
            d = (R[0][2] * rod_com_z, R[1][2] * rod_com_z, R[2][2] * rod_com_z)
            rc = (rod_pos[0] + d[0], rod_pos[1] + d[1], rod_pos[2] + d[2])
            wd = cx(w, d)
            v = (v[0] + wd[0], v[1] + wd[1], v[2] + wd[2])  # the centre of mass's velocity
        else:
            rc = rod_pos
        prev = self._rod_prev
        self._rod_prev, first = (v, w, reset_count), prev is None or prev[2] != reset_count
        if not self.inertia_on or first:
            self.rod_inertia = [0.0] * 6
            return
        inv_dt = 1.0 / self.dt_s
        v0, w0 = prev[0], prev[1]
        f = (-mass * (v[0] - v0[0]) * inv_dt, -mass * (v[1] - v0[1]) * inv_dt,
             -mass * (v[2] - v0[2]) * inv_dt)
        alpha_body = mul_t(R, ((w[0] - w0[0]) * inv_dt, (w[1] - w0[1]) * inv_dt,
                               (w[2] - w0[2]) * inv_dt))
        i_alpha = mul(R, (inertia_diag[0] * alpha_body[0], inertia_diag[1] * alpha_body[1],
                          inertia_diag[2] * alpha_body[2]))
        mm = cx((rc[0] - s_pos[0], rc[1] - s_pos[1], rc[2] - s_pos[2]), f)
        raw = (f[0], f[1], f[2], mm[0] - i_alpha[0], mm[1] - i_alpha[1], mm[2] - i_alpha[2])
        self._low_pass_add(self.rod_inertia, raw, F, Tq)

    def in_sensor_frame(self, F, Tq, s_quat, mounted: bool = False):
        """(force, torque) tuples in the sensor frame of orientation ``s_quat``.

        ``F``, ``Tq``: world frame, torque about the modelled sensor origin. ``mounted``: in the
        sensor's true frame instead, off the modelled one by the mount error (``mount``: its
        rotation rows and origin offset, sensor frame), where the strain gauges really are.
        """
        Rs = mat(s_quat)
        f, t = mul_t(Rs, F), mul_t(Rs, Tq)
        if not mounted or self.mount is None:
            return f, t
        rows, d = self.mount
        t = (t[0] - (d[1] * f[2] - d[2] * f[1]), t[1] - (d[2] * f[0] - d[0] * f[2]),
             t[2] - (d[0] * f[1] - d[1] * f[0]))  # about the true origin: τ − d × f
        return mul_t(rows, f), mul_t(rows, t)


def mount_error(angle_rad: float, offset_m: float, rng: np.random.Generator):
    """Return the mount error (rotation rows, origin offset) for ``WristWrench.mount``.

    The true sensor frame is the modelled one turned by ``angle_rad`` about a random axis and
    moved by ``offset_m`` along a random direction (both from ``rng``); None if both are zero.
    """
    if angle_rad == 0.0 and offset_m == 0.0:
        return None
    axis, direction = rng.normal(size=(2, 3))
    axis, direction = axis / np.linalg.norm(axis), direction / np.linalg.norm(direction)
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    R = np.eye(3) + np.sin(angle_rad) * k + (1.0 - np.cos(angle_rad)) * k @ k  # Rodrigues
    rows = tuple(tuple(float(v) for v in row) for row in R)
    return rows, tuple(float(v) for v in offset_m * direction)


def payload_wrench(items, s_pos: np.ndarray, s_quat, gravity: np.ndarray):
    """Return the static weight wrench of ``items`` in the sensor frame.

    ``items``: [(mass [kg], centre of mass)]. What an ideal Kubus-style compensation subtracts
    (tests; controllers estimate it).
    """
    F, T = np.zeros(3), np.zeros(3)
    for m, com in items:
        F += m * gravity
        T += cross(com - s_pos, m * gravity)
    Rs = rot(s_quat)
    return Rs.T @ F, Rs.T @ T


class AtiMini45:
    def __init__(self, cfg, rng: np.random.Generator, dt_s: float):
        self.cfg, self.rng, self.dt = cfg, rng, dt_s
        bf = (cfg.bias_force_n if cfg.bias_force_n is not None
              else rng.normal(0, cfg.bias_sigma_force_n, 3))
        bt = (cfg.bias_torque_nm if cfg.bias_torque_nm is not None
              else rng.normal(0, cfg.bias_sigma_torque_nm, 3))
        self.bias = np.concatenate([np.asarray(bf, float), np.asarray(bt, float)])
        self.drift = np.zeros(6)
        self.sigma = np.concatenate([cfg.noise_force_n, cfg.noise_torque_nm]).astype(float)
        self.range = np.concatenate([cfg.range_force_n, cfg.range_torque_nm]).astype(float)
        self.drift_sigma = np.array([cfg.drift_sigma_force_n] * 3
                                    + [cfg.drift_sigma_torque_nm] * 3)
        self.last = np.zeros(6)
        # per-step path (update_floats): drift and noise from pre-drawn blocks of standard
        # normals, plain floats
        self._a = float(np.exp(-dt_s / cfg.drift_tau_s))
        self._b = float(np.sqrt(1 - self._a * self._a))
        self._drift_l = [0.0] * 6
        self._ds = [float(v) for v in self.drift_sigma]
        self._sg = [float(v) for v in self.sigma]
        self._bias_l = [float(v) for v in self.bias]
        self._range_l = [float(v) for v in self.range]
        self._block, self._k = [], 0

    def update_floats(self, true_force, true_torque) -> Tuple[np.ndarray, np.ndarray]:
        """Run the same model as ``update`` on plain 3-sequences.

        The 1 kHz path: no numpy on 6-vectors. The standard normals come from the same generator,
        drawn 1024 steps at a time.
        """
        w = [true_force[0], true_force[1], true_force[2],
             true_torque[0], true_torque[1], true_torque[2]]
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

    def update(self, true_force: np.ndarray,
               true_torque: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        w = np.concatenate([true_force, true_torque])
        if self.cfg.enabled_noise:
            a = np.exp(-self.dt / self.cfg.drift_tau_s)
            self.drift = (a * self.drift
                          + np.sqrt(1 - a * a) * self.drift_sigma * self.rng.standard_normal(6))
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
