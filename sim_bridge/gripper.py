"""The parallel gripper: 1 kHz grip-force loop and the soft fingertip contact model.

How each piece is realised in PyBullet, and why:

Force loop. The PR2 ran a 1 kHz PID on the gripping force on top of its gripper position controller.
Here each finger is a prismatic joint driven in TORQUE_CONTROL (its default velocity motor disabled):
the closing force is the commanded grip N_cmd (feed-forward) plus a PID on the measured grip
N_meas = mean of the two tips' contact normal forces (what the Optoforce tips measure). The feed-forward
makes the static grip exact; the PID removes what the fingers' own dynamics and the centring coupling
take. The commanded force is clamped to the PR2 gripper's range and never below its minimum, so the
grip never opens on its own (``command_force``). A stiff spring-damper between the two finger joints
plays the mechanical linkage that keeps PR2 fingers symmetric; it sums to zero on the object.

Soft fingertips (seed 003, Yoshida–Arimoto–Tahara): the reproducing force of a hemispherical soft tip
is f = k·Δx² in the deformation Δx, with a viscous term ξ(Δx)·Δẋ, ξ = c·Δx. PyBullet contacts are
linear spring-dampers (``contactStiffness``/``contactDamping`` → ERP/CFM of a soft constraint). Every
step, each tip's contact stiffness is set to the *secant* stiffness of the quadratic law at the tip's
current load, k_s = √(k·N) (so f = k_s·Δx holds exactly at Δx = √(N/k), the quadratic law's
deformation), and its damping to c·Δx. At a steady grip the tip therefore sinks by √(N/k) into the rod
as the quadratic law says (checked in the tests); the per-step update is a contraction (slope 1/2 at
the fixed point), so it converges without oscillating. The contact impulse itself is linear within a
step, which is the approximation.

Torsional friction (soft-finger limit, METHOD.md): PyBullet's ``spinningFriction`` makes each contact
resist spinning about its normal — here the grasp axis — up to s·N_contact. Every step the tips get
s = μ_t·N^γ / (2·κ), N the measured grip, so the grasp breaks at τ_max = μ_t·N^(1+γ): Coulomb for
γ = 0, Xydas–Kao for γ > 0. κ is Bullet's measured efficiency of the spinning constraint (break-away
torque per contact = κ·s·N; MEASURED.md found 1.65/2 with sphere tips, re-measured for this gripper
by test_breakaway_torque_linear_in_grip). Seed 003's spin viscosity (c_t·ω_rel) is added in world.py
as an explicit torque pair on the rod and the palm.

Friction assignment (MEASURED.md): tips carry lateral μ_g and the spinning coefficient; the rod
carries lateral 1 and spinning 0, so the tip–rod pair gets μ_g and s, not their products.
"""
from typing import List, Tuple

import numpy as np
import pybullet as p

from .arm import joint_index_by_name, link_index_by_name

FINGER_JOINTS = ["l_gripper_l_finger_joint", "l_gripper_r_finger_joint"]
FINGER_LINKS = ["l_gripper_l_finger_link", "l_gripper_r_finger_link"]
TIP_FRAMES = ["l_gripper_l_tip_frame", "l_gripper_r_tip_frame"]
# Bullet's spinning-friction efficiency for these sphere tips: break-away torque per contact = κ·s·N.
BULLET_SPIN_EFFICIENCY = 0.825


class Gripper:
    def __init__(self, client: int, body: int, cfg, tip_cfg, material, dt_s: float):
        self.c, self.body, self.cfg, self.tip, self.mat, self.dt = client, body, cfg, tip_cfg, material, dt_s
        jmap = joint_index_by_name(client, body)
        lmap = link_index_by_name(client, body)
        self.joint_names = list(FINGER_JOINTS)
        self.joints = [jmap[n] for n in FINGER_JOINTS]
        self.finger_links = [lmap[n] for n in FINGER_LINKS]
        self.tip_frames = [lmap[n] for n in TIP_FRAMES]
        self.palm_link = lmap["l_gripper_palm_link"]
        for j in self.joints:
            p.setJointMotorControl2(body, j, p.VELOCITY_CONTROL, force=0.0, physicsClientId=client)
        for link in self.finger_links:
            p.changeDynamics(body, link, lateralFriction=material.tip_mu_g, rollingFriction=0.0,
                             spinningFriction=self.spin_coefficient(10.0), physicsClientId=client)
        self.n_cmd = 0.0
        self.integral = 0.0
        self.prev_err = 0.0
        self.tip_normal = np.zeros(2)  # per-tip normal force of the last step
        self.applied = np.zeros(2)  # closing force applied per finger
        self.set_soft_contact(np.array([1.0, 1.0]))

    # --- model ---------------------------------------------------------------------------------------
    def spin_coefficient(self, grip_n: float) -> float:
        return self.mat.torsion_coeff * max(grip_n, 1e-3) ** self.mat.torsion_gamma / (2.0 * BULLET_SPIN_EFFICIENCY)

    def torsion_limit(self, grip_n: float) -> float:
        """The model's break-away torque of the whole grasp, N·m."""
        return self.mat.torsion_coeff * grip_n ** (1.0 + self.mat.torsion_gamma)

    def deformation(self, force_n: float) -> float:
        return float(np.sqrt(max(force_n, 0.0) / self.tip.k_quadratic_n_m2))

    def set_soft_contact(self, loads: np.ndarray) -> None:
        for link, n in zip(self.finger_links, loads):
            n = max(float(n), self.tip.min_force_for_stiffness_n)
            k_s = np.sqrt(self.tip.k_quadratic_n_m2 * n)  # secant stiffness of f = kΔx² at load n
            d = self.tip.c_damping_n_s_m2 * self.deformation(n)  # ξ = c·Δx
            p.changeDynamics(self.body, link, contactStiffness=k_s, contactDamping=d, physicsClientId=self.c)

    # --- commands ------------------------------------------------------------------------------------
    def command_force(self, force_n: float) -> float:
        lo, hi = self.cfg.force_range_n
        self.n_cmd = float(np.clip(force_n, lo, hi))
        return self.n_cmd

    def measured_grip(self) -> float:
        return float(np.mean(self.tip_normal))

    # --- 1 kHz loop ----------------------------------------------------------------------------------
    def control_step(self, tip_normal: np.ndarray) -> None:
        """tip_normal: the tips' contact normal forces of the last physics step."""
        self.tip_normal = np.asarray(tip_normal, float)
        n_meas = self.measured_grip()
        err = self.n_cmd - n_meas
        self.integral = float(np.clip(self.integral + self.cfg.ki * err * self.dt,
                                      -self.cfg.integral_limit_n, self.cfg.integral_limit_n))
        deriv = (err - self.prev_err) / self.dt
        self.prev_err = err
        closing = max(0.0, self.n_cmd + self.cfg.kp * err + self.integral + self.cfg.kd * deriv)
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        q = np.array([s[0] for s in st])
        qd = np.array([s[1] for s in st])
        # linkage: the more open finger closes harder; zero net force on the object
        diff = self.cfg.centering_stiffness_n_m * (q[0] - q[1]) + self.cfg.centering_damping_n_s_m * (qd[0] - qd[1])
        self.applied = np.array([closing + diff, closing - diff])
        # joint axis = opening direction: a closing force is a negative joint force
        p.setJointMotorControlArray(self.body, self.joints, p.TORQUE_CONTROL, forces=list(-self.applied),
                                    physicsClientId=self.c)
        grip = max(n_meas, self.tip.min_force_for_stiffness_n)
        s = self.spin_coefficient(grip)
        for link in self.finger_links:
            p.changeDynamics(self.body, link, spinningFriction=s, physicsClientId=self.c)
        self.set_soft_contact(self.tip_normal)

    def joint_states(self) -> Tuple[List[str], np.ndarray, np.ndarray, np.ndarray]:
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        return (list(self.joint_names), np.array([s[0] for s in st]), np.array([s[1] for s in st]),
                -self.applied.copy())

    def opening_m(self) -> float:
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        return float(st[0][0] + st[1][0])
