"""The parallel gripper: 1 kHz grip-force loop and the soft fingertip contact model.

How each piece is realised in PyBullet, and why:

Force loop. The PR2 ran a 1 kHz PID on the gripping force on top of its gripper position controller.
Here the same structure: each finger is a prismatic joint servoed by PyBullet's (implicit, hence stiff
and stable) velocity motor with the PR2 gripper's effort limit, and the 1 kHz force loop turns the force
error into the fingers' closing velocity: v = K(N)·(e + K_i·∫e dt), e = N_cmd − N_meas, N_meas =
mean of the tips' contact normal forces (what the Optoforce tips measure). The finger position integrates
v, so even K_i = 0 (the default) is an integral force loop with no steady-state error. K(N) = 1/(τ·K_c(N)) is scheduled on the
tips' tangent stiffness K_c = 2·√(k·N) (quadratic law), so the force responds with the same time
constant τ at 5 N as at 120 N. The closing speed is limited (``max_speed_m_s``). A first version drove
the fingers in TORQUE_CONTROL (feed-forward N_cmd): the soft tips' stored energy flung the fingers open
when the command stepped down (120 → 5 N) and the rod fell — a servoed finger, like the PR2's screw
drive, does not do that. Both fingers get the same closing velocity plus a centring term (the mechanical
linkage that keeps PR2 fingers symmetric). The commanded force is clamped to the gripper's range and
never below its minimum, so the grip never opens on its own (``command_force``).

Soft fingertips (seed 003, Yoshida–Arimoto–Tahara): the reproducing force of a hemispherical soft tip
is f = k·Δx² in the deformation Δx, with a viscous term ξ(Δx)·Δẋ, ξ = c·Δx. PyBullet contacts are
linear spring-dampers (``contactStiffness``/``contactDamping`` → ERP/CFM of a soft constraint). Every
step, each tip's contact stiffness is set to the *secant* stiffness of the quadratic law at the
commanded grip N_c: k_s = √(k·N_c), so that at the steady grip the tip sinks in by N/k_s = √(N/k), the
quadratic law's deformation (checked in the tests), and its damping to ξ = c·√(N_c/k). During a grip
transient the contact is linear around that operating point — that is the approximation. The stiffness
follows the *commanded* force, an exogenous input: tying it to the measured force (k_s = √(k·N_meas)) is a
positive feedback while the tip is still sinking in (measured: it ejected the fingers at first contact),
and tying it to the measured penetration (k_s = k·Δx) made the anchored contacts below refresh constantly.

Trap (measured): with ``frictionAnchor`` on a body, Bullet keeps a sticking contact point for good
(``replaceContactPoint`` refuses to replace it while inside the friction cone), and with it the
stiffness, damping and spinning friction combined when the contact was created: per-step changes are
silently ignored. Without the anchor, though, a held rod creeps out of the grasp under its own weight
(measured 0.25 mm/s at 120 N, rod at 45°: velocity-level friction has no positional term). So the tips
carry the anchor, and the gripper *refreshes* a tip's contact when its wanted stiffness has moved more
than ``stiffness_refresh_tol`` from the one frozen in: for that one step the tip's anchor is off, Bullet
replaces the contact point with one carrying the current coefficients, and the anchor is back on the next
step. The spinning coefficient is constant for γ = 0 (the calibrated presets); for γ > 0 it is refreshed
the same way.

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
BULLET_SPIN_EFFICIENCY = 1.04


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
        for link in self.finger_links:
            p.changeDynamics(body, link, lateralFriction=material.tip_mu_g, rollingFriction=0.0,
                             spinningFriction=self.spin_coefficient(10.0), physicsClientId=client)
        self.n_cmd = 0.0
        self.integral = 0.0
        self.prev_err = 0.0
        self.tip_normal = np.zeros(2)  # per-tip normal force of the last step
        self.applied = np.zeros(2)  # motor force of each finger joint (opening positive)
        self.tip_depth = np.zeros(2)
        self.frozen = [None, None]  # (stiffness, spin) the anchored contact points carry
        self.anchors = True  # off while the grasp is being formed (world.py), so no shear is locked in
        self.set_soft_contact(1.0)

    # --- model ---------------------------------------------------------------------------------------
    def spin_coefficient(self, grip_n: float) -> float:
        return self.mat.torsion_coeff * max(grip_n, 1e-3) ** self.mat.torsion_gamma / (2.0 * BULLET_SPIN_EFFICIENCY)

    def torsion_limit(self, grip_n: float) -> float:
        """The model's break-away torque of the whole grasp, N·m."""
        return self.mat.torsion_coeff * grip_n ** (1.0 + self.mat.torsion_gamma)

    def deformation(self, force_n: float) -> float:
        return float(np.sqrt(max(force_n, 0.0) / self.tip.k_quadratic_n_m2))

    def set_soft_contact(self, grip_n: float, spin: float = None) -> None:
        spin = self.spin_coefficient(10.0) if spin is None else spin
        tol = self.tip.stiffness_refresh_tol
        n = max(float(grip_n), self.tip.min_force_for_stiffness_n)
        for i, link in enumerate(self.finger_links):
            k_s = float(np.sqrt(self.tip.k_quadratic_n_m2 * n))  # secant stiffness of f = kΔx² at force n
            d = self.tip.c_damping_n_s_m2 * self.deformation(n)  # ξ = c·Δx
            fr = self.frozen[i]
            refresh = (not self.anchors or fr is None or abs(k_s / fr[0] - 1.0) > tol
                       or abs(spin / fr[1] - 1.0) > tol)
            if refresh:
                self.frozen[i] = (k_s, spin)
            p.changeDynamics(self.body, link, contactStiffness=k_s, contactDamping=d, spinningFriction=spin,
                             frictionAnchor=0 if refresh else 1, physicsClientId=self.c)

    # --- commands ------------------------------------------------------------------------------------
    def command_force(self, force_n: float) -> float:
        lo, hi = self.cfg.force_range_n
        self.n_cmd = float(np.clip(force_n, lo, hi))
        return self.n_cmd

    def measured_grip(self) -> float:
        return float(np.mean(self.tip_normal))

    # --- 1 kHz loop ----------------------------------------------------------------------------------
    def control_step(self, tip_normal: np.ndarray, tip_depth: np.ndarray) -> None:
        """tip_normal, tip_depth: the tips' contact normal forces and penetration depths of the last step."""
        self.tip_normal = np.asarray(tip_normal, float)
        self.tip_depth = np.asarray(tip_depth, float)
        n_meas = self.measured_grip()
        err = self.n_cmd - n_meas
        n_ref = max(self.n_cmd, n_meas, 1.0)
        k_c = 2.0 * np.sqrt(self.tip.k_quadratic_n_m2 * n_ref)  # tangent stiffness of one tip, N/m
        # two tips in series with the rod: the opening changes each tip's deformation by half the motion
        gain = 1.0 / (self.cfg.time_constant_s * k_c)
        if n_meas > 0.05:
            self.integral = float(np.clip(self.integral + err * self.dt, -self.cfg.integral_limit_n_s,
                                          self.cfg.integral_limit_n_s))
        else:
            self.integral = 0.0  # no contact: close at the proportional rate, no wound-up memory
        v_close = gain * (err + self.cfg.ki * self.integral)
        v_close = float(np.clip(v_close, -self.cfg.max_speed_m_s, self.cfg.max_speed_m_s))
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        q = np.array([s[0] for s in st])
        # linkage: the more open finger closes faster; zero net motion of the pair
        d = self.cfg.centering_rate_1_s * (q[0] - q[1]) / 2.0
        v_open = np.array([-v_close - d, -v_close + d])
        p.setJointMotorControlArray(self.body, self.joints, p.VELOCITY_CONTROL, targetVelocities=list(v_open),
                                    forces=[self.cfg.max_effort_n] * 2, physicsClientId=self.c)
        self.applied = np.array([s[3] for s in st])
        self.set_soft_contact(self.n_cmd, self.spin_coefficient(max(n_meas, 0.1)))

    def joint_states(self) -> Tuple[List[str], np.ndarray, np.ndarray, np.ndarray]:
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        return (list(self.joint_names), np.array([s[0] for s in st]), np.array([s[1] for s in st]),
                np.array([s[3] for s in st]))

    def opening_m(self) -> float:
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        return float(st[0][0] + st[1][0])
