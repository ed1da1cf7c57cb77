"""The PR2-like 7-DoF arm and its 1 kHz Cartesian pose controller.

How it is realised in PyBullet, and why:
- The arm is ``urdf/pr2_left_arm_gripper.urdf`` (written from the PR2 kinematics, see
  ``urdf/generate.py``), loaded with a fixed base at the origin; the gripper is part of the same
  multibody so the fingers ride on the wrist without a soft weld.
- The PR2's real-time Cartesian pose controller is replaced by what it amounts to at 1 kHz: each step
  the commanded gripping-point pose (``l_gripper_tool_frame``) is turned into joint targets by
  ``calculateInverseKinematics`` (damped least squares, null space pulled towards the current posture,
  warm-started from the current joint state, so successive solutions are continuous), the targets are
  clamped to the PR2 joint limits, and PyBullet's joint position motors track them with a velocity
  feed-forward (the IK solution's finite difference), which removes the lag of a pure position loop.
  The finger joints are not on the chain to the tool frame, so IK never touches them.
- Compliance: the PR2's Cartesian controller is a PD on the pose, so the gripper yields to contact
  forces. A rigid position source would make any force loop on top of it (the admittance controller)
  see an almost infinite contact stiffness. The gripping point therefore follows command + e, with e
  the deflection of a virtual mass-spring-damper (``cartesian_stiffness_n_m``, ~20 Hz, critically
  damped) driven by the external force on the gripper (rod and table contacts, from world.py).
  Rotation stays stiff (the method assumes a constant, known gripper orientation).
- The commanded pose is rate-limited (``max_cartesian_speed_m_s``) as a safety net against jumps.
- Tracking error is the distance between the commanded and the actual gripping point.
- The real PR2 arm is spring-counterbalanced; here the motors' effort limits are raised instead
  (see the URDF generator) so that gravity does not sag the arm.
"""
from typing import List, Optional, Tuple

import numpy as np
import pybullet as p

ARM_JOINTS = [
    "l_shoulder_pan_joint", "l_shoulder_lift_joint", "l_upper_arm_roll_joint", "l_elbow_flex_joint",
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
        self.effort = np.array([p.getJointInfo(body, j, physicsClientId=client)[10] for j in self.joints])
        self.q_target = self.joint_positions()
        self.cmd_pos: Optional[np.ndarray] = None
        self.cmd_quat: Optional[np.ndarray] = None
        self.ref_pos: Optional[np.ndarray] = None  # rate-limited reference actually pursued
        self.ref_quat: Optional[np.ndarray] = None
        self.last_efforts = np.zeros(7)
        if cfg.servo == "pd":
            p.setJointMotorControlArray(body, self.joints, p.VELOCITY_CONTROL, forces=[0.0] * 7, physicsClientId=client)
        self.defl = np.zeros(3)  # compliance deflection e and its rate
        self.defl_v = np.zeros(3)
        self.external_force = np.zeros(3)

    # --- state -------------------------------------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        return np.array([s[0] for s in p.getJointStates(self.body, self.joints, physicsClientId=self.c)])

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

    # --- IK ------------------------------------------------------------------------------------------
    def _ik(self, pos, quat, iters: int, rest: np.ndarray) -> np.ndarray:
        sol = p.calculateInverseKinematics(
            self.body, self.tool_link, list(pos), list(quat),
            lowerLimits=list(self.lower), upperLimits=list(self.upper), jointRanges=list(self.ranges),
            restPoses=list(rest), maxNumIterations=iters, residualThreshold=self.cfg.ik_residual_m,
            physicsClientId=self.c)
        return np.clip(np.array(sol), self.lower, self.upper)

    def _all_dof_positions(self) -> np.ndarray:
        return np.array([s[0] for s in p.getJointStates(self.body, self.dofs, physicsClientId=self.c)])

    def reset_to_pose(self, pos, quat) -> float:
        """Teleport the arm to a joint configuration reaching (pos, quat); returns the residual (m, rad)."""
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
        self.cmd_pos, self.cmd_quat = np.array(pos, float), np.array(quat, float)
        self.ref_pos, self.ref_quat = self.cmd_pos.copy(), self.cmd_quat.copy()
        return best[0]

    # --- control -------------------------------------------------------------------------------------
    def command(self, pos, quat) -> None:
        q = np.asarray(quat, float)
        self.cmd_pos = np.asarray(pos, float).copy()
        self.cmd_quat = q / np.linalg.norm(q)

    def control_step(self) -> None:
        if self.cmd_pos is None:
            return
        if self.ref_pos is None:
            self.ref_pos, self.ref_quat = self.tool_pose()
        step = self.cmd_pos - self.ref_pos
        vmax = self.cfg.max_cartesian_speed_m_s * self.dt
        n = np.linalg.norm(step)
        self.ref_pos = self.cmd_pos.copy() if n <= vmax else self.ref_pos + step * (vmax / n)
        self.ref_quat = self.cmd_quat
        k = self.cfg.cartesian_stiffness_n_m
        if k:
            wn = 2 * np.pi * self.cfg.compliance_natural_hz
            m = k / wn ** 2
            d = 2 * self.cfg.compliance_damping_ratio * np.sqrt(k * m)
            acc = (self.external_force - d * self.defl_v - k * self.defl) / m
            self.defl_v = self.defl_v + acc * self.dt
            self.defl = self.defl + self.defl_v * self.dt
        sol = self._ik(self.ref_pos + self.defl, self.ref_quat, self.cfg.ik_iterations, self._all_dof_positions())
        q_new = sol[self.arm_dof_pos]
        v_ff = (q_new - self.q_target) / self.dt
        self.q_target = q_new
        if self.cfg.servo == "pd":
            st = p.getJointStates(self.body, self.dofs, physicsClientId=self.c)
            q_all = [s[0] for s in st]
            qd_all = [s[1] for s in st]
            # gravity feed-forward from the model (at the measured posture; velocities are slow here)
            zeros = [0.0] * len(q_all)
            tau_ff = np.array(p.calculateInverseDynamics(self.body, q_all, zeros, zeros,
                                                         physicsClientId=self.c))[self.arm_dof_pos]
            q = np.array(q_all)[self.arm_dof_pos]
            qd = np.array(qd_all)[self.arm_dof_pos]
            tau = tau_ff + np.asarray(self.cfg.kp) * (q_new - q) + np.asarray(self.cfg.kd) * (v_ff - qd)
            tau = np.clip(tau, -self.effort, self.effort)
            self.last_efforts = tau
            p.setJointMotorControlArray(self.body, self.joints, p.TORQUE_CONTROL, forces=list(tau),
                                        physicsClientId=self.c)
            return
        p.setJointMotorControlArray(
            self.body, self.joints, p.POSITION_CONTROL, targetPositions=list(q_new), targetVelocities=list(v_ff),
            forces=list(self.effort), positionGains=[self.cfg.position_gain] * 7,
            velocityGains=[self.cfg.velocity_gain] * 7, physicsClientId=self.c)
