"""Sliding S at the physics level (noiseless, no nodes).

The rod pushed along its axis against the table with the gripper at 45° (Table 5.1) and a light
grip slides in the grasp, its tip stuck on the table, without tilting or dropping — the round rod
(every scenario's) and the square one (a scenario choice).

The failure this guards against (s_to_10cm / s_to_6cm before the fix): with the grip at
N_min = 1 N the round rod slid from 15.6 to 11.3 cm, then its axis tilted (−6°) and the world
reported object_dropped. Cause: a *round* rod pinched between two rigid spherical tips squeezes out
sideways while it slides (tip_patch.py): each tip pushes along the line of centres, so a sideways
offset δ gives N·δ/(R_tip + r) outwards per tip, and during the axial slip Coulomb friction
opposes a sideways motion only with the slip's sideways share — the offset grows by e every few
millimetres of slide, independent of N and of the speed. The fix is in the contact model, not the
rod: the soft tips' contact patch pushes along the dome's axis while the rod lies on it
(FingertipConfig.flat_patch, tip_patch.py). Without it (flat_patch False) the mechanism is still
measured here.
"""
import math

import numpy as np
import pytest

from sim_bridge.config import RodConfig, WorldConfig
from sim_bridge.world import SimWorld

F_D = 4.0  # N, Table 5.1 (S)
Y_DOT = -0.04  # m/s


def _world(section: str, flat_patch: bool = True, theta_rad: float = 0.0,
           pyramid_while_slipping: bool = True) -> SimWorld:
    cfg = WorldConfig(rod=RodConfig(length_m=0.30, section=section), initial_l_m=0.156,
                      initial_theta_rad=theta_rad, gripper_vs_normal_rad=math.radians(45.0),
                      initial_grip_n=50.0).noiseless()
    cfg.tip.flat_patch = flat_patch
    cfg.tip.pyramid_friction_while_slipping = pyramid_while_slipping
    return SimWorld(cfg)


def _sideways_offset(w: SimWorld) -> float:
    """Return the rod axis's offset from the gripping point across the axis, in the task plane.

    The squeeze-out direction: ẑ × (rod axis); m, signed.
    """
    T = w.task_frame()
    g, _ = w.gripping_point_pose()
    pos, u = w.rod_model.down_axis(T[:, 1])
    d = g - pos
    side = np.cross(T[:, 2], u)
    return float(np.dot(d - np.dot(d, u) * u, side / np.linalg.norm(side)))


def _push(w: SimWorld, seconds: float, cmd, q, l_stop: float = 0.0, log=None, side=None):
    """Push under damping control on the (pre-filtered) true f_y at 100 Hz.

    ẏ = ẏ_d·(1 − f_y/f_d) (METHOD.md). ``side``: a list to append the sideways offset to.
    """
    n = w.task_frame()[:, 1]
    f_hat, v = 0.0, 0.0
    if log is not None and log:
        f_hat = log[-1].contact_force[1]
    for i in range(int(seconds / w.dt_s)):
        gt = w.ground_truth()
        f_hat += 20.0 * (gt.contact_force[1] - f_hat) * w.dt_s
        if i % 10 == 0:
            v = Y_DOT * float(np.clip(1.0 - f_hat / F_D, -1.0, 1.0))
        cmd = cmd + v * n * w.dt_s
        w.command_pose(cmd, q)
        w.step()
        if log is not None:
            log.append(gt)
        if side is not None:
            side.append(_sideways_offset(w))
        if gt.object_dropped or gt.l_m < l_stop:
            break
    return cmd


def _slide(section: str, grip_n: float, seconds: float = 3.0, flat_patch: bool = True,
           theta_rad: float = 0.0, pyramid_while_slipping: bool = True, l_stop: float = 0.065):
    """Slide at ``grip_n``; return the start and end truth, max tilt, f_y, the log, offsets."""
    w = _world(section, flat_patch, theta_rad, pyramid_while_slipping)
    g, q = w.gripping_point_pose()
    log = []
    cmd = _push(w, 2.0, g.copy(), q, log=log)  # rigid grasp (50 N): touch down, f_y → 4 N
    gt0 = w.ground_truth()
    w.command_grip_force(grip_n)
    log, side = [gt0], [_sideways_offset(w)]
    _push(w, seconds, cmd, q, l_stop=l_stop, log=log, side=side)
    gt1 = w.ground_truth()
    w.close()
    tilt = max(abs(math.degrees(g_.axis_theta_rad - gt0.axis_theta_rad)) for g_ in log)
    f_y = np.mean([g_.contact_force[1] for g_ in log[len(log) // 2:]])
    return gt0, gt1, tilt, f_y, log, np.array(side)


@pytest.mark.parametrize("section", ["round", "square"])
@pytest.mark.parametrize("grip_n", [1.0, 2.0, 3.0])
def test_s_rod_slides_in_grasp_without_tilting_or_dropping(grip_n, section):
    gt0, gt1, tilt, f_y, log, side = _slide(section, grip_n)
    slid = 1000 * (gt0.l_m - gt1.l_m)
    dropped = any(g_.object_dropped for g_ in log)
    mu_g = 0.8
    print(f"\nS physics, {section} rod, grip {grip_n} N, gripper 45°: l {100 * gt0.l_m:.2f} → "
          f"{100 * gt1.l_m:.2f} cm (slid {slid:.1f} mm),"
          f" max axis tilt {tilt:.3f}°, max sideways drift {1000 * np.abs(side).max():.3f} mm, "
          f"f_y {f_y:.2f} N (2·μ_g·N = {2 * mu_g * grip_n:.2f} N), dropped {dropped}")
    assert gt0.in_contact and abs(gt0.contact_force[1] - F_D) < 0.2
    assert not dropped and gt1.in_contact
    assert tilt < 1.0
    # the push exceeds the grasp's translational limit: it slides
    if 2 * mu_g * grip_n < F_D - 0.5:
        assert slid > (50.0 if grip_n <= 1.0 else 10.0)
    else:  # 3 N: 2·μ_g·N = 4.8 N > the 4 N push: the grasp holds
        assert abs(slid) < 1.0


def test_round_rod_stays_on_the_tips_patch_while_sliding_to_6cm():
    """The round rod slides the whole S range at N_min and its axis stays on the tips' patch.

    Measured with the patch model: sideways drift 0.19 mm, in-plane tilt 0.21° over 8.6 cm of
    slide at 1 N (15.5 → 6.9 cm; without it: 4.8 mm and 2.8°, then dropped after 5 cm). The
    bound is half the patch radius √(R·√(N/k)) = 1.3 mm at 1 N, beyond which the squeeze-out
    would resume.
    """
    grip_n = 1.0
    gt0, gt1, tilt, f_y, log, side = _slide("round", grip_n, seconds=4.0)
    drift = float(np.abs(side - side[0]).max())
    patch = math.sqrt(0.010 * math.sqrt(grip_n / 3.2e7))
    dropped = any(g_.object_dropped for g_ in log)
    print(f"\nround rod, {grip_n} N: l {100 * gt0.l_m:.2f} → {100 * gt1.l_m:.2f} cm, "
          f"max sideways drift {1000 * drift:.3f} mm (patch radius {1000 * patch:.2f} mm), "
          f"max axis tilt {tilt:.3f}°, dropped {dropped}")
    assert not dropped and gt1.in_contact
    assert gt1.l_m < 0.07  # slid the whole way to the S goals' range
    assert drift < 0.5 * patch
    assert tilt < 0.5


def test_round_rod_squeezes_out_of_rigid_spherical_tips_while_sliding():
    """The mechanism, kept on record: without the patch model (Bullet's rigid-sphere normal) the
    capsule rod at 1 N tilts out of the grasp within a few centimetres of slide (measured:
    off-axis offset e-folding every 6–8 mm of slide, 4.8 mm and 2.8° before it dropped).

    Measured with Bullet's cone friction, whose sideways share is Coulomb's or less. With the
    pyramid a slide gets by default (slip_friction.py) the rigid spheres hold the rod: 0.12 mm of
    drift over 7.5 cm, since each pyramid row resists up to μ·N sideways while the rod slips along
    — stickier sideways than Coulomb, which would let the squeeze-out grow as above.
    """
    gt0, gt1, tilt, f_y, log, side = _slide("round", 1.0, seconds=3.5, flat_patch=False,
                                            pyramid_while_slipping=False)
    dropped = any(g_.object_dropped for g_ in log)
    print(f"\nround rod, rigid spheres, 1 N: l {100 * gt0.l_m:.2f} → {100 * gt1.l_m:.2f} cm, "
          f"max sideways drift {1000 * np.abs(side).max():.2f} mm, max axis tilt {tilt:.2f}°, "
          f"dropped {dropped}")
    assert tilt > 1.0 or dropped


def _tilted_slide(theta_deg: float, pyramid_while_slipping: bool = True):
    """Slide the round rod from 15.6 to 10 cm at 1.2 N, leaning at ``theta_deg``, x held."""
    gt0, gt1, _, _, log, _ = _slide("round", 1.2, seconds=4.0, theta_rad=math.radians(theta_deg),
                                    pyramid_while_slipping=pyramid_while_slipping, l_stop=0.10)
    dropped = any(g_.object_dropped for g_ in log)
    # the tip sticks and the gripper moves along ŷ only: r_x stays and θ = asin(r_x / l)
    expected = math.degrees(math.asin(gt0.r_task[0] / gt1.l_m))
    tip_moved = float(np.linalg.norm(gt1.contact_point_world - gt0.contact_point_world))
    return gt0, gt1, dropped, expected, tip_moved


@pytest.mark.parametrize("theta_deg", [-5.0, 5.0])
def test_leaning_rod_slides_as_the_geometry_says(theta_deg):
    """A rod leaning inside the cone slides in the grasp, held, its tip stuck: θ = asin(r_x / l).

    With the gripper moving along ŷ only (S's ẋ_d = 0), r_x stays, so θ grows as l shrinks
    (5° at 15.6 cm → 7.8° at 10 cm); θ here is the truth's, the contact point against the
    gripping point, so with the tip stuck it follows the geometry. Bullet's cone friction let the
    rod drift sideways on the tips instead, turn about its tip and squeeze out (slip_friction.py;
    the test below). Under the pyramid the rod's axis still moves off the tips' centre by about
    sin θ of the slide (slip_friction.py): not asserted here.
    """
    gt0, gt1, dropped, expected, tip_moved = _tilted_slide(theta_deg)
    print(f"\nleaning {theta_deg:+.0f}°, 1.2 N: l {100 * gt0.l_m:.2f} → {100 * gt1.l_m:.2f} cm, "
          f"θ {math.degrees(gt0.theta_rad):.2f} → {math.degrees(gt1.theta_rad):.2f}° "
          f"(geometry: {expected:.2f}°), tip moved {1000 * tip_moved:.2f} mm, dropped {dropped}")
    assert not dropped and gt1.in_contact
    assert gt1.l_m < 0.105  # slid at least 5 cm
    assert tip_moved < 1e-3
    assert abs(math.degrees(gt1.theta_rad) - expected) < 0.75  # measured 0.19 / 0.46°


def test_leaning_rod_leaves_the_tips_with_bullets_cone_friction():
    """The mechanism, kept on record: with Bullet's cone friction throughout the same slide
    turns the rod about its stuck tip faster than the geometry (measured: 4.8° → 5.5° after
    2 cm, sideways drift 2.9 mm/s against 20 mm/s along, then off the tips' patch and dropped)."""
    gt0, gt1, dropped, expected, _ = _tilted_slide(5.0, pyramid_while_slipping=False)
    print(f"\ncone friction, leaning +5°: l {100 * gt0.l_m:.2f} → {100 * gt1.l_m:.2f} cm, "
          f"θ {math.degrees(gt1.theta_rad):.2f}° (geometry: {expected:.2f}°), dropped {dropped}")
    assert dropped or abs(math.degrees(gt1.theta_rad) - expected) > 1.0
