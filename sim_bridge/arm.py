"""The PR2-like 7-DoF arm and its 1 kHz Cartesian pose controller.

How it is realised in PyBullet, and why:
- The arm is ``urdf/pr2_left_arm_gripper.urdf`` (written from the PR2 kinematics, see
  ``urdf/generate.py``), loaded with a fixed base at the origin; the gripper is part of the same
  multibody so the fingers ride on the wrist without a soft weld.
- The PR2's real-time Cartesian pose controller is replaced by what it amounts to at 1 kHz: each
  step the commanded gripping-point pose (``l_gripper_tool_frame``) is turned into joint targets by
  ``calculateInverseKinematics`` (damped least squares, null space pulled towards the previous
  targets, warm-started from them, so successive solutions are continuous: see below), the targets
  are clamped to the PR2 joint limits, and PyBullet's joint position motors track them with a
  velocity feed-forward (the IK solution's finite difference), which removes the lag of a pure
  position loop. The finger joints are not on the chain to the tool frame, so IK never touches
  them.
- Compliance: the PR2's Cartesian controller is a PD on the pose, so the gripper yields to contact
  forces. A rigid position source would make any force loop on top of it (the admittance
  controller) see an almost infinite contact stiffness. The gripping point therefore follows
  command + e, with e the deflection of a virtual mass-spring-damper (``cartesian_stiffness_n_m``,
  ~20 Hz, critically damped) driven by the external force on the gripper (rod and table contacts,
  from world.py). Rotation stays stiff (the method assumes a constant, known gripper orientation).
- The commanded pose is rate-limited, as a real Cartesian controller's trajectory interpolator
  does: the position at ``max_cartesian_speed_m_s``, the orientation by a velocity- *and*
  acceleration-limited tracker (``max_angular_speed_rad_s`` = 1 rad/s,
  ``max_angular_accel_rad_s2`` = 20 rad/s², time-optimal braking towards the commanded quaternion).
  Why (measured): without it a wrist that obeys a 100 Hz stream of orientation commands literally
  turns in 1–2 ms jerks every 10 ms (≈ 2000 rad/s² peaks at 50°/s); the rod's inertia about the
  grasp axis (≈ 6·10⁻⁵ kg·m² about the gripping point) then needs ≈ 0.1 N·m — the torsional limit
  at 120 N — and a 20° calibration turn about the grasp axis left the rod 13° behind the fingers;
  an instantaneous 20° step dropped it. With the tracker the rod's inertial torque stays below
  I·α_max ≈ 1·10⁻³ N·m and a smooth command (a slerp at ≤ 1 rad/s) is followed with a lag of at
  most ω²/(2α) ≈ 1°, caught up when the command stops.
- The IK is warm-started from the *previous joint targets* (``currentPositions``), which are also
  its null-space rest posture, not from the measured joints (``ik_seed_from_targets``). Why
  (measured): seeded from the measured joints, the solution inherits the servo's tracking error
  (within the 1 µm residual the solver stops at), the velocity feed-forward differentiates it, and
  the arm, pressing the rod on the table, kept itself vibrating at 400–500 Hz (palm 1–2 m/s²
  rms, ≈ 1 N on the wrist reading). Seeded from the targets, the solution depends on the target
  alone.
- The compliance's force input passes a first-order low-pass
  (``compliance_force_filter_hz`` = 50 Hz): the virtual mass (k/ω² ≈ 63 g) integrated explicitly
  against a force measured one step late is unstable against a stiff environment — the rod–table
  damping (50 N·s/m: c·dt/m ≈ 0.8) and the anchored friction in x — and ran a period-2 limit cycle
  through the table contact at f_y ≈ 0.75 N (contact present every other step). The 20 Hz response
  below stays as it was (the lag adds ≈ 20° of phase at 20 Hz).
- IK is solved only when its target (reference + compliance deflection) has moved by more than
  ``ik_tolerance_m``/``ik_tolerance_rad`` since the last solve; otherwise the joint targets are
  held (a still arm costs no IK).
- Tracking error is the distance between the commanded and the actual gripping point.
- The real PR2 arm is spring-counterbalanced; here the motors' effort limits are raised instead
  (see the URDF generator) so that gravity does not sag the arm.
"""
import math
from typing import List, Optional, Tuple

import numpy as np
import pybullet as p

ARM_JOINTS = [
    "l_shoulder_pan_joint", "l_shoulder_lift_joint", "l_upper_arm_roll_joint",
    "l_elbow_flex_joint",
    "l_forearm_roll_joint", "l_wrist_flex_joint", "l_wrist_roll_joint",
]
TOOL_LINK = "l_gripper_tool_frame"
FT_LINK = "l_force_torque_link"
# a comfortable PR2 posture with the gripper pointing down in front of the left shoulder (IK seed)
SEED_POSTURES = [
    [0.3, 0.5, 1.6, -1.6, -1.6, -1.2, 0.0],
    [0.0, 0.3, 3.14, -1.2, 0.0, -1.2, 0.0],
    [0.2, 0.8, 1.57, -1.8, 1.57, -1.0, 0.0],
    [0.0, 0.0, 0.0, -1.0, 0.0, -1.0, 0.0],
]


def link_index_by_name(client: int, body: int) -> dict:
    out = {}
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, j, physicsClientId=client)
        out[info[12].decode()] = j
    return out


def joint_index_by_name(client: int, body: int) -> dict:
    out = {}
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, j, physicsClientId=client)
        out[info[1].decode()] = j
    return out


class Arm:
    def __init__(self, client: int, body: int, cfg, dt_s: float):
        self.c, self.body, self.cfg, self.dt = client, body, cfg, dt_s
        jmap = joint_index_by_name(client, body)
        lmap = link_index_by_name(client, body)
        self.joint_names = list(ARM_JOINTS)
        self.joints = [jmap[n] for n in ARM_JOINTS]
        self.tool_link = lmap[TOOL_LINK]
        self.ft_link = lmap[FT_LINK]
        # movable DoFs in PyBullet's IK order
        self.dofs = [j for j in range(p.getNumJoints(body, physicsClientId=client))
                     if p.getJointInfo(body, j, physicsClientId=client)[2] != p.JOINT_FIXED]
        self.arm_dof_pos = [self.dofs.index(j) for j in self.joints]
        info = [p.getJointInfo(body, j, physicsClientId=client) for j in self.dofs]
        self.lower = np.array([i[8] for i in info])
        self.upper = np.array([i[9] for i in info])
        self.ranges = self.upper - self.lower
        self.effort = np.array([p.getJointInfo(body, j, physicsClientId=client)[10]
                                for j in self.joints])
        self.q_target = self.joint_positions()
        self.cmd_pos: Optional[np.ndarray] = None
        self.cmd_quat: Optional[np.ndarray] = None
        self.ref_pos: Optional[np.ndarray] = None  # rate-limited reference actually pursued
        self.ref_quat: Optional[np.ndarray] = None
        self.last_efforts = np.zeros(7)
        self.reset_count = 0  # bumped by reset_to_pose (invalidates pose caches held by the world)
        if cfg.servo == "pd":
            p.setJointMotorControlArray(body, self.joints, p.VELOCITY_CONTROL, forces=[0.0] * 7,
                                        physicsClientId=client)
        self._defl = [0.0, 0.0, 0.0]  # compliance deflection e and its rate
        self._defl_v = [0.0, 0.0, 0.0]
        self._comp_m = self._comp_d = None
        self.external_force = (0.0, 0.0, 0.0)
        self._f_filt = [0.0, 0.0, 0.0]
        # plain lists for the per-step calls (numpy conversions cost more than the calls
        # themselves)
        self._lower_l, self._upper_l = ([float(v) for v in self.lower],
                                        [float(v) for v in self.upper])
        self._ranges_l = [float(v) for v in self.ranges]
        self._effort_l = [float(v) for v in self.effort]
        self._kp_l, self._kv_l = [cfg.position_gain] * 7, [cfg.velocity_gain] * 7
        self._q_target_list = [float(v) for v in self.q_target]
        # orientation tracker state: reference quaternion and its angular velocity
        self._ref_q = None
        self._ref_w = (0.0, 0.0, 0.0)
        self._ik_target = None  # (x, y, z, qx, qy, qz, qw) of the last IK solve
        self._v_ff_nonzero = False

    # --- state -----------------------------------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        return np.array([s[0] for s in p.getJointStates(self.body, self.joints,
                                                        physicsClientId=self.c)])

    def joint_states(self) -> Tuple[List[str], np.ndarray, np.ndarray, np.ndarray]:
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        pos = np.array([s[0] for s in st])
        vel = np.array([s[1] for s in st])
        # applied motor torque of the last step (PyBullet reports it for position motors)
        eff = np.array([s[3] for s in st])
        return list(self.joint_names), pos, vel, eff

    def link_pose(self, link: int) -> Tuple[np.ndarray, np.ndarray]:
        s = p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.c)
        return np.array(s[4]), np.array(s[5])

    def tool_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.link_pose(self.tool_link)

    def tracking_error_m(self) -> float:
        if self.cmd_pos is None:
            return 0.0
        return float(np.linalg.norm(self.tool_pose()[0] - self.cmd_pos))

    # --- IK --------------------------------------------------------------------------------------
    def _ik(self, pos, quat, iters: int, rest: np.ndarray) -> np.ndarray:
        sol = p.calculateInverseKinematics(
            self.body, self.tool_link, list(pos), list(quat),
            lowerLimits=list(self.lower), upperLimits=list(self.upper),
            jointRanges=list(self.ranges),
            restPoses=list(rest), maxNumIterations=iters, residualThreshold=self.cfg.ik_residual_m,
            physicsClientId=self.c)
        return np.clip(np.array(sol), self.lower, self.upper)

    def _all_dof_positions(self) -> np.ndarray:
        return np.array([s[0] for s in p.getJointStates(self.body, self.dofs,
                                                        physicsClientId=self.c)])

    def reset_to_pose(self, pos, quat) -> float:
        """Teleport the arm to a joint configuration reaching (pos, quat).

        Returns the residual (m, rad).
        """
        best = (np.inf, None)
        for seed in SEED_POSTURES:
            q_all = self._all_dof_positions()
            q_all[self.arm_dof_pos] = seed
            for k, j in enumerate(self.dofs):
                p.resetJointState(self.body, j, q_all[k], physicsClientId=self.c)
            for _ in range(60):
                sol = self._ik(pos, quat, 50, self._all_dof_positions())
                for k in self.arm_dof_pos:
                    p.resetJointState(self.body, self.dofs[k], sol[k], physicsClientId=self.c)
            tp, tq = self.tool_pose()
            ang = 2 * np.arccos(min(1.0, abs(float(np.dot(tq, quat)))))
            err = float(np.linalg.norm(tp - pos)) + 0.1 * ang
            if err < best[0]:
                best = (err, self.joint_positions())
            if err < 1e-5:
                break
        for j, q in zip(self.joints, best[1]):
            p.resetJointState(self.body, j, q, physicsClientId=self.c)
        self.q_target = best[1].copy()
        self._q_target_list = [float(v) for v in self.q_target]
        self.cmd_pos, self.cmd_quat = np.array(pos, float), np.array(quat, float)
        self.ref_pos, self.ref_quat = self.cmd_pos.copy(), self.cmd_quat.copy()
        self._ref_q, self._ref_w = tuple(float(v) for v in self.cmd_quat), (0.0, 0.0, 0.0)
        self._ik_target = None
        self.reset_count += 1
        return best[0]

    # --- control ---------------------------------------------------------------------------------
    def command(self, pos, quat) -> None:
        x, y, z, w = (float(v) for v in quat)
        n = math.sqrt(x * x + y * y + z * z + w * w)
        self.cmd_pos = np.asarray(pos, float).copy()
        self.cmd_quat = np.array([x / n, y / n, z / n, w / n])

    def _track_orientation(self) -> None:
        """Track cmd_quat by ref_quat, velocity- and acceleration-limited (world-frame rates)."""
        cx, cy, cz, cw = self.cmd_quat
        rx, ry, rz, rw = self._ref_q
        # error rotation e = cmd ⊗ ref⁻¹ (world frame), shortest way
        ex = -cw * rx + cx * rw - cy * rz + cz * ry
        ey = -cw * ry + cy * rw - cz * rx + cx * rz
        ez = -cw * rz + cz * rw - cx * ry + cy * rx
        ew = cw * rw + cx * rx + cy * ry + cz * rz
        if ew < 0.0:
            ex, ey, ez, ew = -ex, -ey, -ez, -ew
        s = math.sqrt(ex * ex + ey * ey + ez * ez)
        angle = 2.0 * math.atan2(s, ew)
        wx, wy, wz = self._ref_w
        dt = self.dt
        amax = self.cfg.max_angular_accel_rad_s2
        if angle < 1e-9 and wx * wx + wy * wy + wz * wz < (amax * dt) ** 2:
            self._ref_q = (cx, cy, cz, cw)
            self._ref_w = (0.0, 0.0, 0.0)
            return
        # wanted rate: towards the command, slow enough to stop on it (time-optimal braking)
        speed = min(self.cfg.max_angular_speed_rad_s, math.sqrt(2.0 * amax * angle), angle / dt)
        k = speed / s if s > 1e-12 else 0.0
        dx, dy, dz = ex * k - wx, ey * k - wy, ez * k - wz
        dn = math.sqrt(dx * dx + dy * dy + dz * dz)
        lim = amax * dt
        if dn > lim:
            dx, dy, dz = dx * lim / dn, dy * lim / dn, dz * lim / dn
        wx, wy, wz = wx + dx, wy + dy, wz + dz
        self._ref_w = (wx, wy, wz)
        # integrate: ref ← exp(ω·dt) ⊗ ref
        wn = math.sqrt(wx * wx + wy * wy + wz * wz)
        if wn * dt < 1e-15:
            return
        h = 0.5 * wn * dt
        sh = math.sin(h) / wn
        ax, ay, az, aw = wx * sh, wy * sh, wz * sh, math.cos(h)
        qx = aw * rx + ax * rw + ay * rz - az * ry
        qy = aw * ry - ax * rz + ay * rw + az * rx
        qz = aw * rz + ax * ry - ay * rx + az * rw
        qw = aw * rw - ax * rx - ay * ry - az * rz
        n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        self._ref_q = (qx / n, qy / n, qz / n, qw / n)

    def control_step(self, q_all=None) -> None:
        """Run one 1 kHz step.

        ``q_all``: current positions of all movable DoFs (IK order), if the caller has them.
        """
        if self.cmd_pos is None:
            return
        if self.ref_pos is None:
            self.ref_pos, self.ref_quat = self.tool_pose()
        if self._ref_q is None:
            self._ref_q = tuple(float(v) for v in self.ref_quat)
            self._ref_w = (0.0, 0.0, 0.0)
        cp, rp = self.cmd_pos, self.ref_pos
        sx, sy, sz = cp[0] - rp[0], cp[1] - rp[1], cp[2] - rp[2]
        vmax = self.cfg.max_cartesian_speed_m_s * self.dt
        n = math.sqrt(sx * sx + sy * sy + sz * sz)
        if n <= vmax:
            px, py, pz = float(cp[0]), float(cp[1]), float(cp[2])
        else:
            f = vmax / n
            px, py, pz = rp[0] + sx * f, rp[1] + sy * f, rp[2] + sz * f
        self.ref_pos = np.array([px, py, pz])
        self._track_orientation()
        self.ref_quat = np.array(self._ref_q)
        k = self.cfg.cartesian_stiffness_n_m
        if k:
            m, d = self._comp_m, self._comp_d
            if m is None:
                wn = 2 * math.pi * self.cfg.compliance_natural_hz
                m = self._comp_m = k / wn ** 2
                d = self._comp_d = 2 * self.cfg.compliance_damping_ratio * math.sqrt(k * m)
            fe = self.external_force
            if self.cfg.compliance_force_filter_hz:
                a = 1.0 - math.exp(-2.0 * math.pi * self.cfg.compliance_force_filter_hz * self.dt)
                ff = self._f_filt
                ff = self._f_filt = [ff[i] + a * (float(fe[i]) - ff[i]) for i in range(3)]
                fe = ff
            dv, de = self._defl_v, self._defl
            dt = self.dt
            dv = [dv[i] + (float(fe[i]) - d * dv[i] - k * de[i]) / m * dt for i in range(3)]
            de = [de[i] + dv[i] * dt for i in range(3)]
            self._defl_v, self._defl = dv, de
            px, py, pz = px + de[0], py + de[1], pz + de[2]
        target = (px, py, pz) + self._ref_q
        last = self._ik_target
        if last is not None and self.cfg.servo != "pd":
            moved = math.sqrt((px - last[0]) ** 2 + (py - last[1]) ** 2 + (pz - last[2]) ** 2)
            dot = abs(sum(target[i] * last[i] for i in range(3, 7)))
            turned = 2.0 * math.acos(min(1.0, dot))
            if moved < self.cfg.ik_tolerance_m and turned < self.cfg.ik_tolerance_rad:
                if self._v_ff_nonzero:  # the target stopped: stop the velocity feed-forward once
                    self._v_ff_nonzero = False
                    self._send_motor(self._q_target_list, [0.0] * 7)
                return
        self._ik_target = target
        if q_all is None:
            q_all = [s[0] for s in p.getJointStates(self.body, self.dofs, physicsClientId=self.c)]
        # warm start (and null-space rest posture) = the previous joint targets, not the measured
        # joints: the solution then depends on the target only, never on the servo's tracking error
        # (see the docstring)
        seed = list(q_all)
        prev = self._q_target_list
        if self.cfg.ik_seed_from_targets:
            for k, i in enumerate(self.arm_dof_pos):
                seed[i] = prev[k]
        sol = p.calculateInverseKinematics(
            self.body, self.tool_link, [px, py, pz], list(self._ref_q),
            lowerLimits=self._lower_l, upperLimits=self._upper_l, jointRanges=self._ranges_l,
            restPoses=seed, currentPositions=seed, maxNumIterations=self.cfg.ik_iterations,
            residualThreshold=self.cfg.ik_residual_m, physicsClientId=self.c)
        lo, hi = self._lower_l, self._upper_l
        q_new = [min(max(sol[i], lo[i]), hi[i]) for i in self.arm_dof_pos]
        inv_dt = 1.0 / self.dt
        v_ff = [(q_new[i] - prev[i]) * inv_dt for i in range(7)]
        self._q_target_list = q_new
        self.q_target = np.array(q_new)
        if self.cfg.servo == "pd":
            st = p.getJointStates(self.body, self.dofs, physicsClientId=self.c)
            q_all = [s[0] for s in st]
            qd_all = [s[1] for s in st]
            # gravity feed-forward from the model (at the measured posture; velocities are slow
            # here)
            zeros = [0.0] * len(q_all)
            tau_ff = np.array(p.calculateInverseDynamics(self.body, q_all, zeros, zeros,
                                                         physicsClientId=self.c))[self.arm_dof_pos]
            q = np.array(q_all)[self.arm_dof_pos]
            qd = np.array(qd_all)[self.arm_dof_pos]
            tau = (tau_ff + np.asarray(self.cfg.kp) * (np.array(q_new) - q)
                   + np.asarray(self.cfg.kd) * (np.array(v_ff) - qd))
            tau = np.clip(tau, -self.effort, self.effort)
            self.last_efforts = tau
            p.setJointMotorControlArray(self.body, self.joints, p.TORQUE_CONTROL, forces=list(tau),
                                        physicsClientId=self.c)
            return
        self._v_ff_nonzero = True
        self._send_motor(q_new, v_ff)

    def _send_motor(self, q, v) -> None:
        p.setJointMotorControlArray(
            self.body, self.joints, p.POSITION_CONTROL, targetPositions=q, targetVelocities=v,
            forces=self._effort_l, positionGains=self._kp_l, velocityGains=self._kv_l,
            physicsClientId=self.c)

    # compliance state as numpy (read-only views for inspection)
    @property
    def defl(self) -> np.ndarray:
        return np.array(self._defl)

    @property
    def defl_v(self) -> np.ndarray:
        return np.array(self._defl_v)
