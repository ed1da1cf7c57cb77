"""The tips' friction while the rod slips along them: Bullet's pyramid instead of its cone.

Coulomb friction on a slipping contact acts against the slip's direction (maximal dissipation).
Bullet's cone friction (``enableConeFriction``, its default) does not: its solver finds the two
friction rows' impulses first and then scales them back onto the cone, so a slipping contact's
force points along the impulse that would have stopped the slip, which weighs each direction by
its effective mass. Along the rod the arm drives the slip (a heavy, position-servoed body); across
it only the light rod moves. The scaled force therefore lies almost along the rod and the rod
drifts sideways unresisted. Measured in S (s_to_10cm, trial 0: θ₀ = 4.8°, 1.2 N): the rod
slipped 20 mm/s along itself and 2.9 mm/s across, Coulomb's 12 % share, but Bullet's friction
across was 0.004 N against 0.8 N along, 0.5 % where Coulomb needs 12 %. The rod turned about its
stuck tip, slid off the tips' patch and squeezed out (tip_patch.py): 9 of 12 S trials dropped.
Bullet's maintainer on the same symptom: "cone friction adds sliding in this case, it shouldn't"
(bulletphysics/bullet3#1473).

The pyramid (``enableConeFriction=0``) clamps each friction row on its own, so the sideways
impulse is not scaled away: the rod slides and is held, its tip stuck on the table
(test_sliding.py). It is not Coulomb either. A row's limit is μ·N along each of its two
directions, so along a diagonal the contact holds up to √2·μ·N. The rows are Bullet's fixed
directions about the contact normal (the grasp axis); with the grasp axis horizontal they are
world-horizontal and vertical, and a rod within the friction cone of the upright (|θ| < 13°)
slips at most 13° off them: up to 1.2× μ·N along its axis at 13°, 1.08× at 5°. And the
horizontal row holds the rod's sideways slip, so a leaning rod slides vertically on the tips
rather than along its own axis: its axis moves off the tips' centre by sin θ of the slide
(measured 5 mm over 6 cm at −5°, in S with the gripper moving along the rod too), and the
sideways capacity holds it there, where Coulomb friction would have kept it on the centre. The
outcome (the rod slides, is held) is Coulomb's; the rod's offset in the grasp is not.

The pyramid's second error is worse and decides when it may be used: Bullet's spinning friction
(the grasp's torsion about the grasp axis) all but vanishes with it — measured break-away torque
0.9 mN·m at 10 N and 2.8 mN·m at 40 N against the cone's 21.9 and 123.8 (the soft-finger model:
22.3 and 126.1). A grasp whose torsion is engaged must keep the cone: with the pyramid on any
slip, a 20° wrist turn left the 120 N grasp's rod behind by 20° (test_wrist_turn.py). Hence the
pyramid only while a tip contact slips faster than ``slip_on_m_s`` (back below ``slip_off_m_s``:
hysteresis) *and* the rod turns on the tips slower than ``slip_max_turn_rad_s``; a faster turn
means the torsion is carrying load, and the cone is back at once. In a slide the torsion that is
lost is small: at S's 1–2 N grip τ_max is 2–5 mN·m, and the rod's turn the geometry forces
(θ = asin(r_x / l)) costs the tip on the table τ/l ≈ 0.02 N sideways.

Tried and measured worse (S, the same 12 trials): switching only after 50 ms of slide and back
only after 0.3 s stuck, or only when both tips slip: the cone then ran through the stick-slip
where the grasp brakes the slide, the rod drifted off the tips' patch there, and the grip's rise
at the goal squeezed it out (4–6 of 12 dropped, against 0 of 12).

The switch is the physics engine's (global: the table contact gets the pyramid too while the
tips slide; in S its tip sticks). It reads only the contact's kinematics, never which primitive
runs.
"""
import pybullet as p

from .config import FingertipConfig


class SlipFriction:
    """Switch Bullet to pyramid friction while the rod slips along the fingertips."""

    def __init__(self, client: int, tip_cfg: FingertipConfig) -> None:
        self.c = client
        self.enabled = bool(tip_cfg.pyramid_friction_while_slipping)
        self.on_m_s = float(tip_cfg.slip_on_m_s)
        self.off_m_s = float(tip_cfg.slip_off_m_s)
        self.max_turn_rad_s = float(tip_cfg.slip_max_turn_rad_s)
        self.pyramid = False
        self.slip_m_s = 0.0  # the last step's fastest tangential slip of a tip contact
        self.turn_rad_s = 0.0  # the last step's fastest turn of the rod relative to a tip

    def update(self, cps, rod_state, rod_velocity, link_states, tip_frame_indices,
               tip_of_link: dict) -> None:
        """Measure the tips' slip after a step; set the friction mode for the next one.

        ``cps``: the step's robot–rod contact points (getContactPoints); ``rod_state``:
        (position, quaternion) of the rod's centre of mass; ``rod_velocity``: (linear, angular)
        of it; ``link_states``: the batched link states (with velocities) the world already has,
        ``tip_frame_indices`` into them per tip, ``tip_of_link``: finger link → tip.
        """
        if not self.enabled:
            return
        (px, py, pz), _ = rod_state
        (vx, vy, vz), (wx, wy, wz) = rod_velocity
        slip, turn = 0.0, 0.0
        for cp in cps:
            i = tip_of_link.get(cp[3])
            if i is None or cp[9] <= 0.0:
                continue
            ls = link_states[tip_frame_indices[i]]
            (ax, ay, az), (lvx, lvy, lvz), (lwx, lwy, lwz) = ls[0], ls[6], ls[7]
            qx, qy, qz = cp[6]  # the contact point on the rod
            # the rod's material velocity there minus the tip's (rigid-body velocities)
            rx, ry, rz = qx - px, qy - py, qz - pz
            tx, ty, tz = qx - ax, qy - ay, qz - az
            dx = (vx + wy * rz - wz * ry) - (lvx + lwy * tz - lwz * ty)
            dy = (vy + wz * rx - wx * rz) - (lvy + lwz * tx - lwx * tz)
            dz = (vz + wx * ry - wy * rx) - (lvz + lwx * ty - lwy * tx)
            nx, ny, nz = cp[7]
            dn = dx * nx + dy * ny + dz * nz
            sx, sy, sz = dx - dn * nx, dy - dn * ny, dz - dn * nz
            speed = (sx * sx + sy * sy + sz * sz) ** 0.5
            slip = max(slip, speed)
            ox, oy, oz = wx - lwx, wy - lwy, wz - lwz
            turn = max(turn, (ox * ox + oy * oy + oz * oz) ** 0.5)
        self.slip_m_s, self.turn_rad_s = slip, turn
        if turn > self.max_turn_rad_s:  # the torsion is engaged: the cone
            want = False
        elif slip > self.on_m_s:
            want = True
        elif slip < self.off_m_s:
            want = False
        else:  # between the two: as it was (hysteresis)
            want = self.pyramid
        if want != self.pyramid:
            p.setPhysicsEngineParameter(enableConeFriction=0 if want else 1,
                                        physicsClientId=self.c)
            self.pyramid = want
