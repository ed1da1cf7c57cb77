"""The rod: its construction in PyBullet, its placement in the grasp and its geometry.

Two sections (``RodConfig.section``, config.py):

- "round" (the default, every scenario's): a capsule. The rounded tip means the contact point
  and the rod axis differ only by the tip's radius, not by a corner (MEASURED.md). Pinched
  between two rigid spherical tips it would squeeze out sideways while it slides in the grasp;
  the tips' contact model keeps it in (the soft tips' flat patch, tip_patch.py; measured in
  test_sliding.py: 0.2 mm of sideways drift over the whole S slide at 1 N, 4.8 mm and a drop
  without it).
- "square" (a scenario choice): a 2r × 2r bar where the tips hold it, flat faces towards them,
  with a sphere of radius r as a fixed link at its lower end (the table contact). A sphere tip
  on a flat face is neutral sideways without any patch model. The sphere is a link of its own,
  not an offset child of a compound shape: as a compound child the anchored table contact
  stick–slipped (f_x ±μ_s·f_y every few steps at θ = −20°, measured).

The rod's own lateral friction is 1 and its spinning/rolling friction 0: the table carries μ_s
and the tips μ_g and the torsional coefficient, so each pair gets the coefficient meant for it
(Bullet multiplies lateral coefficients per contact). A link's friction is set in its own
changeDynamics call: sent together with the damping arguments it was silently ignored (the tip
kept Bullet's 0.5, so the table pair got μ_s/2).
"""
from typing import Tuple

import numpy as np
import pybullet as p

from prehensile_push.core import contact_vector_from_state

from .floats import cross, mul, mul_t, quat_from_matrix, rot


class Rod:
    """A rod of ``RodConfig`` placed at (l, θ) from the gripping point ``g`` in task frame ``T``.

    ``body`` is its PyBullet body; ``com_z`` its centre of mass on the axis (rod frame z, from
    the geometric centre); ``tip_link`` the square section's sphere link (None: round).
    """

    def __init__(self, c, rc, mass_kg: float, density_kg_m3: float, rgba, g, l_m: float,
                 theta_rad: float, T: np.ndarray) -> None:
        self.c = c
        self.radius, self.length, self.section = rc.radius_m, rc.length_m, rc.section
        self.mass = mass_kg
        self.tip_link = None
        self.com_z = 0.0
        if rc.section == "square":
            # the bar is the base, centred: from the lower sphere's centre to r short of the top
            # end; its faces ±x, ±y (rod frame) face the tips: placement() puts the rod's y on
            # the grasp axis
            r, L = rc.radius_m, rc.length_m
            self.bar_half = (r, r, L / 2.0 - r)
            self.bar_centre_z = 0.0
            m_tip = min(self.mass * 0.5, density_kg_m3 * 2.0 / 3.0 * np.pi * r ** 3)
            m_bar = self.mass - m_tip
            self.com_z = -m_tip * (L / 2 - r) / self.mass
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(self.bar_half),
                                         physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_BOX, halfExtents=list(self.bar_half), rgbaColor=rgba,
                                      physicsClientId=c)
            col_tip = p.createCollisionShape(p.GEOM_SPHERE, radius=r, physicsClientId=c)
            vis_tip = p.createVisualShape(p.GEOM_SPHERE, radius=r, rgbaColor=rgba,
                                          physicsClientId=c)
            self.start_pos, self.start_quat = self.placement(g, l_m, theta_rad, T)
            self.body = p.createMultiBody(
                m_bar, col, vis, list(self.start_pos), list(self.start_quat),
                linkMasses=[m_tip], linkCollisionShapeIndices=[col_tip],
                linkVisualShapeIndices=[vis_tip], linkPositions=[[0, 0, -(L / 2 - r)]],
                linkOrientations=[[0, 0, 0, 1]], linkInertialFramePositions=[[0, 0, 0]],
                linkInertialFrameOrientations=[[0, 0, 0, 1]], linkParentIndices=[0],
                linkJointTypes=[p.JOINT_FIXED], linkJointAxis=[[0, 0, 1]], physicsClientId=c)
            self.tip_link = 0
        elif rc.section == "round":
            seg = rc.length_m - 2 * rc.radius_m
            col = p.createCollisionShape(p.GEOM_CAPSULE, radius=rc.radius_m, height=seg,
                                         physicsClientId=c)
            vis = p.createVisualShape(p.GEOM_CAPSULE, radius=rc.radius_m, length=seg,
                                      rgbaColor=rgba, physicsClientId=c)
            self.start_pos, self.start_quat = self.placement(g, l_m, theta_rad, T)
            self.body = p.createMultiBody(self.mass, col, vis, list(self.start_pos),
                                          list(self.start_quat), physicsClientId=c)
        else:
            raise ValueError(f"RodConfig.section must be 'square' or 'round', not {rc.section!r}")
        self.parts = [-1] if self.tip_link is None else [-1, self.tip_link]
        p.changeDynamics(self.body, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        for part in self.parts:  # (a link's friction is ignored when sent with the damping)
            p.changeDynamics(self.body, part, lateralFriction=1.0, spinningFriction=0.0,
                             rollingFriction=0.0, physicsClientId=c)
        self.inertia_diag = np.array(p.getDynamicsInfo(self.body, -1, physicsClientId=c)[2])

    def touch_only(self, robot: int, links) -> None:
        """Let only ``links`` of ``robot`` (the fingertips) collide with the rod."""
        for j in range(-1, p.getNumJoints(robot, physicsClientId=self.c)):
            if j not in links:
                for part in self.parts:
                    p.setCollisionFilterPair(robot, self.body, j, part, 0, physicsClientId=self.c)

    def placement(self, g, l_m: float, theta_rad: float, T: np.ndarray):
        """Rod centre and orientation with the lowest point at r = l(sinθ, −cosθ) from g.

        The axis passes through g (lower cap centre = lowest point + radius·ŷ).
        """
        xh, yh = T[:, 0], T[:, 1]
        r_x, r_y = contact_vector_from_state(l_m, theta_rad)
        r = r_x * xh + r_y * yh
        a = r + self.radius * yh
        d = np.linalg.norm(a)
        u = a / d
        centre = g + u * (d - (self.length / 2 - self.radius))
        if self.section == "square":
            # rod frame: z along the axis (upwards, away from the tip: the sphere link sits at
            # −z), y on the grasp axis (the bar shows its flat faces to the fingertips), x = y × z
            zl = -u
            yl = T[:, 2] - np.dot(T[:, 2], zl) * zl
            yl /= np.linalg.norm(yl)
            return centre, quat_from_matrix(np.column_stack([cross(yl, zl), yl, zl]))
        z = np.array([0.0, 0.0, 1.0])
        axis = cross(z, u)
        s = np.linalg.norm(axis)
        if s < 1e-9:
            quat = np.array([0, 0, 0, 1.0]) if u[2] > 0 else np.array([1.0, 0, 0, 0])
        else:
            ang = np.arctan2(s, np.dot(z, u))
            quat = np.concatenate([axis / s * np.sin(ang / 2), [np.cos(ang / 2)]])
        return centre, quat

    # --- geometry of the current pose -------------------------------------------------------
    def pose(self) -> Tuple[np.ndarray, np.ndarray]:
        pos, q = p.getBasePositionAndOrientation(self.body, physicsClientId=self.c)
        return np.array(pos), np.array(q)

    def down_axis(self, normal: np.ndarray):
        """Centre and the axis's unit vector pointing down (against the surface ``normal``)."""
        pos, q = self.pose()
        u = rot(q)[:, 2]
        if np.dot(u, normal) > 0:
            u = -u
        return pos, u

    def lowest_point(self, normal: np.ndarray) -> np.ndarray:
        """Return the point that will touch: the lower cap centre less the radius along ŷ."""
        pos, u = self.down_axis(normal)
        return pos + u * (self.length / 2 - self.radius) - self.radius * normal

    def tip_point(self, normal: np.ndarray) -> np.ndarray:
        """Return the end of the axis at the lower tip."""
        pos, u = self.down_axis(normal)
        return pos + u * (self.length / 2)

    def core_offset(self, d, R):
        """Return the offset of the point at ``d`` from the centre, from the core's nearest point.

        World frame, floats. The core is the bar's box (square) or the axis segment between the
        caps (round); ``R`` is the rod's rotation as rows (floats.mat). The offset's direction is
        the actual contact normal of a sphere centred at the point.
        """
        if self.section == "square":  # nearest point of the bar, in the rod frame
            hx, hy, hz = self.bar_half
            dl = mul_t(R, d)
            dz = dl[2] - self.bar_centre_z
            el = (dl[0] - min(max(dl[0], -hx), hx), dl[1] - min(max(dl[1], -hy), hy),
                  dz - min(max(dz, -hz), hz))
            return mul(R, el)
        u = (R[0][2], R[1][2], R[2][2])
        seg = self.length / 2 - self.radius
        t = min(max(d[0] * u[0] + d[1] * u[1] + d[2] * u[2], -seg), seg)
        return (d[0] - u[0] * t, d[1] - u[1] * t, d[2] - u[2] * t)
