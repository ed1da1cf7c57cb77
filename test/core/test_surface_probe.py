"""The touch sequence (core/surface_probe.py) against a small quasi-static plant: a rigid rod
held at a fixed contact vector (or one that turns in the grasp past a torsional hold), a tilted
compliant plane with Coulomb friction (stick/slip), the arm following its command exactly, the
wrist's noise."""
import math

import numpy as np
import pytest

from prehensile_push.core.realign import (
    GRASP_IN_TOOL, grasp_axis_tilt_rad, gripper_to_normal_rad, tip_height_m,
)
from prehensile_push.core.surface_estimation import PlanePrior, angle_between_rad
from prehensile_push.core.surface_probe import ProbeParams, SurfaceProbe

DT = 0.01
ROTATION = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # approach down


class Plant:
    """Rod tip p = g + R·r_tool on a plane (normal n, point o): normal spring, Coulomb friction."""

    def __init__(self, normal, point, r_tool, rng, stiffness=3000.0, tangential=2000.0,
                 mu=0.21, force_noise=0.02, torque_noise=5e-4, grasp_hold_nm=math.inf,
                 force_offset_n=0.0, torque_correlation=0.0, give_m_per_n=0.0):
        self.n, self.o, self.r_tool, self.rng = normal, point, r_tool.copy(), rng
        #: the grasp's torsional hold about its axis [N·m]: past it the rod turns in the grasp
        #: (P1's physics), 0.2 rad/s while the torque exceeds it
        self.grasp_hold_nm = grasp_hold_nm
        self.turned_rad = 0.0
        self.force_offset = np.array([0.0, 0.0, force_offset_n])  # the wrench's free-air level
        self.k, self.k_t, self.mu = stiffness, tangential, mu
        self.force_noise, self.torque_noise = force_noise, torque_noise
        #: the torque noise's correlation from one 100 Hz sample to the next (AR(1))
        self.torque_correlation = torque_correlation
        self.torque_error = np.zeros(3)
        #: the soft grasp's give: the tip shifts by this times the tangential force [m/N]
        self.give = give_m_per_n
        self.anchor = None

    def wrench(self, g):
        base = g + ROTATION @ self.r_tool  # the tip where the grasp does not give
        depth = -self.n @ (base - self.o)
        if depth <= 0.0:
            self.anchor = None
            return self.force_offset.copy(), np.zeros(3), base
        if self.anchor is None:
            self.anchor = base.copy()
        f_n = self.k * depth
        slip = base - self.anchor
        slip -= (slip @ self.n) * self.n
        # the grasp's give in series with the contact's tangential stiffness (solved in the
        # same step: explicitly, k_t·give > 1 would make the plant ring)
        f_t = -self.k_t * slip / (1.0 + self.k_t * self.give)
        if np.linalg.norm(f_t) > self.mu * f_n:  # slides: the anchor follows
            f_t *= self.mu * f_n / np.linalg.norm(f_t)
            self.anchor = base + self.give * f_t + f_t / self.k_t
        tip = base + self.give * f_t
        force = f_n * self.n + f_t
        torque = np.cross(tip - g, force)  # about the gripping point
        grasp_axis = ROTATION @ np.array([0.0, 1.0, 0.0])
        twist = torque @ grasp_axis
        if abs(twist) > self.grasp_hold_nm:  # the rod turns in the grasp, with the torque
            step = math.copysign(0.2 * DT, twist)
            self.turned_rad += step
            c, s_ = math.cos(step), math.sin(step)
            k = grasp_axis
            r_w = ROTATION @ self.r_tool
            r_w = r_w * c + np.cross(k, r_w) * s_ + k * (k @ r_w) * (1.0 - c)
            self.r_tool = ROTATION.T @ r_w
        rho = self.torque_correlation
        self.torque_error = rho * self.torque_error + math.sqrt(1.0 - rho ** 2) * \
            self.rng.normal(0, self.torque_noise, 3)
        return (force + self.force_offset + self.rng.normal(0, self.force_noise, 3),
                torque + self.torque_error, tip)


#: the full re-alignment (square to the found normal), what most of these tests check; the
#: default turns only into realign_within_rad of it (test_a_partial_realignment_…)
FULL_TURN = ProbeParams(realign_within_rad=0.0)


def run_probe(tilt_deg, axis_deg, seed, height_error_m=0.02, table_drop_m=0.0,
              params=FULL_TURN, grasp_hold_nm=math.inf, force_offset_n=0.0, **plant_options):
    rng = np.random.default_rng(seed)
    axis = np.array([math.cos(math.radians(axis_deg)), math.sin(math.radians(axis_deg)), 0.0])
    t = math.radians(tilt_deg)
    normal = math.cos(t) * np.array([0.0, 0.0, 1.0]) + math.sin(t) * np.cross(axis, [0, 0, 1])
    r_tool = np.array([0.14, 0.0, -0.06])  # l ≈ 15 cm, 23° off the approach axis
    start = np.array([0.6, 0.19, 0.45 + 0.16])
    plane_point = np.array([0.6, 0.19, 0.45])
    plant = Plant(normal, plane_point - [0.0, 0.0, table_drop_m], r_tool, rng,
                  grasp_hold_nm=grasp_hold_nm, force_offset_n=force_offset_n, **plant_options)
    prior = PlanePrior([0.0, 0.0, 1.0], plane_point + [0.0, 0.0, height_error_m],
                       math.radians(10.0), 0.03)
    probe = SurfaceProbe(params, prior, start, ROTATION)
    g = start.copy()
    poses = []  # the commanded (position, orientation), the arm following it exactly
    for _ in range(8000):
        force, torque, _ = plant.wrench(g)
        x, y, z = probe.axes()
        out = probe.step(DT, g, ROTATION, np.array([force @ x, force @ y, torque @ z]), force)
        if out.done or out.failed:
            break
        g = out.command_w.copy()
        poses.append((g, out.rotation_w, probe.phase))
    run_probe.plant, run_probe.poses = plant, poses
    return probe, out, normal, plane_point


@pytest.mark.parametrize("tilt_deg,axis_deg,seed", [(5.0, 90.0, 1), (-10.0, 90.0, 2),
                                                    (10.0, 0.0, 3), (7.0, 45.0, 4)])
def test_the_touches_find_a_tilted_plane_within_a_degree(tilt_deg, axis_deg, seed):
    probe, out, normal, point = run_probe(tilt_deg, axis_deg, seed)
    assert out.done, out.failed
    estimate = probe.estimate
    error_deg = math.degrees(angle_between_rad(estimate.normal_w, normal))
    height_mm = (normal @ (estimate.origin_w - point)) * 1e3
    print(f"\ntilt {tilt_deg:+.0f}° about {axis_deg:.0f}°: normal {error_deg:.3f}° off, height "
          f"{height_mm:+.2f} mm, r_y {probe.contact.r_y_m * 1e3:.1f} mm")
    assert error_deg < 1.0
    assert abs(height_mm) < 3.0
    assert len(probe.touches) == 3
    # it ends re-aligned to the found normal, in free air: the arm can be handed over
    final = probe.rotation_command
    tilt_before = grasp_axis_tilt_rad(ROTATION, estimate.normal_w)
    limit = ProbeParams().max_grasp_tilt_rad
    if tilt_before <= limit:
        assert abs(gripper_to_normal_rad(final, estimate.normal_w)) < 1e-9  # square, as set up
        # turned about the grasp axis alone (realign_into_plane false): the axis stays
        assert np.allclose(final @ GRASP_IN_TOOL, ROTATION @ GRASP_IN_TOOL, atol=1e-12)
    else:  # 10° about x̂: the axis turned towards the found plane, to the limit (7°)
        assert abs(gripper_to_normal_rad(final, estimate.normal_w)) < math.radians(0.3)
        assert grasp_axis_tilt_rad(final, estimate.normal_w) == pytest.approx(
            limit, abs=math.radians(0.3))
    assert math.degrees(abs(gripper_to_normal_rad(final, normal))) < 1.0  # the true table's
    # the true tip (the plant's contact vector, after any turn in the grasp) while turning and
    # after: clear of the true table by the clearance, less the estimate's error
    r_tool = run_probe.plant.r_tool
    turning = [(g, r) for g, r, phase in run_probe.poses if phase == "turn"]
    assert turning, "the gripper did not turn"
    lowest = min(tip_height_m(g, r, r_tool, normal, point) for g, r in turning)
    assert lowest > ProbeParams().turn_clearance_m - 4e-3
    start_tip = tip_height_m(probe.start_w, ROTATION, r_tool, normal, point)
    end_tip = tip_height_m(probe.command, final, r_tool, normal, point)
    print(f"tip: lowest {lowest * 1e3:.1f} mm while turning, {start_tip * 1e3:.1f} mm at the "
          f"start, {end_tip * 1e3:.1f} mm at the end")
    assert abs(end_tip - start_tip) < 4e-3  # back at the start's clearance


def test_the_grasp_axis_can_be_turned_into_the_found_plane_too():
    """Tilted about x̂ the grasp axis stands 10° out of the table's plane (TaskFrame's limit)."""
    probe, out, normal, point = run_probe(10.0, 0.0, 3, params=ProbeParams(
        realign_into_plane=True, realign_within_rad=0.0))
    assert out.done, out.failed
    final = probe.rotation_command
    assert abs(final @ GRASP_IN_TOOL @ probe.estimate.normal_w) < 1e-9
    assert math.degrees(math.asin(abs(final @ GRASP_IN_TOOL @ normal))) < 1.0
    assert abs(gripper_to_normal_rad(final, probe.estimate.normal_w)) < 1e-9
    turning = [(g, r) for g, r, phase in run_probe.poses if phase == "turn"]
    lowest = min(tip_height_m(g, r, run_probe.plant.r_tool, normal, point) for g, r in turning)
    assert lowest > ProbeParams().turn_clearance_m - 4e-3


@pytest.mark.parametrize("tilt_deg", [-10.0, 3.0])
def test_a_partial_realignment_stops_within_its_band_of_the_set_up_angle(tilt_deg):
    """realign_within 5°: on a 10° table it turns 5° (the rod turns 5° less against the
    table between the touches and the task); on a 3° table it does not turn at all."""
    probe, out, _, _ = run_probe(tilt_deg, 90.0, 2, params=ProbeParams(
        realign_within_rad=math.radians(5.0)))
    assert out.done, out.failed
    kept = math.degrees(abs(gripper_to_normal_rad(probe.rotation_command,
                                                  probe.estimate.normal_w)))
    assert kept == pytest.approx(min(abs(tilt_deg), 5.0), abs=0.5)


def test_without_realign_it_ends_where_it_started():
    probe, out, _, _ = run_probe(10.0, 90.0, 3, params=ProbeParams(realign=False))
    assert out.done, out.failed
    assert np.allclose(probe.command, probe.start_w)
    assert np.allclose(probe.rotation_command, ROTATION)


@pytest.mark.parametrize("tilt_deg,axis_deg,seed", [(10.0, 0.0, 7), (-10.0, 90.0, 8)])
def test_the_drag_does_not_turn_the_rod_in_a_grasp_that_holds_the_press(tilt_deg, axis_deg, seed):
    """A grasp that holds the rest's torque but not 2.5 times the press (the simulator's wood
    at 120 N, rod at −25°): the drag's levels stay at or below the press, the rod stays put and
    the plane is found; with a level above it (the earlier 2.5×) the rod turned and the fit,
    which takes the contact vector as fixed, missed the plane (measured in closed loop: 3.6°)."""
    hold = 0.22  # [N·m]: the drag at 1.5 N loads the grasp up to ≈ 0.19 N·m, at 3.75 N ≈ 0.45
    probe, out, normal, point = run_probe(tilt_deg, axis_deg, seed, grasp_hold_nm=hold)
    assert out.done, out.failed
    assert run_probe.plant.turned_rad == 0.0
    error_deg = math.degrees(angle_between_rad(probe.estimate.normal_w, normal))
    assert error_deg < 1.0
    assert abs(normal @ (probe.estimate.origin_w - point)) < 5e-3  # the closed loop's bound
    higher = ProbeParams(drag_levels=(1.0, 2.5))
    probe, out, normal, point = run_probe(tilt_deg, axis_deg, seed, params=higher,
                                          grasp_hold_nm=hold)
    turned = math.degrees(abs(run_probe.plant.turned_rad))
    error_deg = math.degrees(angle_between_rad(probe.estimate.normal_w, normal))
    height_mm = abs(normal @ (probe.estimate.origin_w - point)) * 1e3
    print(f"\nwith a level above the press: turned {turned:.2f}°, normal {error_deg:.2f}° off, "
          f"height {height_mm:.1f} mm")
    assert turned > 1.0
    assert error_deg > 1.0 or height_mm > 3.0


def test_the_height_holds_in_the_simulators_drag_noise_and_a_grasp_that_gives():
    """The drag's torque as noisy as in the simulator and the grasp giving ±1.3 mm/N.

    Measured in the simulator (probe-only run, 5° about the grasp axis, seed 2): the drag's
    torque residual 6.2–6.4 mN·m RMS per 100 Hz sample, correlated 0.53–0.57 from one sample
    to the next (the slips' jolts), against 5e-4 N·m white in the plant above. With the give's
    prior at σ 2 mm/N the fit let that noise into c and through it into the height (closed loop:
    −4.5 mm, θ 3.1° off); on these twelve runs it gave 2.7 mm RMS, up to 5.0 mm.
    """
    heights_mm = []
    for give in (-1.3e-3, 1.3e-3):
        for seed in range(100, 106):
            probe, out, normal, point = run_probe(5.0, 90.0, seed, torque_noise=6e-3,
                                                  torque_correlation=0.55, give_m_per_n=give)
            assert out.done, out.failed
            heights_mm.append(float(normal @ (probe.estimate.origin_w - point)) * 1e3)
    heights_mm = np.array(heights_mm)
    rms_mm = math.sqrt(float(np.mean(heights_mm ** 2)))
    print(f"\nheights {np.round(heights_mm, 2)} mm: RMS {rms_mm:.2f} mm")
    assert rms_mm < 1.9
    assert np.abs(heights_mm).max() < 4.0


def test_a_free_air_force_level_above_the_contact_threshold_is_not_a_contact():
    """Measured in closed loop: the compensated normal force stood above 0.3 N in free air at
    the end of a move, and the touch was recorded 3 cm above the table (the normal 33° off).
    Each descent takes its zero in free air first."""
    probe, out, normal, point = run_probe(10.0, 0.0, 9, force_offset_n=0.4)
    assert out.done, out.failed
    tips = probe.contact_points()
    assert max(abs(normal @ (q - point)) for q in tips) < 3e-3
    assert math.degrees(angle_between_rad(probe.estimate.normal_w, normal)) < 1.0


def test_a_turn_past_its_limit_fails_before_turning():
    """A found normal further from the prior than max_turn_rad is not turned to (a wrong fit)."""
    probe, out, _, _ = run_probe(10.0, 90.0, 3, params=ProbeParams(max_turn_rad=math.radians(5),
                                                                   realign_within_rad=0.0))
    assert out.failed and "max_turn_deg" in out.failed and "10." in out.failed, out.failed
    assert np.allclose(probe.rotation_command, ROTATION)  # the gripper did not turn
    assert not [phase for _g, _r, phase in run_probe.poses if phase == "turn"]


def test_no_table_fails_safely_and_holds():
    probe, out, _, _ = run_probe(0.0, 0.0, 5, table_drop_m=0.3)  # the table 30 cm lower
    assert out.failed and "no contact" in out.failed
    held = probe.command.copy()
    assert probe.step(DT, held, ROTATION, np.zeros(3), np.zeros(3)).command_w is not None
    assert np.allclose(probe.command, held)


def test_a_stale_wrench_while_touching_fails():
    probe, _, _, _ = run_probe(0.0, 0.0, 6)
    fresh = SurfaceProbe(ProbeParams(), probe.prior, probe.start_w, ROTATION)
    fresh.phase = "descend"
    fresh.descent_start = fresh.command.copy()
    for _ in range(20):
        out = fresh.step(DT, fresh.command, ROTATION, None, None)
    assert out.failed and "stale" in out.failed
