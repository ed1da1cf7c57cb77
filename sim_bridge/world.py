"""The PyBullet world of the prehensile-pushing experiments, advanced in 1 ms steps.

:class:`SimWorld` builds the scene and steps it; the rooms around it:

- ``scene.py``: the set-up's steps (physics client, robot, start pose, settling the grasp);
- ``outputs.py``: :class:`WorldOutputs`, SimWorld's base, its read-only accessors (poses,
  the last step's results, the sensors' outputs, ground truth, camera frames);
- ``arm.py``, ``gripper.py``: the PR2-like left arm (compliant Cartesian control) and the
  parallel gripper with soft fingertips (seed 003);
- ``rod.py``: the rod (capsule, or square bar with a sphere tip), its placement in the grasp;
- ``task_frame.py``: the task frame (METHOD.md), built from the gripper each step;
- ``sensors.py``: the wrist wrench and link-inertia model, the ATI Mini45 and Optoforce models;
- ``truth.py``: the ground truth (l, θ) from the actual contact;
- ``table.py``: the table and the true surface, the published surface's calibration error;
- ``contacts.py``: the fingertip and table contact sums of a step; ``slip_friction.py``: the
  tips' friction mode while the rod slips on them; ``tip_patch.py``: the soft
  tips' contact patch on a round rod (a force pair rod/finger); ``camera.py``: PNG frames;
- ``floats.py``: the plain-float helpers of the hot path; ``config.py``: every parameter.

Scene (world frame, REP 103, SI units, quaternions xyzw): the arm's base on the floor at the
origin; a fixed box table whose top is the surface (+z the normal, task ŷ) with μ_s, a soft
contact (``TableConfig``) and frictionAnchor, so the rod's tip sticks on it; the rod held by
the tips. Gravity on, physics at 1 kHz with ``solver_iterations`` PGS iterations (config.py).

Each step: perturbation windows and one-shot user forces on the rod (at its lower tip, world
frame, as the manual push of thesis 5.4.1), seed 003's viscous spin torque as a rod/palm pair
about the grasp axis, the arm's and gripper's 1 kHz loops, stepSimulation, then one query per
kind (link states, contacts, joint states) serves the task frame, the wrench, the fingertips
and the outputs. The set-up welds the rod at the requested (l, θ) while the grip builds up,
releases it and lets it settle (scene.py); only then does the clock start (``time_s`` = 0).
"""
from typing import List, Tuple

import numpy as np
import pybullet as p

from .arm import Arm
from .config import WorldConfig
from .contacts import table_contacts, tip_contacts
from .gripper import Gripper
from .outputs import WorldOutputs
from .rod import Rod
from .slip_friction import SlipFriction
from .scene import URDF_PATH  # noqa: F401 (re-exported)
from .scene import connect, hand_links, load_robot, settle_grasp, start_pose
from .tip_patch import patch_corrections
from .floats import mat as _mat, mul_t as _mulT, rot as _rot
from .sensors import AtiMini45, Optoforce, WristWrench, mount_error
from .table import build_table, surface_calibration_error  # noqa: F401 (re-exported)
from .task_frame import gripper_quaternion, task_axes, task_frame_rows  # noqa: F401 (re-exported)


class SimWorld(WorldOutputs):
    def __init__(self, config: WorldConfig, gui: bool = False):
        self.cfg = config
        self.dt_s = float(config.dt_s)
        self.time_s = 0.0
        self.rng = np.random.default_rng(config.seed)
        self.c = c = connect(config, gui)  # scene.py
        self.gravity = np.array([0.0, 0.0, -config.gravity_m_s2])
        self.material = config.material_preset()

        # --- table: the true surface (table.py) ---------------------------------------------
        self.table, self.surface_pos, self.surface_quat = build_table(c, config.table)
        self.surface_calibration_error = surface_calibration_error(config)

        # --- arm + gripper -----------------------------------------------------------------------
        self.robot = load_robot(c)
        self.arm = Arm(c, self.robot, config.arm, self.dt_s)
        self.gripper = Gripper(c, self.robot, config.gripper, config.tip, self.material, self.dt_s)
        # the tips' friction mode: pyramid while the rod slips on them (slip_friction.py); from
        # the clock's start on: the set-up settles the grasp with the cone throughout
        self.slip_friction = None
        # links beyond the F/T sensor; one batched getLinkStates per step serves every pose the
        # world needs (see _post_step)
        (self.beyond_links, self.beyond_mass, self._i_tool, self._i_ft, self._i_palm,
         self._i_tipf, self._tip_of_link, self._finger_dof) = hand_links(c, self.robot, self.arm,
                                                                         self.gripper)
        # link states of the last step (beyond_links order) and the arm reset they belong to
        self._ls = None
        self._ls_reset = -1
        self._g = (0.0, 0.0, -float(config.gravity_m_s2))
        self._n_surf = tuple(float(v) for v in _rot(self.surface_quat)[:, 2])
        self._cos_normal_tol = float(np.cos(config.tip.normal_refresh_tol_rad))
        self._stale = [False, False]
        # the tips' patch correction of the last step: [(point, force on the rod)] (tip_patch.py)
        self._patch = []

        # --- initial pose ------------------------------------------------------------------------
        rc = config.rod
        self.rod_radius, self.rod_length = rc.radius_m, rc.length_m
        self.rod_mass = config.rod_mass_kg()
        g0, self.home_quat = start_pose(config, self.surface_pos, self.surface_quat)
        self.ik_residual = self.arm.reset_to_pose(g0, self.home_quat)
        grasp_axis = tuple(float(v) for v in _rot(self.arm.tool_pose()[1])[:, 1])
        # the rod starts at (l, θ) in the gripper's own task frame: the true surface's, or the
        # nominal untilted table's where the surface is unknown (scene.start_pose)
        self._T_rows = task_frame_rows(grasp_axis, self._n_surf if config.table.known
                                       else (0.0, 0.0, 1.0))
        self._T_np = None
        rod_frame = self.T
        self._update_task_frame(grasp_axis)
        g_pos, _ = self.arm.tool_pose()

        # --- rod ---------------------------------------------------------------------------------
        rgba = [0.8, 0.6, 0.3, 1] if config.material == "wood" else [0.2, 0.5, 0.9, 1]
        self.rod_model = Rod(c, rc, self.rod_mass, config.material_preset().density_kg_m3, rgba,
                             g_pos, config.initial_l_m, config.initial_theta_rad, rod_frame)
        self.rod, self.rod_section = self.rod_model.body, rc.section
        self._rod_com_z = self.rod_model.com_z
        self.rod_inertia_diag = self.rod_model.inertia_diag
        self.rod_model.touch_only(self.robot, self.gripper.finger_links)  # and the table

        # --- sensors -----------------------------------------------------------------------------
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
        self.wrench = WristWrench(self.beyond_mass, self._g, config.ati.inertia_filter_hz,
                                  self.dt_s)
        self.wrench.mount = mount_error(config.ati.mount_error_rad, config.ati.mount_error_m,
                                        np.random.default_rng([config.seed, 1]))
        self._last_tip_normals, self._last_tip_depths = (0.0, 0.0), (0.0, 0.0)
        self._rod_state = None  # (pos, quat) after the last step
        self.rod_inertia = tuple(float(v) for v in self.rod_inertia_diag)

        # --- settle the grasp (scene.py); the clock starts after it ------------------------------
        settle_grasp(self, self.rod_model.start_pos, self.rod_model.start_quat, g_pos)
        self.slip_friction = SlipFriction(c, config.tip)

    # --- geometry --------------------------------------------------------------------------------
    def _update_task_frame(self, grasp_axis) -> None:
        """Set the task frame for the tool's grasp axis (world).

        ẑ is the grasp axis's projection on the surface.
        """
        self._T_rows, self._T_np = task_frame_rows(grasp_axis, self._n_surf), None

    # --- commands --------------------------------------------------------------------------------
    def command_pose(self, position_m: np.ndarray, quaternion_xyzw: np.ndarray) -> None:
        self.arm.command(position_m, quaternion_xyzw)

    def command_grip_force(self, force_n: float) -> None:
        self.gripper.command_force(force_n)

    def set_gripper_orientation(self, gripper_vs_normal_rad: float,
                                grasp_yaw_rad: float = None) -> np.ndarray:
        """Keep the commanded position, turn the gripper to ``gripper_vs_normal_rad`` (Table 5.1).

        Returns the quat.
        """
        yaw = self.cfg.grasp_yaw_rad if grasp_yaw_rad is None else grasp_yaw_rad
        q = gripper_quaternion(self.surface_quat, gripper_vs_normal_rad, yaw)
        pos = self.arm.cmd_pos if self.arm.cmd_pos is not None else self.arm.tool_pose()[0]
        self.command_pose(pos, q)
        return q

    def apply_external_force(self, force_world, point_world=None, torque_world=None) -> None:
        """Apply an extra force (and torque) on the rod for the next step only (tests, tools)."""
        self.user_force = (np.asarray(force_world, float),
                           np.asarray(point_world if point_world is not None
                                      else self.rod_pose()[0], float))
        self.user_torque = None if torque_world is None else np.asarray(torque_world, float)

    # --- stepping --------------------------------------------------------------------------------
    # The hot path (step, _post_step) works on plain floats and tuples: numpy costs microseconds
    # per call on 3-vectors, more than the arithmetic. Each step it makes one call per kind of
    # query (rod pose and velocity, all link states beyond the sensor, contact lists, joint states)
    # and reuses the results.
    def _tip_contacts(self, cps):
        """Return the tips' contact sums (contacts.py) from the step's robot–rod contacts."""
        return tip_contacts(cps, self._rod_state, self._ls, self._i_tipf, self._tip_of_link,
                            self.rod_model, self._cos_normal_tol)

    def _table_contacts_of(self, body, link=-2):
        return table_contacts(self.c, body, self.table, link)

    def _cached_links(self):
        """Return the link states (beyond_links order) of the current state.

        From the last step if still valid.
        """
        if self._ls is None or self._ls_reset != self.arm.reset_count:
            self._ls = p.getLinkStates(self.robot, self.beyond_links, computeLinkVelocity=1,
                                       computeForwardKinematics=1, physicsClientId=self.c)
            self._ls_reset = self.arm.reset_count
        return self._ls

    def step(self) -> None:
        c = self.c
        # perturbation windows and one-shot user forces on the rod; kept with their points of
        # application (and pure torques) for the wrist wrench (_post_step)
        fx = fy = fz = 0.0
        t = self.time_s
        for pert in self.cfg.perturbations:
            if pert.start_s <= t < pert.start_s + pert.duration_s:
                fx, fy, fz = (fx + pert.force_world_n[0], fy + pert.force_world_n[1],
                              fz + pert.force_world_n[2])
        ext = []  # (point, force) on the rod, world frame
        tau_ext = (0.0, 0.0, 0.0)
        if self._rod_state is None:
            self._rod_state = p.getBasePositionAndOrientation(self.rod, physicsClientId=c)
        if fx or fy or fz:
            P_ext = tuple(float(v) for v in self.rod_tip_point())
            p.applyExternalForce(self.rod, -1, [fx, fy, fz], list(P_ext), p.WORLD_FRAME,
                                 physicsClientId=c)
            ext.append((P_ext, (fx, fy, fz)))
        F_tot = (fx, fy, fz)
        if self.user_force is not None:
            F_user, P_user = self.user_force
            p.applyExternalForce(self.rod, -1, list(F_user), list(P_user), p.WORLD_FRAME,
                                 physicsClientId=c)
            ext.append((tuple(float(v) for v in P_user), tuple(float(v) for v in F_user)))
            F_tot = (fx + float(F_user[0]), fy + float(F_user[1]), fz + float(F_user[2]))
            self.user_force = None
        if self.user_torque is not None:
            tau_ext = tuple(float(v) for v in self.user_torque)
            p.applyExternalTorque(self.rod, -1, list(tau_ext), p.WORLD_FRAME, physicsClientId=c)
            self.user_torque = None
        # seed 003's viscous spinning damping about the grasp axis (grasp-internal: torque pair
        # rod/palm)
        v_rod, w_rod = p.getBaseVelocity(self.rod, physicsClientId=c)
        if self.gripper.measured_grip() > 0.1:
            ls = self._cached_links()
            wp = ls[self._i_palm][7]
            Rg = _mat(ls[self._i_tool][5])
            zg = (Rg[0][1], Rg[1][1], Rg[2][1])  # the grasp axis (tool y)
            w_rel = ((w_rod[0] - wp[0]) * zg[0] + (w_rod[1] - wp[1]) * zg[1]
                     + (w_rod[2] - wp[2]) * zg[2])
            k = -2.0 * self.cfg.tip.spin_viscosity_n_m_s * w_rel
            tv = [k * zg[0], k * zg[1], k * zg[2]]
            p.applyExternalTorque(self.rod, -1, tv, p.WORLD_FRAME, physicsClientId=c)
            p.applyExternalTorque(self.robot, self.gripper.palm_link, [-tv[0], -tv[1], -tv[2]],
                                  p.WORLD_FRAME, physicsClientId=c)
        self._applied_force = F_tot
        # the soft tips' patch on a round rod (tip_patch.py): a force pair rod/finger, internal
        # to the grasp like the spin damping, so not in ``ext``
        for (pt, f), link in zip(self._patch, self.gripper.finger_links):
            if f is not None:
                p.applyExternalForce(self.rod, -1, list(f), list(pt), p.WORLD_FRAME,
                                     physicsClientId=c)
                p.applyExternalForce(self.robot, link, [-f[0], -f[1], -f[2]], list(pt),
                                     p.WORLD_FRAME, physicsClientId=c)

        # 1 kHz loops (one joint-state query serves both)
        st = p.getJointStates(self.robot, self.arm.dofs, physicsClientId=c)
        self.arm.control_step([s_[0] for s_ in st])
        fd = self._finger_dof
        self.gripper.control_step(self._last_tip_normals, self._last_tip_depths, self._stale,
                                  (st[fd[0]], st[fd[1]]),
                                  (self.opto[0].last[2], self.opto[1].last[2]))

        p.stepSimulation(physicsClientId=c)
        self.time_s += self.dt_s
        self._post_step(ext, tau_ext)

    def _post_step(self, ext, tau_ext) -> None:
        c = self.c
        rod_pos, rod_q = self._rod_state = p.getBasePositionAndOrientation(self.rod,
                                                                           physicsClientId=c)
        ls = self._ls = p.getLinkStates(self.robot, self.beyond_links, computeLinkVelocity=1,
                                        computeForwardKinematics=1, physicsClientId=c)
        self._ls_reset = self.arm.reset_count
        # task frame from the gripper: ẑ = grasp axis projected on the surface plane
        Rg = _mat(ls[self._i_tool][5])
        self._update_task_frame((Rg[0][1], Rg[1][1], Rg[2][1]))

        # one contact query serves the tips' sums and the friction mode
        cps = p.getContactPoints(self.robot, self.rod, physicsClientId=c)
        normals, tip_forces, tip_points, depths, stale, nvecs, offsets = self._tip_contacts(cps)
        rod_velocity = p.getBaseVelocity(self.rod, physicsClientId=c)
        if self.slip_friction is not None:
            self.slip_friction.update(cps, self._rod_state, rod_velocity, ls, self._i_tipf,
                                      self._tip_of_link)
        self._patch = []
        # not while the grasp is being formed (anchors off, rod welded): with it on then, the
        # settled grasp crept 0.13 mm/s at 5 N afterwards (measured; 0 without)
        if self.rod_section == "round" and self.cfg.tip.flat_patch and self.gripper.anchors:
            # the patch's reaction is taken off the tips' forces too (Optoforce)
            self._patch = patch_corrections(normals, nvecs, offsets, tip_points, tip_forces,
                                            (Rg[0][1], Rg[1][1], Rg[2][1]), rod_q, self.cfg.tip,
                                            self.rod_radius)
        self._last_tip_normals, self._last_tip_depths, self._stale = normals, depths, stale
        self._tip_force_world = tip_forces
        self.tip_points = tip_points
        rod_table = self._table_contacts_of(self.rod)
        grip_table = self._table_contacts_of(self.robot)
        self.table_contacts = [(np.array(pt), np.array(f), lk) for pt, f, lk in rod_table]

        # wrist wrench (sensors.py): the quasi-static rod's loads drive the Cartesian compliance,
        # the links' weights and inertia are added for the sensor
        s_pos, s_quat = ls[self._i_ft][4], ls[self._i_ft][5]
        F, Tq = self.wrench.rod_load(s_pos, rod_pos, rod_q, self.rod_mass, self._rod_com_z,
                                     rod_table, ext, grip_table, tau_ext)
        self.arm.external_force = (F[0], F[1], F[2])
        self.wrench.add_links(F, Tq, s_pos, ls, self.arm.reset_count)
        if self.cfg.ati.rod_inertia:
            v_rod, w_rod = rod_velocity
            self.wrench.add_rod_inertia(F, Tq, s_pos, rod_pos, rod_q, self._rod_com_z, v_rod,
                                        w_rod, self.rod_inertia, self.rod_mass,
                                        self.arm.reset_count)
        f_s, t_s = self.wrench.in_sensor_frame(F, Tq, s_quat, mounted=True)
        self._true_wrench = (f_s, t_s)
        self.raw = self.ati.update_floats(f_s, t_s)
        # fingertips (100 Hz): force of the object on each dome, in the dome's frame
        for i, k in enumerate(self._i_tipf):
            o = self.opto[i]
            if self.time_s + 1e-9 >= o.next_t:
                tf = tip_forces[i]
                o.update(self.time_s, _mulT(_mat(ls[k][5]), (-tf[0], -tf[1], -tf[2])))
        # dropped: no tip holds the rod for 50 ms
        self.no_grasp_steps = (self.no_grasp_steps + 1
                               if (normals[0] < 0.05 and normals[1] < 0.05) else 0)

    def close(self) -> None:
        if self.c is not None and p.isConnected(self.c):
            p.disconnect(self.c)
        self.c = None

    def __enter__(self):
        return self

    def __exit__(self, *a):
        self.close()
