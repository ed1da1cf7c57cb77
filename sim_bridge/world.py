"""The PyBullet world of the prehensile-pushing experiments: the scene, the rod, the table,
perturbations, the sensors and the ground truth, advanced in 1 ms steps.

Scene (world frame, REP 103: x forward, y left, z up, SI units, quaternions xyzw):
- the PR2-like left arm + gripper (``arm.py``, ``gripper.py``), base on the floor at the origin;
- a rigid table (a fixed box) whose top is the surface; the surface frame lies on the table top with
  +z the surface normal (task ŷ);
- a capsule rod (``RodConfig``): the rounded tip means the contact point and the rod axis differ only by
  the tip's radius, not by a corner (MEASURED.md). Its lateral friction is 1 and its spinning/rolling
  friction 0, the table carries μ_s, the tips μ_g and the torsional coefficient, so each pair gets the
  coefficient meant for it (Bullet multiplies lateral coefficients per contact). ``frictionAnchor`` is on
  the table (so the rod's tip sticks on it: without it the tip creeps along with a sideways-moving
  gripper, MEASURED.md, and P2 does not happen) and on the fingertips (see gripper.py for why not on the
  rod, and how the tips' anchored contacts are refreshed).
- the rod–table contact is soft (``TableConfig.contact_stiffness_n_m`` = 5000 N/m, 50 N·s/m): with a rigid
  contact between a stiff position-servoed arm and a rigid table the contact force chattered between 0
  and 2f every other step, and a 1 kHz or 100 Hz force loop on it limit-cycled (measured); 5000/50 is
  smooth. It stands for the compliance the real system has there (rubber fingertips in shear, the
  cabinet); the rod sinks f/k into the table (0.15 mm at 0.75 N), and ground truth uses the actual contact
  point, so the truth includes it while an estimator assuming r_y = −y_g sees it as a bias of that size.
- the Cartesian controller is compliant (arm.py): 1000 N/m, 20 Hz, critically damped.
- gravity on (configurable), physics at 1 kHz, ``solver_iterations`` PGS iterations (the stiff grasp
  needs more than the default 50 to converge its friction impulses).

Task frame (METHOD.md): ŷ = surface normal, ẑ = grasp axis (the tool frame's y, towards the left finger,
projected on the surface plane), x̂ = ŷ × ẑ; origin on the surface. r = contact point − gripping point,
l = |r|, θ = atan2(r_x, −r_y).

Ground truth is defined as the thesis defines the state: by the actual contact point with the table
while in contact (force-weighted mean of the rod–table contact points), by the rod's lowest point
otherwise (the capsule's lower cap centre minus its radius along the normal — the point that will touch).
The axis angle is reported beside it.

Wrist wrench: see sensors.py (from the rod's Newton–Euler balance, contacts and known masses).

Perturbation: ``Perturbation`` windows apply an external force at the rod's lower tip
(``applyExternalForce``, world frame), as the manual push of the thesis's section 5.4.1. It acts on the rod
directly, so it is not part of what the wrist sensor sees except through the rod's reaction.

Grasp settling: the rod is placed at the requested (l, θ) with its axis through the gripping point,
welded to the world by a temporary constraint while the fingers close on it and the grip builds up, then
released and left to settle; only then does the clock start (``time_s`` = 0).
"""
import os
from dataclasses import dataclass
from typing import List, Tuple

import numpy as np
import pybullet as p

from .arm import Arm
from .config import WorldConfig
from .gripper import Gripper
from .sensors import AtiMini45, Optoforce

URDF_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "urdf", "pr2_left_arm_gripper.urdf")


@dataclass
class GroundTruth:
    l_m: float
    theta_rad: float
    axis_theta_rad: float
    in_contact: bool
    contact_force: np.ndarray  # surface force on the rod in the task frame (f_x, f_y, f_z), N
    object_dropped: bool
    contact_point_world: np.ndarray = None
    contact_force_world: np.ndarray = None
    r_task: np.ndarray = None  # (r_x, r_y)
    grasp_angle_rad: float = 0.0  # rod axis angle about the grasp axis relative to the gripper
    grasp_slide_m: float = 0.0  # rod centre's position along its axis relative to the gripping point


def _cross(a, b) -> np.ndarray:
    # np.cross costs ~50 µs per call on 3-vectors; this is ~1 µs
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _rot(q) -> np.ndarray:
    return np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)


def _quat_from_matrix(R: np.ndarray) -> np.ndarray:
    # robust conversion (Shepperd)
    m = R
    tr = np.trace(m)
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def task_axes(surface_quat, grasp_yaw_rad: float = 0.0) -> np.ndarray:
    """Columns x̂, ŷ, ẑ of the task frame (world) for a grasp axis at yaw ``grasp_yaw_rad`` in the surface
    plane (yaw 0: x̂ = surface x, ẑ = −surface y)."""
    S = _rot(surface_quat)
    y = S[:, 2]
    x = np.cos(grasp_yaw_rad) * S[:, 0] + np.sin(grasp_yaw_rad) * S[:, 1]
    z = _cross(x, y)
    return np.column_stack([x, y, z])


def gripper_quaternion(surface_quat, gripper_vs_normal_rad: float = 0.0, grasp_yaw_rad: float = 0.0) -> np.ndarray:
    """Tool-frame (gripping point) orientation, xyzw, for a gripper whose approach axis makes the angle
    ``gripper_vs_normal_rad`` with −(surface normal), tilted about the grasp axis (Table 5.1: 45° for S,
    0° for P1), grasp axis parallel to the surface. Tool frame (PR2): x = approach, y = grasp axis (task ẑ,
    towards the left finger), z = x × y. Positive tilt turns the approach axis towards +x̂."""
    T = task_axes(surface_quat, grasp_yaw_rad)
    xh, yh, zh = T[:, 0], T[:, 1], T[:, 2]
    ax = -np.cos(gripper_vs_normal_rad) * yh + np.sin(gripper_vs_normal_rad) * xh
    R = np.column_stack([ax, zh, _cross(ax, zh)])
    return _quat_from_matrix(R)


class SimWorld:
    def __init__(self, config: WorldConfig, gui: bool = False):
        self.cfg = config
        self.dt_s = float(config.dt_s)
        self.time_s = 0.0
        self.rng = np.random.default_rng(config.seed)
        mode = p.DIRECT
        if gui and os.environ.get("DISPLAY"):
            mode = p.GUI
        self.c = p.connect(mode)
        c = self.c
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, -config.gravity_m_s2, physicsClientId=c)
        p.setPhysicsEngineParameter(fixedTimeStep=self.dt_s, numSolverIterations=config.solver_iterations,
                                    numSubSteps=0, physicsClientId=c)
        self.gravity = np.array([0.0, 0.0, -config.gravity_m_s2])
        self.material = config.material_preset()

        # --- table -------------------------------------------------------------------------------------
        tc = config.table
        half = [tc.size_xy_m[0] / 2, tc.size_xy_m[1] / 2, tc.height_m / 2]
        if tc.collision == "plane":
            col = p.createCollisionShape(p.GEOM_PLANE, planeNormal=[0, 0, 1],
                                         collisionFramePosition=[0, 0, half[2]], physicsClientId=c)
        else:
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.4, 0.25, 1], physicsClientId=c)
        self.table = p.createMultiBody(0, col, vis, [tc.center_xy_m[0], tc.center_xy_m[1], tc.height_m / 2],
                                       physicsClientId=c)
        # frictionAnchor on the table (not the rod): see the module docstring
        p.changeDynamics(self.table, -1, lateralFriction=tc.mu_s, spinningFriction=0.0, rollingFriction=0.0,
                         frictionAnchor=int(tc.friction_anchor), physicsClientId=c)
        if tc.contact_stiffness_n_m:
            p.changeDynamics(self.table, -1, contactStiffness=tc.contact_stiffness_n_m,
                             contactDamping=tc.contact_damping_n_s_m, physicsClientId=c)
        self.surface_pos = np.array([tc.surface_origin_xy_m[0], tc.surface_origin_xy_m[1], tc.height_m])
        self.surface_quat = np.array([0.0, 0.0, 0.0, 1.0])
        self.T = task_axes(self.surface_quat, config.grasp_yaw_rad)  # refreshed from the gripper each step

        # --- arm + gripper --------------------------------------------------------------------------------
        self.robot = p.loadURDF(URDF_PATH, [0, 0, 0], useFixedBase=True,
                                flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
        self.arm = Arm(c, self.robot, config.arm, self.dt_s)
        self.gripper = Gripper(c, self.robot, config.gripper, config.tip, self.material, self.dt_s)
        # links beyond the F/T sensor: the sensor's own link frame onwards (palm, fingers, tool and tip frames)
        self.beyond_links = [j for j in range(p.getNumJoints(self.robot, physicsClientId=c)) if j >= self.arm.ft_link]
        self.beyond_mass = np.array([p.getDynamicsInfo(self.robot, j, physicsClientId=c)[0] for j in self.beyond_links])

        # --- initial pose -------------------------------------------------------------------------------
        rc = config.rod
        self.rod_radius, self.rod_length = rc.radius_m, rc.length_m
        self.rod_mass = config.rod_mass_kg()
        l0, th0 = config.initial_l_m, config.initial_theta_rad
        g_height = l0 * np.cos(th0) + config.initial_clearance_m
        self.home_quat = gripper_quaternion(self.surface_quat, config.gripper_vs_normal_rad, config.grasp_yaw_rad)
        g0 = np.array([config.initial_x_m, tc.center_xy_m[1], tc.height_m + g_height])
        self.ik_residual = self.arm.reset_to_pose(g0, self.home_quat)
        self._update_task_frame()
        g_pos, _ = self.arm.tool_pose()

        # --- rod ----------------------------------------------------------------------------------------
        seg = rc.length_m - 2 * rc.radius_m
        col = p.createCollisionShape(p.GEOM_CAPSULE, radius=rc.radius_m, height=seg, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_CAPSULE, radius=rc.radius_m, length=seg,
                                  rgbaColor=[0.8, 0.6, 0.3, 1] if config.material == "wood" else [0.2, 0.5, 0.9, 1],
                                  physicsClientId=c)
        rod_pos, rod_quat = self._rod_placement(g_pos, l0, th0)
        self.rod = p.createMultiBody(self.rod_mass, col, vis, list(rod_pos), list(rod_quat), physicsClientId=c)
        p.changeDynamics(self.rod, -1, lateralFriction=1.0, spinningFriction=0.0, rollingFriction=0.0,
                         linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        di = p.getDynamicsInfo(self.rod, -1, physicsClientId=c)
        self.rod_inertia_diag = np.array(di[2])
        # only the fingertips and the table touch the rod
        for j in range(-1, p.getNumJoints(self.robot, physicsClientId=c)):
            if j not in self.gripper.finger_links:
                p.setCollisionFilterPair(self.robot, self.rod, j, -1, 0, physicsClientId=c)

        # --- sensors ------------------------------------------------------------------------------------
        self.ati = AtiMini45(config.ati, self.rng, self.dt_s)
        self.opto = [Optoforce(config.optoforce, self.rng), Optoforce(config.optoforce, self.rng)]
        self.true_wrench_sensor = (np.zeros(3), np.zeros(3))
        self.raw = (np.zeros(3), np.zeros(3))
        self.tip_force_world = [np.zeros(3), np.zeros(3)]
        self.table_contacts: List[Tuple[np.ndarray, np.ndarray]] = []
        self.no_grasp_steps = 0
        self.applied_force = np.zeros(3)
        self.applied_point = np.zeros(3)
        self.applied_torque = np.zeros(3)
        self.user_force = None  # (force_world, point_world) for the next step only (tests, tools)
        self.user_torque = None
        self.rod_v_prev, self.rod_w_prev = np.zeros(3), np.zeros(3)
        self.palm_v_prev = np.zeros(3)
        self._last_tip_normals, self._last_tip_depths = np.zeros(2), np.zeros(2)

        # --- settle the grasp ---------------------------------------------------------------------------
        n_first = max(1.0, 0.1 * config.initial_grip_n)
        for k, j in enumerate(self.gripper.joints):
            p.resetJointState(self.robot, j, rc.radius_m - self.gripper.deformation(n_first), physicsClientId=c)
        weld = p.createConstraint(self.rod, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], list(rod_pos),
                                  childFrameOrientation=list(rod_quat), physicsClientId=c)
        p.changeConstraint(weld, maxForce=1000.0, physicsClientId=c)
        self.command_pose(g_pos, self.home_quat)
        n_settle = max(2, int(round(config.settle_s / self.dt_s)))
        self.gripper.anchors = False
        for i in range(n_settle):
            # grip ramps up over the first quarter while the rod is welded in place; weld off at half time
            ramp = min(1.0, (i + 1) / max(1, n_settle // 4))
            self.command_grip_force(n_first + ramp * (config.initial_grip_n - n_first))
            if i == n_settle // 2:
                p.removeConstraint(weld, physicsClientId=c)
            if i == n_settle // 4 + 5:
                self.gripper.anchors = True
            self.step()
        self.time_s = 0.0
        for o in self.opto:
            o.next_t = 0.0

    # --- geometry -----------------------------------------------------------------------------------------
    def _update_task_frame(self) -> None:
        _, q = self.arm.tool_pose()
        grasp = _rot(q)[:, 1]
        n = _rot(self.surface_quat)[:, 2]
        z = grasp - np.dot(grasp, n) * n
        z /= np.linalg.norm(z)
        self.T = np.column_stack([_cross(n, z), n, z])

    def _rod_placement(self, g, l, theta):
        """Rod centre and orientation so that its lowest point sits at r = l(sinθ, −cosθ) from g and its
        axis passes through g (lower cap centre = lowest point + radius·ŷ)."""
        xh, yh = self.T[:, 0], self.T[:, 1]
        r = l * np.sin(theta) * xh - l * np.cos(theta) * yh
        a = r + self.rod_radius * yh
        d = np.linalg.norm(a)
        u = a / d
        centre = g + u * (d - (self.rod_length / 2 - self.rod_radius))
        z = np.array([0.0, 0.0, 1.0])
        axis = _cross(z, u)
        s = np.linalg.norm(axis)
        if s < 1e-9:
            quat = np.array([0, 0, 0, 1.0]) if u[2] > 0 else np.array([1.0, 0, 0, 0])
        else:
            ang = np.arctan2(s, np.dot(z, u))
            quat = np.concatenate([axis / s * np.sin(ang / 2), [np.cos(ang / 2)]])
        return centre, quat

    def rod_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        pos, q = p.getBasePositionAndOrientation(self.rod, physicsClientId=self.c)
        return np.array(pos), np.array(q)

    def _rod_down_axis(self):
        pos, q = self.rod_pose()
        u = _rot(q)[:, 2]
        if np.dot(u, self.T[:, 1]) > 0:
            u = -u
        return pos, u

    def rod_lowest_point(self) -> np.ndarray:
        pos, u = self._rod_down_axis()
        return pos + u * (self.rod_length / 2 - self.rod_radius) - self.rod_radius * self.T[:, 1]

    def rod_tip_point(self) -> np.ndarray:
        pos, u = self._rod_down_axis()
        return pos + u * (self.rod_length / 2)

    # --- commands -----------------------------------------------------------------------------------------
    def command_pose(self, position_m: np.ndarray, quaternion_xyzw: np.ndarray) -> None:
        self.arm.command(position_m, quaternion_xyzw)

    def command_grip_force(self, force_n: float) -> None:
        self.gripper.command_force(force_n)

    def set_gripper_orientation(self, gripper_vs_normal_rad: float, grasp_yaw_rad: float = None) -> np.ndarray:
        """Keep the commanded position, turn the gripper to ``gripper_vs_normal_rad`` (Table 5.1); returns the quat."""
        yaw = self.cfg.grasp_yaw_rad if grasp_yaw_rad is None else grasp_yaw_rad
        q = gripper_quaternion(self.surface_quat, gripper_vs_normal_rad, yaw)
        pos = self.arm.cmd_pos if self.arm.cmd_pos is not None else self.arm.tool_pose()[0]
        self.command_pose(pos, q)
        return q

    def apply_external_force(self, force_world, point_world=None, torque_world=None) -> None:
        """An extra force (and torque) on the rod for the next step only (tests, tools)."""
        self.user_force = (np.asarray(force_world, float),
                           np.asarray(point_world if point_world is not None else self.rod_pose()[0], float))
        self.user_torque = None if torque_world is None else np.asarray(torque_world, float)

    # --- stepping -----------------------------------------------------------------------------------------
    def _tip_contacts(self):
        normals, forces, points = np.zeros(2), [np.zeros(3), np.zeros(3)], [None, None]
        depths = np.zeros(2)
        for i, link in enumerate(self.gripper.finger_links):
            cps = p.getContactPoints(self.robot, self.rod, link, -1, physicsClientId=self.c)
            F = np.zeros(3)
            P = np.zeros(3)
            n_sum = 0.0
            for cp in cps:
                n = cp[9]
                # force on body A (the tip): normal along contactNormalOnB (B→A); the reported lateral friction
                # impulses act on A *against* lateralFrictionDir1/2 (checked: a pushed box on a table)
                f = n * np.array(cp[7]) - cp[10] * np.array(cp[11]) - cp[12] * np.array(cp[13])
                F += f
                P += n * np.array(cp[5])
                n_sum += n
                depths[i] = max(depths[i], -cp[8])
            normals[i] = n_sum
            forces[i] = F
            points[i] = P / n_sum if n_sum > 0 else None
        return normals, forces, points, depths

    def _table_contacts_of(self, body, link=-2):
        out = []
        kw = {} if link == -2 else {"linkIndexA": link}
        for cp in p.getContactPoints(body, self.table, physicsClientId=self.c, **kw):
            f = cp[9] * np.array(cp[7]) - cp[10] * np.array(cp[11]) - cp[12] * np.array(cp[13])
            out.append((np.array(cp[6]), f, cp[3]))  # point on the table, force on `body`, link
        return out

    def step(self) -> None:
        c = self.c
        # perturbation windows and one-shot user forces on the rod
        F_ext, P_ext = np.zeros(3), self.rod_tip_point()
        for pert in self.cfg.perturbations:
            if pert.start_s <= self.time_s < pert.start_s + pert.duration_s:
                F_ext = F_ext + np.asarray(pert.force_world_n, float)
        tau_ext = np.zeros(3)
        mom_ext = np.zeros(3)
        rod_pos, _ = self.rod_pose()
        if np.any(F_ext):
            p.applyExternalForce(self.rod, -1, list(F_ext), list(P_ext), p.WORLD_FRAME, physicsClientId=c)
            mom_ext += _cross(P_ext - rod_pos, F_ext)
        F_user = np.zeros(3)
        if self.user_force is not None:
            F_user, P_user = self.user_force
            p.applyExternalForce(self.rod, -1, list(F_user), list(P_user), p.WORLD_FRAME, physicsClientId=c)
            mom_ext += _cross(P_user - rod_pos, F_user)
            self.user_force = None
        if self.user_torque is not None:
            tau_ext = self.user_torque
            p.applyExternalTorque(self.rod, -1, list(tau_ext), p.WORLD_FRAME, physicsClientId=c)
            mom_ext += tau_ext
            self.user_torque = None
        # seed 003's viscous spinning damping about the grasp axis (grasp-internal: torque pair rod/palm)
        v_rod, w_rod = p.getBaseVelocity(self.rod, physicsClientId=c)
        w_rod = np.array(w_rod)
        if self.gripper.measured_grip() > 0.1:
            palm = p.getLinkState(self.robot, self.gripper.palm_link, computeLinkVelocity=1, physicsClientId=c)
            zg = self.T[:, 2]
            w_rel = float(np.dot(w_rod - np.array(palm[7]), zg))
            tv = -2.0 * self.cfg.tip.spin_viscosity_n_m_s * w_rel * zg
            p.applyExternalTorque(self.rod, -1, list(tv), p.WORLD_FRAME, physicsClientId=c)
            p.applyExternalTorque(self.robot, self.gripper.palm_link, list(-tv), p.WORLD_FRAME, physicsClientId=c)
        self.applied_force = F_ext + F_user

        # 1 kHz loops
        self.arm.control_step()
        self.gripper.control_step(self._last_tip_normals, self._last_tip_depths)

        self.rod_v_prev, self.rod_w_prev = np.array(v_rod), w_rod
        p.stepSimulation(physicsClientId=c)
        self.time_s += self.dt_s
        self._post_step(F_ext + F_user, mom_ext)

    def _post_step(self, F_ext, mom_ext) -> None:
        c, dt = self.c, self.dt_s
        self._update_task_frame()
        normals, tip_forces, tip_points, depths = self._tip_contacts()
        self._last_tip_normals = normals
        self._last_tip_depths = depths
        self.tip_force_world = tip_forces
        self.tip_points = tip_points
        self.table_contacts = self._table_contacts_of(self.rod)
        grip_table = self._table_contacts_of(self.robot)

        # rod Newton–Euler: the grasp's wrench on the rod
        rod_pos, rod_q = self.rod_pose()
        v, w = p.getBaseVelocity(self.rod, physicsClientId=c)
        v, w = np.array(v), np.array(w)
        R = _rot(rod_q)
        I_w = R @ np.diag(self.rod_inertia_diag) @ R.T
        F_tot = self.rod_mass * (v - self.rod_v_prev) / dt
        tau_tot = I_w @ ((w - self.rod_w_prev) / dt) + _cross(w, I_w @ w)
        F_tab = np.zeros(3)
        M_tab = np.zeros(3)
        for pt, f, _ in self.table_contacts:
            F_tab += f
            M_tab += _cross(pt - rod_pos, f)
        F_grasp = F_tot - self.rod_mass * self.gravity - F_tab - F_ext
        tau_grasp = tau_tot - M_tab - mom_ext  # about the rod's centre of mass
        # wrench on the gripper (everything beyond the sensor), about the sensor origin, world frame
        s_pos, s_quat = self.arm.link_pose(self.arm.ft_link)
        F = -F_grasp
        T = -tau_grasp + _cross(rod_pos - s_pos, F)
        F_contacts = F.copy()
        for pt, f, _ in grip_table:
            F_contacts = F_contacts + f
        self.arm.external_force = F_contacts  # drives the Cartesian compliance
        # weights and inertia of the links beyond the sensor
        states = p.getLinkStates(self.robot, self.beyond_links, computeLinkVelocity=1, physicsClientId=c)
        palm_v = np.array(p.getLinkState(self.robot, self.gripper.palm_link, computeLinkVelocity=1,
                                         physicsClientId=c)[6])
        a_palm = (palm_v - self.palm_v_prev) / dt if self.time_s > dt else np.zeros(3)
        self.palm_v_prev = palm_v
        for m, st in zip(self.beyond_mass, states):
            com = np.array(st[0])
            fw = m * (self.gravity - a_palm)
            F = F + fw
            T = T + _cross(com - s_pos, fw)
        for pt, f, _ in grip_table:
            F = F + f
            T = T + _cross(pt - s_pos, f)
        Rs = _rot(s_quat)
        self.true_wrench_sensor = (Rs.T @ F, Rs.T @ T)
        self.raw = self.ati.update(*self.true_wrench_sensor)
        # fingertips (100 Hz): force of the object on each dome, in the dome's frame
        for i, link in enumerate(self.gripper.tip_frames):
            _, q = self.arm.link_pose(link)
            self.opto[i].update(self.time_s, _rot(q).T @ (-tip_forces[i]))
        # dropped: no tip holds the rod for 50 ms
        self.no_grasp_steps = self.no_grasp_steps + 1 if np.all(normals < 0.05) else 0

    # --- outputs ------------------------------------------------------------------------------------------
    def wrist_wrench_raw(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.raw[0].copy(), self.raw[1].copy()

    def wrist_wrench_true(self) -> Tuple[np.ndarray, np.ndarray]:
        """Noise-, bias- and drift-free wrench in the sensor frame (for validation only)."""
        return self.true_wrench_sensor[0].copy(), self.true_wrench_sensor[1].copy()

    def wrist_sensor_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.arm.link_pose(self.arm.ft_link)

    def payload_wrench(self, include_rod: bool = True) -> Tuple[np.ndarray, np.ndarray]:
        """Static weight wrench of the gripper (and the rod at its current pose) in the sensor frame: what an
        ideal Kubus-style compensation subtracts. For tests; controllers estimate it from static poses."""
        s_pos, s_quat = self.wrist_sensor_pose()
        F, T = np.zeros(3), np.zeros(3)
        states = p.getLinkStates(self.robot, self.beyond_links, physicsClientId=self.c)
        items = [(m, np.array(st[0])) for m, st in zip(self.beyond_mass, states)]
        if include_rod:
            items.append((self.rod_mass, self.rod_pose()[0]))
        for m, com in items:
            F += m * self.gravity
            T += _cross(com - s_pos, m * self.gravity)
        Rs = _rot(s_quat)
        return Rs.T @ F, Rs.T @ T

    def fingertip_forces(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.opto[0].last.copy(), self.opto[1].last.copy()

    def fingertip_stamp_s(self) -> float:
        return self.opto[0].stamp

    def fingertip_poses(self):
        return [self.arm.link_pose(l) for l in self.gripper.tip_frames]

    def gripping_point_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.arm.tool_pose()

    def surface_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.surface_pos.copy(), self.surface_quat.copy()

    def task_frame(self) -> np.ndarray:
        """Columns x̂, ŷ, ẑ (world) of the current task frame."""
        return self.T.copy()

    def arm_joint_states(self):
        return self.arm.joint_states()

    def gripper_joint_states(self):
        return self.gripper.joint_states()

    def grip_force_measured(self) -> float:
        return self.gripper.measured_grip()

    def tracking_error_m(self) -> float:
        return self.arm.tracking_error_m()

    def ground_truth(self) -> GroundTruth:
        g, gq = self.arm.tool_pose()
        Fw = np.zeros(3)
        P = np.zeros(3)
        n_sum = 0.0
        for pt, f, _ in self.table_contacts:
            n = max(float(np.dot(f, self.T[:, 1])), 0.0)
            Fw += f
            P += n * pt
            n_sum += n
        in_contact = n_sum > 1e-4
        cp = P / n_sum if in_contact else self.rod_lowest_point()
        r = cp - g
        rx, ry = float(np.dot(r, self.T[:, 0])), float(np.dot(r, self.T[:, 1]))
        pos, u = self._rod_down_axis()
        ax = float(np.arctan2(np.dot(u, self.T[:, 0]), -np.dot(u, self.T[:, 1])))
        # rod relative to the gripper: angle about the grasp axis and slide along the axis
        Rg = _rot(gq)
        ug = Rg.T @ u  # rod axis in the tool frame (x approach, z = x × grasp)
        grasp_angle = float(np.arctan2(ug[2], ug[0]))
        slide = float(np.dot(pos - g, u))
        return GroundTruth(
            l_m=float(np.hypot(rx, ry)), theta_rad=float(np.arctan2(rx, -ry)), axis_theta_rad=ax,
            in_contact=bool(in_contact), contact_force=self.T.T @ Fw,
            object_dropped=bool(self.no_grasp_steps > 50 or np.linalg.norm(pos - g) > self.rod_length),
            contact_point_world=cp, contact_force_world=Fw, r_task=np.array([rx, ry]),
            grasp_angle_rad=grasp_angle, grasp_slide_m=slide)

    def save_camera_png(self, path: str, width: int = 640, height: int = 480) -> None:
        """A headless frame (TinyRenderer) looking at the grasp from the side of the task plane."""
        g, _ = self.arm.tool_pose()
        target = g - 0.06 * self.T[:, 1]
        eye = target - 0.55 * self.T[:, 2] + 0.1 * self.T[:, 1]
        view = p.computeViewMatrix(list(eye), list(target), list(self.T[:, 1]), physicsClientId=self.c)
        proj = p.computeProjectionMatrixFOV(50, width / height, 0.05, 5.0, physicsClientId=self.c)
        img = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=self.c)
        rgb = np.reshape(np.array(img[2], dtype=np.uint8), (height, width, 4))[:, :, :3]
        _write_png(path, rgb)

    def close(self) -> None:
        if self.c is not None and p.isConnected(self.c):
            p.disconnect(self.c)
        self.c = None

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.close()


def _write_png(path: str, rgb: np.ndarray) -> None:
    import struct
    import zlib
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as fh:
        fh.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                 + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
