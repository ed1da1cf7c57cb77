"""Gravity pivoting G and gravity sliding (core/gravity.py, issue 14 item 2), without ROS."""
import math

import pytest

from prehensile_push.core import Primitive, ProcessModel
from prehensile_push.core.estimator import ContactEstimate
from prehensile_push.core.gravity import (
    GravityAngleEstimator, GravityBrake, GravityBrakeParams, brake_floor_n,
    gravity_pivot_problem, gravity_slide_problem, moment_coefficient_nm, static_hold_grip_n,
    weight_moment_nm,
)
from prehensile_push.core.off_surface import OffSurfaceTracker
from prehensile_push.core.planning import Plan, Unreachable, plan_primitives, plan_single
from prehensile_push.core.task_plan import HOLD, TaskPlan, TaskPlanParams

DEG = math.radians
MS = 1_000_000
WOOD_ROD_N = 0.01398 * 9.80665  # the 14 g wooden rod of every scenario
K = WOOD_ROD_N * 0.12  # held 12 cm above its centre of mass


def test_weight_turns_the_rod_towards_hanging():
    # θ < 0 with the grasp above the centre of mass: positive moment, θ grows towards 0
    assert weight_moment_nm(K, DEG(-40.0)) > 0.0
    assert weight_moment_nm(K, DEG(30.0)) < 0.0
    assert weight_moment_nm(K, 0.0) == 0.0


def test_moment_coefficient_from_the_calibrated_payload_moment():
    theta_c = DEG(-40.0)
    assert moment_coefficient_nm(weight_moment_nm(K, theta_c), theta_c) == pytest.approx(K)
    with pytest.raises(ValueError, match="not observable"):
        moment_coefficient_nm(0.0, DEG(2.0))


def test_angle_from_the_torque_change_inverts_the_weight_moment():
    theta0 = DEG(-40.0)
    # compensated at θ₀ (calibration), the residual torque is −k (sin θ − sin θ₀); τ₀ = offset
    tau0 = 0.0013  # a bias the reference absorbs
    est = GravityAngleEstimator(K, theta0, tau0)
    for theta in (DEG(-40.0), DEG(-30.0), DEG(-15.0), DEG(-2.0)):
        tau = tau0 - K * (math.sin(theta) - math.sin(theta0))
        got = est.angle(tau)
        assert got.theta_rad == pytest.approx(theta, abs=1e-9)
        assert not got.saturated and got.variance_rad2 > 0.0
    assert est.angle(tau0 + 10 * K).saturated


def test_static_hold_of_the_wooden_rod_is_below_the_gripper_floor():
    # issue 14: the 14 g wooden rod slides out under gravity only below ≈ 0.09 N (μ_g 0.8)
    need = static_hold_grip_n(WOOD_ROD_N, 0.0, 0.8)
    assert need == pytest.approx(0.086, abs=0.002)
    reason = gravity_slide_problem(WOOD_ROD_N, 0.0, 0.8, 0.5)
    assert reason is not None and "0.086 N" in reason and "floor 0.5 N" in reason
    assert "not measured" in gravity_slide_problem(None, 0.0, 0.8, 0.5)
    # a rod 20× heavier (0.28 kg) can slide: 1.7 N needed, above the 0.5 N floor
    assert gravity_slide_problem(20 * WOOD_ROD_N, 0.0, 0.8, 0.5) is None


def test_brake_floor_is_the_static_hold_with_margin_or_the_gripper_floor():
    assert brake_floor_n(0.5, None, DEG(-30.0), 0.3, 3.0) == 0.5
    heavy = 5.0  # N
    assert brake_floor_n(0.5, heavy, 0.0, 0.3, 3.0) == pytest.approx(3.0 * heavy / 0.6)
    # the wooden rod: 3 × 0.137 N·cos 40°/0.6 = 0.53 N, just above the gripper's 0.5 N
    assert brake_floor_n(0.5, WOOD_ROD_N, DEG(-40.0), 0.3, 3.0) == pytest.approx(
        3.0 * WOOD_ROD_N * math.cos(DEG(40.0)) / 0.6)
    assert brake_floor_n(0.5, WOOD_ROD_N, DEG(-40.0), 0.8, 3.0) == 0.5


def test_gravity_pivot_applicability():
    assert gravity_pivot_problem(DEG(-40.0), DEG(-15.0), K) is None
    assert gravity_pivot_problem(DEG(-40.0), DEG(-15.0), None) is None
    assert "towards hanging" in gravity_pivot_problem(DEG(-15.0), DEG(-40.0), K)
    assert "towards hanging" in gravity_pivot_problem(DEG(-30.0), DEG(10.0), K)
    assert "centre of mass" in gravity_pivot_problem(DEG(-40.0), DEG(-15.0), -K)


def test_auto_plans_g_where_abs_theta_must_fall_outside_the_cone():
    plan = plan_primitives((0.27, DEG(-40.0)), (0.27, DEG(-15.0)), 0.21)
    assert isinstance(plan, Plan) and plan.primitives == (Primitive.G,)
    # inside the friction cone P2 still does it (4.3)
    plan = plan_primitives((0.27, DEG(-8.0)), (0.27, DEG(-4.0)), 0.21)
    assert plan.primitives == (Primitive.P2,)
    assert isinstance(plan_single(Primitive.G, (0.27, DEG(-15.0)), (0.27, DEG(-40.0))),
                      Unreachable)


def test_raising_l_is_refused_with_the_gravity_slide_reason():
    result = plan_primitives((0.16, 0.0), (0.20, 0.0), 0.21, rod_weight_n=WOOD_ROD_N,
                             mu_grip_max=0.8, gripper_floor_n=0.5)
    assert isinstance(result, Unreachable)
    assert "sliding under gravity needs a grip below" in result.reason
    assert "0.086 N" in result.reason


class _Rod:
    """A rod in a grasp whose torsional hold is μ_t·N^(5/4), turning under its weight."""

    def __init__(self, theta, k=K, mu_t=0.00125, inertia=3e-4, viscous=1e-3):
        self.theta, self.omega, self.k = theta, 0.0, k
        self.mu_t, self.inertia, self.viscous = mu_t, inertia, viscous

    def step(self, dt, grip_n):
        drive = weight_moment_nm(self.k, self.theta)
        hold = self.mu_t * grip_n ** 1.25
        if self.omega == 0.0 and abs(drive) <= hold:
            return
        friction = -math.copysign(hold, self.omega if self.omega else drive)
        self.omega += (drive + friction - self.viscous * self.omega) / self.inertia * dt
        if self.omega * drive < 0.0:  # friction does not reverse the motion: it sticks
            self.omega = 0.0
        self.theta += self.omega * dt


@pytest.mark.parametrize("start, goal", [(-40.0, -15.0), (-35.0, -20.0), (-40.0, -30.0)])
def test_brake_turns_the_rod_to_the_goal_and_never_below_its_floor(start, goal):
    rod = _Rod(DEG(start))
    brake = GravityBrake(GravityBrakeParams())
    floor = 1.0
    lowest = math.inf
    for i in range(20000):  # 1 kHz rod, 50 Hz brake, 20 s
        if i % 20 == 0:
            out = brake.step(0.02, rod.theta, DEG(goal), floor)
            lowest = min(lowest, out.grip_n)
        rod.step(0.001, out.grip_n)
    assert brake.stopped and out.grip_n == 120.0
    assert abs(math.degrees(rod.theta) - goal) < 1.0
    assert lowest >= floor


def _contact(length, theta, in_contact):
    return ContactEstimate(length * math.sin(theta), -length * math.cos(theta), length, theta,
                           1e-6, 1e-6,
                           1e-4, None, in_contact, in_contact, None, ProcessModel.STATIC)


def test_off_surface_tracker_reads_the_weight_moment_from_free_air_on():
    tracker = OffSurfaceTracker(free_air_delay_s=0.03, period_s=0.01)
    theta0 = DEG(-40.0)
    moment = weight_moment_nm(K, theta0)  # the calibration saw the rod at θ₀
    assert tracker.update(_contact(0.27, theta0, True), False, 0.0, moment).theta_rad == theta0
    # lifted, the contact's torque still in the filter: θ₀ held (the contact filter's own θ,
    # r_y = −height, would run off)
    for _ in range(2):
        held = tracker.update(_contact(0.30, DEG(-30.0), False), False, 0.5, moment)
        assert held.theta_rad == theta0 and held.l_m == 0.27
    # in free air: τ there is the reference at θ₀, and θ follows the weight's moment, also
    # before the turn (the lifted rod creeps in the grasp: measured 0.8°/s at 120 N)
    tau0 = 0.002
    tracker.update(_contact(0.30, DEG(-30.0), False), False, tau0, moment)
    tau = tau0 - K * (math.sin(DEG(-37.0)) - math.sin(theta0))
    crept = tracker.update(_contact(0.30, DEG(-30.0), False), False, tau, moment)
    assert math.degrees(crept.theta_rad) == pytest.approx(-37.0, abs=1e-6)
    tau = tau0 - K * (math.sin(DEG(-20.0)) - math.sin(theta0))
    got = tracker.update(_contact(0.30, DEG(-30.0), False), True, tau, moment)
    assert math.degrees(got.theta_rad) == pytest.approx(-20.0, abs=1e-6)
    assert got.l_m == 0.27 and got.model_used is ProcessModel.GRAVITY
    # the plan says off the surface from the first step: the filter's estimate then is held
    planned = OffSurfaceTracker()
    first = planned.update(_contact(0.27, theta0, True), False, 0.0, moment, off_surface=True)
    later = planned.update(_contact(0.35, DEG(-20.0), True), False, 0.0, moment, True)
    assert first.theta_rad == later.theta_rad == theta0 and later.l_m == 0.27
    # without a calibration it says why and holds
    lost = OffSurfaceTracker(free_air_delay_s=0.01, period_s=0.01)
    lost.update(_contact(0.27, theta0, True), False, 0.0, None)
    assert lost.update(_contact(0.3, 0.0, False), True, 0.0, None).theta_rad == theta0
    assert "payload" in lost.problem


def test_task_plan_lifts_turns_part_way_touches_and_turns_again():
    params = TaskPlanParams(primitive="G", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-15.0)))
    l, th = 0.27, DEG(-40.0)
    t = 0

    def feed(theta, height, n=1):
        nonlocal t
        out = None
        for _ in range(n):
            out = task.update(t * MS, params, (l, theta, 1e-8), True, height)
            t += 10
        return out

    feed(th, l * math.cos(th), 12)
    out = feed(th, l * math.cos(th))
    assert task.phase == "executing" and task.sub_phase == "lift"
    assert out.y_dot_d_m_per_s == params.gravity_lift_m_per_s > 0.0
    assert task.process_model is ProcessModel.STATIC
    # the first turn (k not measured yet) aims 0.6 of the way: −25°
    assert math.degrees(task.current_step.theta_goal_rad) == pytest.approx(-25.0)
    clear = l * math.cos(DEG(-15.0)) + params.gravity_clearance_m
    out = feed(th, clear + 1e-3, 50)
    assert task.sub_phase == "lift" and out == HOLD  # at the top: the wrench settles first
    feed(th, clear + 1e-3, 51)
    assert task.sub_phase == "turn"
    assert task.process_model is ProcessModel.GRAVITY
    feed(DEG(-25.1), clear + 1e-3)
    # reached: lowered onto the surface and estimated in contact again
    assert task.phase == "estimating" and task.gravity_round == 1
    out = feed(DEG(-27.0), 0.24)
    assert out.y_dot_d_m_per_s < 0.0  # descends to touch
    feed(DEG(-27.0), 0.24, 12)  # the touch found −27°: a second turn, 0.75 of the 12° left
    assert task.phase == "executing" and task.current_step.primitive is Primitive.G
    assert math.degrees(task.current_step.theta_goal_rad) == pytest.approx(-18.0)
    feed(DEG(-27.0), clear + 1e-3, 101)
    feed(DEG(-18.1), clear + 1e-3)
    assert task.phase == "estimating" and task.gravity_round == 2
    feed(DEG(-15.4), 0.26, 12)  # the touch found it within the tolerance already
    assert task.phase == "done"
    assert task.reason == "goal reached (measured in contact after 2 G turns)"


def test_task_plan_fails_when_the_turns_are_used_up():
    params = TaskPlanParams(primitive="G", min_estimation_s=0.1, gravity_rounds=1)
    task = TaskPlan((None, DEG(-15.0)))
    t = 0
    for theta, height, n in ((DEG(-40.0), 0.2, 13), (DEG(-40.0), 0.4, 101), (DEG(-25.0), 0.4, 1),
                             (DEG(-26.0), 0.24, 13)):
        for _ in range(n):
            task.update(t * MS, params, (0.27, theta, 1e-8), True, height)
            t += 10
    assert task.phase == "failed" and "after 1 G turn" in task.reason


def _round(tracker, theta0, theta1, torque, steps=3):
    """One G round: in contact at θ₀, lifted (free air after one update), turned to θ₁,
    lowered and touched down at θ₁ (the contact estimate)."""
    tracker.update(_contact(0.27, theta0, True), False, math.nan, None)
    tracker.update(_contact(0.3, 0.0, False), False, torque(theta0, 0), None)
    for i in range(1, steps + 1):
        theta = theta0 + (theta1 - theta0) * i / steps
        read = tracker.update(_contact(0.3, 0.0, False), True, torque(theta, i), None)
    tracker.update(_contact(0.27, theta1, True), False, math.nan, None)
    return read


def test_tracker_measures_k_between_two_touches():
    """(G3): the prior reads the first turn; the contact estimate after it measures k."""
    tracker = OffSurfaceTracker(k_prior_nm=K / 3.0, k_prior_sigma_nm=1.0,
                                free_air_delay_s=0.01, period_s=0.01)
    theta0, theta1 = DEG(-40.0), DEG(-32.0)
    bias = 0.0007  # the torque's offset after the re-tare: the references absorb it

    def torque(theta, _i):
        return bias - K * (math.sin(theta) - math.sin(theta0))

    read = _round(tracker, theta0, theta1, torque)
    # k too low by 3: the turn reads 3× larger in sin θ, so the first turn stops short
    assert math.sin(read.theta_rad) - math.sin(theta0) == pytest.approx(
        3.0 * (math.sin(theta1) - math.sin(theta0)), rel=1e-6)
    assert tracker.seed is not None  # the touch restarts the contact filter from the reading
    read = _round(tracker, theta1, DEG(-15.0), torque)
    # a prior this weak (σ 1 N·m) leaves the round's own k: exact without drift
    assert tracker.measured_k_nm == pytest.approx(K, rel=1e-3)
    assert math.degrees(read.theta_rad) == pytest.approx(-15.0, abs=0.05)


def test_a_short_round_with_drift_does_not_take_over_k():
    """Measured in the simulator: over a round in which the rod hardly turned, the wrist's
    torque drift (1.7 mN·m in 4 s) read as k = 42.5 mN·m (W·d 16.5) and the next turn
    overshot. Each round weighs by its Δs²/(drift variance): a short one barely moves k off
    the prior, a long one moves it most of the way."""
    drift = 1.7e-3

    def torque(theta, i):  # the drift grows over the round in the weight's direction
        return -K * math.sin(theta) - drift * i / 400

    short = OffSurfaceTracker(k_prior_nm=0.010, free_air_delay_s=0.01, period_s=0.01,
                              torque_drift_nm2_per_s=1.3e-7)
    _round(short, DEG(-40.0), DEG(-36.5), torque, steps=400)  # 4 s, 3.5°
    _round(short, DEG(-36.5), DEG(-36.5), torque, steps=3)  # starts the next round: k
    naive = K + drift / (math.sin(DEG(-36.5)) - math.sin(DEG(-40.0)))  # −Δτ/Δs
    assert naive > 2.0 * K  # what the last round alone said (G3 as it was)
    assert 0.010 <= short.measured_k_nm < 0.5 * naive
    assert abs(short.measured_k_nm - K) < abs(naive - K) / 3


def test_a_turn_past_its_aim_touches_instead_of_failing():
    """The lifted rod creeps before the turn: past the aim, the touch measures and decides."""
    params = TaskPlanParams(primitive="G", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-15.0)))
    t = 0
    clear = 0.27 * math.cos(DEG(-15.0)) + params.gravity_clearance_m + 1e-3
    for theta, height, n in ((DEG(-40.0), 0.2, 13), (DEG(-40.0), clear, 102)):
        for _ in range(n):
            task.update(t * MS, params, (0.27, theta, 1e-8), True, height)
            t += 10
    assert task.sub_phase == "turn"  # aiming at −25°
    task.update(t * MS, params, (0.27, DEG(-21.0), 1e-8), True, clear)  # 4° past the aim
    assert task.phase == "estimating" and task.gravity_round == 1


@pytest.mark.parametrize("touch_deg, rounds, phase", [
    (-15.6, 5, "done"),  # within half the 1.5° tolerance: accepted
    (-16.2, 5, "executing"),  # within the tolerance, not its accepted half: turned again
    (-16.2, 1, "done"),  # ... unless the turns are used up
    (-14.0, 5, "done"),  # past θ_d within the tolerance: no G turn brings it back
    (-17.0, 1, "failed"),  # outside the tolerance, no turn left
])
def test_the_touch_accepts_half_the_tolerance_while_a_turn_can_bring_it_closer(
        touch_deg, rounds, phase):
    """The touch's contact estimate is off by up to 1.3° after a turn (README, G): θ̂ anywhere
    within ±1.5° left the rod up to 1.8° off."""
    params = TaskPlanParams(primitive="G", min_estimation_s=0.1, gravity_rounds=rounds,
                            tolerance_theta_rad=DEG(1.5))
    task = TaskPlan((None, DEG(-15.0)))
    t = 0
    clear = 0.27 * math.cos(DEG(-15.0)) + params.gravity_clearance_m + 1e-3
    for theta, height, n in ((DEG(-40.0), 0.2, 13), (DEG(-40.0), clear, 102),
                             (DEG(-24.9), clear, 1), (DEG(touch_deg), 0.24, 13)):
        for _ in range(n):
            task.update(t * MS, params, (0.27, theta, 1e-8), True, height)
            t += 10
    assert task.phase == phase, task.reason
    if phase == "executing":
        assert task.current_step.primitive is Primitive.G
        assert math.degrees(task.current_step.theta_goal_rad) == pytest.approx(-15.0)


def test_the_touch_after_a_turn_presses_harder_than_the_first_estimate():
    """The force drift over the touch enters θ̂ divided by the reaction (4.26)."""
    params = TaskPlanParams(primitive="G", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-15.0)))
    t = 0
    clear = 0.27 * math.cos(DEG(-15.0)) + params.gravity_clearance_m + 1e-3
    task.update(t * MS, params, (0.27, DEG(-40.0), 1e-2), True, 0.2)  # waiting → estimating
    first = task.update(10 * MS, params, (0.27, DEG(-40.0), 1e-2), True, 0.2)
    t += 20
    for theta, height, n in ((DEG(-40.0), 0.2, 13), (DEG(-40.0), clear, 102),
                             (DEG(-24.9), clear, 1)):
        for _ in range(n):
            task.update(t * MS, params, (0.27, theta, 1e-8), True, height)
            t += 10
    assert task.phase == "estimating" and task.gravity_round == 1
    touch = task.update(t * MS, params, (0.27, DEG(-25.0), 1e-2), True, 0.24)
    assert first.f_d_y_n == pytest.approx(0.75)
    assert touch.f_d_y_n == pytest.approx(params.gravity_touch_force_n) and touch.f_d_y_n > 1.0
    assert touch.y_dot_d_m_per_s < 0.0


def test_brake_clamps_when_the_rod_turns_away_below_its_centre_of_mass():
    """Held below its centre of mass (k < 0) the loosened rod falls away from hanging: the
    brake clamps N_max once θ̂ is 10° past the turn's start the wrong way for 0.06 s, and keeps
    it (this toy rod falls faster than the simulated one: 30° more before the clamp holds)."""
    rod = _Rod(DEG(-40.0), k=-K)
    brake = GravityBrake(GravityBrakeParams())
    for i in range(20000):
        if i % 20 == 0:
            out = brake.step(0.02, rod.theta, DEG(-25.0), 1.0)
        rod.step(0.001, out.grip_n)
    assert brake.turned_away and brake.stopped and out.grip_n == 120.0
    assert -75.0 < math.degrees(rod.theta) < -45.0  # caught, not fallen through −90°


def test_a_turn_within_the_band_either_way_goes_on():
    from prehensile_push.core.gravity import turned_away
    assert not turned_away(DEG(-40), DEG(-49.9), DEG(-25))  # noise the wrong way: within 10°
    assert turned_away(DEG(-40), DEG(-50.1), DEG(-25))
    assert not turned_away(DEG(-40), DEG(-20), DEG(-25))  # towards (and past) θ_d: not away
    assert turned_away(DEG(40), DEG(50.1), DEG(25))  # the other side


def test_task_plan_ends_a_turn_that_went_away_with_the_reason():
    params = TaskPlanParams(primitive="G", min_estimation_s=0.1)
    task = TaskPlan((None, DEG(-15.0)))
    l, t = 0.10, 0
    clear = l + params.gravity_clearance_m + 1e-3
    for theta, height, n in ((DEG(-40.0), 0.08, 13), (DEG(-40.0), clear, 102),
                             (DEG(-48.0), clear, 5)):
        for _ in range(n):
            task.update(t * MS, params, (l, theta, 1e-8), True, height)
            t += 10
    assert task.phase == "executing" and task.sub_phase == "turn"  # 8° the wrong way: on
    for _ in range(6):  # 11° the wrong way for 0.05 s: a spike of noise, still on
        task.update(t * MS, params, (l, DEG(-51.0), 1e-8), True, clear)
        t += 10
    assert task.phase == "executing"
    task.update(t * MS, params, (l, DEG(-51.0), 1e-8), True, clear)  # 0.06 s: away
    assert task.phase == "failed" and "turned away from θ_d" in task.reason
    assert "below its centre of mass" in task.reason and "stopped" in task.reason


def test_a_turn_away_is_confirmed_only_by_the_contact_estimate_moving_away():
    from prehensile_push.core.gravity import turned_away_in_contact
    assert "below its centre of mass" in turned_away_in_contact(DEG(-40), DEG(-52))
    assert "below its centre of mass" in turned_away_in_contact(DEG(40), DEG(46))
    assert turned_away_in_contact(DEG(-40), DEG(-33)) is None  # towards hanging
    assert turned_away_in_contact(DEG(-42.7), DEG(-43.9)) is None  # within the estimate's error
    assert turned_away_in_contact(DEG(-40), DEG(-44.9)) is None  # 5° is the threshold
    assert turned_away_in_contact(DEG(-5), DEG(8)) is None  # through hanging
    with pytest.raises(ValueError):
        turned_away_in_contact(float("nan"), DEG(-40))
