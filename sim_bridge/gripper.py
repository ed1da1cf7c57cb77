"""The parallel gripper: 1 kHz grip-force loop and the soft fingertip contact model.

How each piece is realised in PyBullet, and why:

Force loop. The PR2 ran a 1 kHz PID on the gripping force on top of its gripper position
controller. Here the same structure: each finger is a prismatic joint servoed by PyBullet's
(implicit, hence stiff and stable) velocity motor with the PR2 gripper's effort limit, and the
1 kHz force loop turns the force error into the fingers' closing velocity:
v = K(N)·(e + K_i·∫e dt), e = N_cmd − N_meas, N_meas = mean of the tips' contact normal forces
(what the Optoforce tips measure). The finger position integrates v, so even K_i = 0 (the default)
is an integral force loop with no steady-state error. K(N) = 1/(τ·K_c(N)) is scheduled on the tips'
tangent stiffness K_c = 2·√(k·N) (quadratic law), so the force responds with the same time constant
τ at 5 N as at 120 N. The closing speed is limited (``max_speed_m_s``). A first version drove the
fingers in TORQUE_CONTROL (feed-forward N_cmd): the soft tips' stored energy flung the fingers open
when the command stepped down (120 → 5 N) and the rod fell — a servoed finger, like the PR2's screw
drive, does not do that. Both fingers get the same closing velocity plus a centring term (the
mechanical linkage that keeps PR2 fingers symmetric). The commanded force is clamped to the
gripper's range and never below its minimum, so the grip never opens on its own
(``command_force``).

Soft fingertips (seed 003, Yoshida–Arimoto–Tahara): the reproducing force of a hemispherical soft
tip is f = k·Δx² in the deformation Δx, with a viscous term ξ(Δx)·Δẋ, ξ = c·Δx. PyBullet contacts
are linear spring-dampers (``contactStiffness``/``contactDamping`` → ERP/CFM of a soft constraint).
Every step, each tip's contact stiffness is set to the *secant* stiffness of the quadratic law at
the commanded grip N_c: k_s = √(k·N_c), so that at the steady grip the tip sinks in by
N/k_s = √(N/k), the quadratic law's deformation (checked in the tests), and its damping to
ξ = c·√(N_c/k). During a grip transient the contact is linear around that operating point — that is
the approximation. The stiffness follows the *commanded* force, an exogenous input: tying it to the
measured force (k_s = √(k·N_meas)) is a positive feedback while the tip is still sinking in
(measured: it ejected the fingers at first contact), and tying it to the measured penetration
(k_s = k·Δx) made the anchored contacts below refresh constantly.

Trap (measured): with ``frictionAnchor`` on a body, Bullet keeps a sticking contact point for good
(``replaceContactPoint`` refuses to replace it while inside the friction cone), and with it the
stiffness, damping and spinning friction combined when the contact was created: per-step changes
are silently ignored. Without the anchor, though, a held rod creeps out of the grasp under its own
weight (measured 0.25 mm/s at 120 N, rod at 45°: velocity-level friction has no positional term).
So the tips carry the anchor, and the gripper *refreshes* a tip's contact when its wanted stiffness
has moved more than ``stiffness_refresh_tol`` from the one frozen in: for that one step the tip's
anchor is off, Bullet replaces the contact point with one carrying the current coefficients, and
the anchor is back on the next step. The spinning coefficient is constant for γ = 0 (the calibrated
presets); for γ > 0 it is refreshed the same way.

Second trap (measured): Bullet stores a contact's normal in *world* coordinates and never turns it
with the bodies (``refreshContactPoints`` updates the points, not the normal). An anchored tip
contact therefore keeps the normal it had when it was created, and when the wrist turns about an
axis across the grasp axis (the F/T calibration's turn about the tool z axis) the frozen normals
fell 16° behind the real ones after a 20° turn: Bullet added a second point per tip, the grip split
60/60 N between them (torsional friction acts on one point per manifold, so the torsion limit
halved), the rod tilted 4° out of the grasp plane, shifted 3 mm along the grasp axis, and then
crept 0.6°/s about it. So world.py also checks each tip's contact normal against the actual
sphere–capsule normal (tip centre minus the closest point of the rod's axis) and a tip whose normal
is more than ``normal_refresh_tol_rad`` (1°) off is refreshed the same way. A turn about the grasp
axis itself leaves the normals valid and refreshes nothing. OPEN (measured, not understood): during
a 20° turn across the grasp axis in 0.6 s the rod still moves ≈ 0.35 mm along itself and
tilts ≈ 0.8° out of the grasp plane (≈ 0.16° about the grasp axis); this does not depend on the
solver iterations (150–300), the refresh tolerance (0.25–3°), the turn's speed or ``frictionERP``,
and does not happen in the upright grasp with gravity tilted by the same 20° (test_wrist_turn.py,
xfail).

The per-step ``changeDynamics`` calls are issued only when a value (or the anchor flag) changes.

Torsional friction (soft-finger limit, METHOD.md): PyBullet's ``spinningFriction`` makes each
contact resist spinning about its normal — here the grasp axis — up to s·N_contact. Every step the
tips get s = μ_t·N^γ / (2·κ), N the measured grip, so the grasp breaks at τ_max = μ_t·N^(1+γ):
Coulomb for γ = 0, Xydas–Kao for γ > 0. κ is Bullet's measured efficiency of the spinning
constraint (break-away torque per contact = κ·s·N; MEASURED.md found 1.65/2 with sphere tips,
re-measured for this gripper by test_breakaway_torque_linear_in_grip). Seed 003's spin viscosity
(c_t·ω_rel) is added in world.py as an explicit torque pair on the rod and the palm.

Friction assignment (MEASURED.md): tips carry lateral μ_g and the spinning coefficient; the rod
carries lateral 1 and spinning 0, so the tip–rod pair gets μ_g and s, not their products.
"""
import math
from typing import List, Tuple

import numpy as np
import pybullet as p

from .arm import joint_index_by_name, link_index_by_name

FINGER_JOINTS = ["l_gripper_l_finger_joint", "l_gripper_r_finger_joint"]
FINGER_LINKS = ["l_gripper_l_finger_link", "l_gripper_r_finger_link"]
TIP_FRAMES = ["l_gripper_l_tip_frame", "l_gripper_r_tip_frame"]
# Bullet's spinning-friction efficiency for these sphere tips:
# break-away torque per contact = κ·s·N.
BULLET_SPIN_EFFICIENCY = 1.04


class Gripper:
    def __init__(self, client: int, body: int, cfg, tip_cfg, material, dt_s: float):
        self.c, self.body, self.cfg, self.tip = client, body, cfg, tip_cfg
        self.mat, self.dt = material, dt_s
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
        # off while the grasp is being formed (scene.py), so no shear is locked in
        self.anchors = True
        self.refreshes = 0  # count of tip-contact refreshes (diagnostics)
        self._grip = 0.0
        self._sent = [None, None]  # last (stiffness, damping, spin, anchor) sent per tip
        self._soft_n = None
        self._soft_kd = None
        self._spin10 = self.spin_coefficient(10.0)
        self._spin_const = material.torsion_gamma == 0.0  # γ = 0: s does not depend on the grip
        self._effort2 = [float(cfg.max_effort_n)] * 2
        self.set_soft_contact(1.0)

    # --- model ---------------------------------------------------------------------------------
    def spin_coefficient(self, grip_n: float) -> float:
        return (self.mat.torsion_coeff * max(grip_n, 1e-3) ** self.mat.torsion_gamma
                / (2.0 * BULLET_SPIN_EFFICIENCY))

    def torsion_limit(self, grip_n: float) -> float:
        """Return the model's break-away torque of the whole grasp, N·m."""
        return self.mat.torsion_coeff * grip_n ** (1.0 + self.mat.torsion_gamma)

    def deformation(self, force_n: float) -> float:
        return float(np.sqrt(max(force_n, 0.0) / self.tip.k_quadratic_n_m2))

    def set_soft_contact(self, grip_n: float, spin: float = None, stale=None) -> None:
        """Set the tip contacts' stiffness/damping/spinning for grip ``grip_n``.

        ``stale[i]``: tip i's anchored contact carries a wrong normal and must be refreshed
        (world.py).
        """
        spin = self._spin10 if spin is None else spin
        tol = self.tip.stiffness_refresh_tol
        n = max(float(grip_n), self.tip.min_force_for_stiffness_n)
        if n != self._soft_n:  # secant stiffness of f = kΔx² at force n, and ξ = c·Δx
            self._soft_n = n
            self._soft_kd = (math.sqrt(self.tip.k_quadratic_n_m2 * n),
                             self.tip.c_damping_n_s_m2 * self.deformation(n))
        k_s, d = self._soft_kd
        for i in range(2):
            fr = self.frozen[i]
            refresh = (not self.anchors or fr is None or abs(k_s / fr[0] - 1.0) > tol
                       or abs(spin / fr[1] - 1.0) > tol or (stale is not None and stale[i]))
            if refresh:
                self.frozen[i] = (k_s, spin)
                self.refreshes += 1
            want = (k_s, d, spin, 0 if refresh else 1)
            if want != self._sent[i]:
                self._sent[i] = want
                p.changeDynamics(self.body, self.finger_links[i], contactStiffness=k_s,
                                 contactDamping=d, spinningFriction=spin, frictionAnchor=want[3],
                                 physicsClientId=self.c)

    # --- commands ------------------------------------------------------------------------------
    def command_force(self, force_n: float) -> float:
        lo, hi = self.cfg.force_range_n
        self.n_cmd = float(np.clip(force_n, lo, hi))
        return self.n_cmd

    def measured_grip(self) -> float:
        return self._grip

    # --- 1 kHz loop ----------------------------------------------------------------------------
    def control_step(self, tip_normal, tip_depth, stale=None, finger_states=None,
                     sensed_normal=None) -> None:
        """Run the 1 kHz force loop once.

        tip_normal, tip_depth: the tips' contact normal forces and penetration depths of the last
        step (the physics); sensed_normal: the fingertip sensors' normal readings, which the loop
        closes on (``force_feedback`` "optoforce"; None or "true": on tip_normal); stale: per tip,
        its contact normal is out of date (refresh it); finger_states: getJointStates of the
        finger joints if the caller has them.
        """
        n0, n1 = float(tip_normal[0]), float(tip_normal[1])
        self.tip_normal = np.array([n0, n1])
        self.tip_depth = np.array([float(tip_depth[0]), float(tip_depth[1])])
        self._grip = 0.5 * (n0 + n1)  # the true grip (the physics: torsion limit, drop checks)
        if sensed_normal is not None and self.cfg.force_feedback == "optoforce":
            n_meas = 0.5 * (float(sensed_normal[0]) + float(sensed_normal[1]))
        else:
            n_meas = self._grip
        err = self.n_cmd - n_meas
        n_ref = max(self.n_cmd, n_meas, 1.0)
        # tangent stiffness of one tip, N/m
        k_c = 2.0 * math.sqrt(self.tip.k_quadratic_n_m2 * n_ref)
        # two tips in series with the rod: the opening changes each tip's deformation by half the
        # motion
        gain = 1.0 / (self.cfg.time_constant_s * k_c)
        if n_meas > 0.05:
            lim = self.cfg.integral_limit_n_s
            self.integral = min(max(self.integral + err * self.dt, -lim), lim)
        else:
            self.integral = 0.0  # no contact: close at the proportional rate, no wound-up memory
        vmax = self.cfg.max_speed_m_s
        v_close = min(max(gain * (err + self.cfg.ki * self.integral), -vmax), vmax)
        st = (finger_states if finger_states is not None
              else p.getJointStates(self.body, self.joints, physicsClientId=self.c))
        # linkage: the more open finger closes faster; zero net motion of the pair
        d = self.cfg.centering_rate_1_s * (st[0][0] - st[1][0]) / 2.0
        p.setJointMotorControlArray(self.body, self.joints, p.VELOCITY_CONTROL,
                                    targetVelocities=[-v_close - d, -v_close + d],
                                    forces=self._effort2, physicsClientId=self.c)
        self.applied = np.array([st[0][3], st[1][3]])
        spin = self._spin10 if self._spin_const else self.spin_coefficient(max(self._grip, 0.1))
        self.set_soft_contact(self.n_cmd, spin, stale)

    def joint_states(self) -> Tuple[List[str], np.ndarray, np.ndarray, np.ndarray]:
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        return (list(self.joint_names), np.array([s[0] for s in st]), np.array([s[1] for s in st]),
                np.array([s[3] for s in st]))

    def opening_m(self) -> float:
        st = p.getJointStates(self.body, self.joints, physicsClientId=self.c)
        return float(st[0][0] + st[1][0])
