"""The contact estimator's torque-bias state (core/estimator.py): the drift told from r_x."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prehensile_push.core import ContactEstimator, EstimatorParams, ProcessModel

L, THETA = 0.16, math.radians(-40.0)
R_X, R_Y = L * math.sin(THETA), -L * math.cos(THETA)
F_Y = 0.75
#: a drift since the re-tare: δf_x, δf_y [N], δτ [N·m] in the compensated wrench (the
#: simulator's drift has a stationary σ of 0.05 N and 0.002 N·m)
DRIFT = np.array([0.03, -0.02, 0.001])
BETA = DRIFT[2] + R_Y * DRIFT[0] - R_X * DRIFT[1]  # what it does to the torque balance
WITH_BIAS = EstimatorParams(bias_sigma0_nm=0.002, q_bias_nm2_per_s=3e-6)


def held_rod(mini45, params, press_n, seconds=5.0, seed=3, drift=DRIFT):
    """A static rod (rigid grasp) pressed at ``press_n(t)``, its wrench drifted by ``drift``."""
    sensor = mini45(seed, gamma_per_s=30.0)  # the estimator node's low-pass
    est = ContactEstimator(params)
    out = None
    for k in range(int(seconds / 0.01)):
        t = k * 0.01
        f_y = press_n(t) * min(1.0, (k + 1) * 0.01 / 0.3)  # the contact builds up over 0.3 s
        truth = np.array([0.0, f_y, R_X * f_y])  # (4.24), f_x = 0
        w = sensor.sample_10ms(lambda _: truth + drift)
        out = est.update(0.01, 0.0, -R_Y, *w, model=ProcessModel.STATIC)
    return out


def two_levels(t):
    return F_Y if int(t) % 2 == 0 else 0.5 * F_Y  # the planner's estimation presses


def test_two_press_levels_tell_the_drift_from_r_x(mini45):
    scalar = held_rod(mini45, EstimatorParams(), two_levels)
    biased = held_rod(mini45, WITH_BIAS, two_levels)
    # the thesis's filter takes β/f_y as r_x: ≈ 6 mm at 0.75 N, 12 mm at 0.375 N
    assert abs(scalar.r_x_m - R_X) > 0.004
    assert biased.r_x_m == pytest.approx(R_X, abs=0.0015)
    assert biased.bias_nm == pytest.approx(BETA, abs=0.001)
    assert biased.variance_m2 < 5e-6  # the planner's convergence threshold
    assert abs(math.degrees(biased.theta_rad - THETA)) < 0.6


def test_at_one_press_level_the_bias_leaves_r_x_uncertain(mini45):
    """Nothing tells β from r_x at a constant f_y: σ says so instead of converging falsely."""
    one = held_rod(mini45, WITH_BIAS, lambda _t: F_Y)
    assert one.variance_m2 > 5e-6  # so the planner keeps estimating (with its two levels)
    assert held_rod(mini45, EstimatorParams(), lambda _t: F_Y).variance_m2 < 5e-6


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.5, 0.5), st.floats(0.0, 2.0), st.floats(-0.1, 0.1)),
                min_size=1, max_size=60))
def test_without_a_bias_prior_it_is_the_scalar_filter(samples):
    """bias σ₀ = 0 and q = 0 give the thesis's filter: the scalar path is the same numbers."""
    scalar = ContactEstimator(EstimatorParams())
    two = ContactEstimator(EstimatorParams(bias_sigma0_nm=1e-12, q_bias_nm2_per_s=0.0))
    for f_x, f_y, tau in samples:
        a = scalar.update(0.01, 0.0, 0.12, f_x, f_y, tau)
        b = two.update(0.01, 0.0, 0.12, f_x, f_y, tau)
        assert b.r_x_m == pytest.approx(a.r_x_m, rel=1e-6, abs=1e-9)
        assert b.variance_m2 == pytest.approx(a.variance_m2, rel=1e-6, abs=1e-15)
        assert abs(b.bias_nm) < 1e-9


def test_bias_params_are_checked_and_reset_restarts_the_bias():
    with pytest.raises(ValueError, match="bias_sigma0_nm"):
        EstimatorParams(bias_sigma0_nm=-1.0)
    with pytest.raises(ValueError, match="q_bias_nm2_per_s"):
        EstimatorParams(q_bias_nm2_per_s=math.nan)
    est = ContactEstimator(WITH_BIAS)
    for k in range(300):
        est.update(0.01, 0.0, -R_Y, 0.03, two_levels(k * 0.01), R_X * two_levels(k * 0.01) + 0.004)
    assert est.bias_nm == pytest.approx(0.004 + R_Y * 0.03, abs=1e-3)
    est.reset(0.02)
    assert (est.r_x_m, est.bias_nm) == (0.02, 0.0)
    assert est.update(0.01, 0.0, -R_Y, 0.0, 0.0, 0.0).bias_variance_nm2 == pytest.approx(
        0.002 ** 2 + 3e-6 * 0.01)


def test_while_sliding_the_bias_is_held(mini45):
    """S swings f_y against torques the model lacks: β keeps its value, its variance grows."""
    est = ContactEstimator(WITH_BIAS)
    for k in range(300):  # estimated at two levels first
        f_y = two_levels(k * 0.01)
        est.update(0.01, 0.0, -R_Y, *(np.array([0.0, f_y, R_X * f_y]) + DRIFT))
    before = est.update(0.01, 0.0, -R_Y, *(np.array([0.0, F_Y, R_X * F_Y]) + DRIFT))
    rng = np.random.default_rng(1)
    out = before
    for k in range(500):  # a slide: f_y swings, an extra torque rides on it
        f_y = 4.0 + rng.normal(0.0, 1.0)
        out = est.update(0.01, 0.0, -R_Y, DRIFT[0], f_y, R_X * f_y + 0.01 * (f_y - 4.0),
                         model=ProcessModel.SLIDING)
    assert out.bias_nm == before.bias_nm
    assert out.bias_variance_nm2 == pytest.approx(before.bias_variance_nm2 + 500 * 0.01 * 3e-6)


def test_a_bias_that_drifted_while_held_is_measured_again_by_the_press():
    """After S the two-level press finds the drift the slide held β through.

    The wrist's effective bias moves by 10 mN·m during a 10 s slide at 4 N (measured in the
    closed loop: +6 → −13 mN·m over S's 9 s, random-goals draw 17); then 2 s of the
    re-estimation's press at 0.75/0.375 N. Forgotten (the hold's variance frozen, its
    correlation dropped, as before), r̂_x stayed 2.7 mm off after the press (β̂ −9.0 mN·m);
    held but not forgotten, 0.1 mm (β̂ −10.0).
    """
    est = ContactEstimator(WITH_BIAS)
    for k in range(300):  # estimated at two levels first, no drift
        f_y = two_levels(k * 0.01)
        est.update(0.01, 0.0, -R_Y, 0.0, f_y, R_X * f_y, model=ProcessModel.STATIC)
    drift_nm = -0.010
    for k in range(1000):  # the slide: the tip stuck, the gripper still (r_x fixed here)
        ramp = drift_nm * (k + 1) / 1000
        est.update(0.01, 0.0, -R_Y, 0.0, 4.0, R_X * 4.0 + ramp, model=ProcessModel.SLIDING)
    assert est.r_x_m == pytest.approx(R_X + drift_nm / 4.0, abs=5e-4)  # S took part as r_x
    est.update(0.01, 0.0, -R_Y, 0.0, 4.0, R_X * 4.0 + drift_nm, model=ProcessModel.STATIC)
    assert est.tie_bias_after_hold() and not est.tie_bias_after_hold()  # once per hold
    for k in range(200):  # the re-estimation: rigid grasp, two press levels
        f_y = F_Y if (k // 100) % 2 == 0 else 0.5 * F_Y
        out = est.update(0.01, 0.0, -R_Y, 0.0, f_y, R_X * f_y + drift_nm,
                         model=ProcessModel.STATIC)
    assert out.r_x_m == pytest.approx(R_X, abs=1e-3)
    assert out.bias_nm == pytest.approx(drift_nm, abs=1e-3)


def test_no_hold_no_tie():
    """Without a slide before it (or with β not a state) there is nothing to tie."""
    est = ContactEstimator(WITH_BIAS)
    est.update(0.01, 0.0, -R_Y, 0.0, F_Y, R_X * F_Y, model=ProcessModel.STATIC)
    assert not est.tie_bias_after_hold()
    scalar = ContactEstimator(EstimatorParams())
    scalar.update(0.01, 0.0, -R_Y, 0.0, 4.0, R_X * 4.0, model=ProcessModel.SLIDING)
    scalar.update(0.01, 0.0, -R_Y, 0.0, F_Y, R_X * F_Y, model=ProcessModel.STATIC)
    assert not scalar.tie_bias_after_hold()


NODE_FILTER = EstimatorParams(bias_sigma0_nm=0.002, q_bias_nm2_per_s=3e-6)  # the node's defaults


def pivot_to_minus45(mini45, params, seed, l_change_m=0.0, drift=True, seconds=20.0):
    """P1's pivot, −20° → −45° at l = 0.156 m over ``seconds``, the tip sliding at the cone
    (f_x = 0.21·f_y); l changing by ``l_change_m`` meanwhile (the closed loop's measured
    −1.8 mm), the wrench drifting as the simulator's Gauss–Markov drift (σ 0.05 N, 0.002 N·m,
    τ 30 s) if ``drift``. Return θ̂ − θ [°] at the end."""
    sensor = mini45(seed, gamma_per_s=30.0)
    est = ContactEstimator(params)
    l0, th0, th1 = 0.156, math.radians(-20.0), math.radians(-45.0)
    est.reset(l0 * math.sin(th0), 1e-6)
    rng = np.random.default_rng(seed + 100)
    offset = np.zeros(3)
    step = np.array([0.05, 0.05, 0.002]) * math.sqrt(2 * 0.01 / 30.0)
    for k in range(int(seconds / 0.01)):
        if drift:
            offset = offset * math.exp(-0.01 / 30.0) + rng.normal(0.0, 1.0, 3) * step

        def state(t):
            s = min(t / seconds, 1.0)
            th, length = th0 + (th1 - th0) * s, l0 + l_change_m * s
            return length * math.sin(th), -length * math.cos(th)

        def truth(ms, k=k):
            r_x, r_y = state(k * 0.01 + (ms + 1) * 1e-3)
            return np.array([0.21 * F_Y, F_Y, r_x * F_Y - r_y * 0.21 * F_Y]) + offset
        w = sensor.sample_10ms(truth)
        r_x, r_y = state((k + 1) * 0.01)
        out = est.update(0.01, 0.0, -r_y, *w, model=ProcessModel.PIVOTING)
    return math.degrees(out.theta_rad - math.atan2(r_x, -r_y))


def test_a_pivot_is_read_through_its_model(mini45):
    """The pivot model's own q (1e-7, from its measured error; core/estimator.py).

    At one press r_x and β separate only through the model, and the measured f_y's noise in
    H = [f_y, 1] pulls r̂_x towards 0 along the direction the measurement cannot see
    (errors-in-variables, ∝ r̂_x's variance): at the sliding model's 1e-6 a pivot with the
    model exact and no drift ended 1.5° short. With l shrinking 1.8 mm (the closed loop's) and
    the wrench drifting, θ̂ stays within 0.6° of θ at P1's stop (1.3° at 1e-6).
    """
    loose = EstimatorParams(bias_sigma0_nm=0.002, q_bias_nm2_per_s=3e-6,
                            q_pivoting_m2_per_s=1e-6)
    exact = [pivot_to_minus45(mini45, NODE_FILTER, s, drift=False) for s in range(4)]
    real = [pivot_to_minus45(mini45, NODE_FILTER, s, l_change_m=-0.0018) for s in range(4)]
    loose_exact = [pivot_to_minus45(mini45, loose, s, drift=False) for s in range(4)]
    loose_real = [pivot_to_minus45(mini45, loose, s, l_change_m=-0.0018) for s in range(4)]
    print(f"\nθ̂ − θ at the stop [°], model exact / l −1.8 mm and drift: q 1e-7 "
          f"{np.round(exact, 2)} / {np.round(real, 2)}; 1e-6 {np.round(loose_exact, 2)} / "
          f"{np.round(loose_real, 2)}")
    assert max(abs(e) for e in exact) < 0.5
    assert max(abs(e) for e in real) < 0.6


def test_where_the_pivot_model_stops_holding_the_measurement_leads_again(mini45):
    """The misfit gate (core/estimator.py): a plain pivot's low-passed ν²/S stays under the
    gate; a wrench the model cannot explain (a 30 mN·m torque step for 1 s at 8 s, as a push
    on the rod does) takes it over, and for the 5 s hold the pivot is predicted with the
    sliding model's q: r̂_x's variance grows as at 1e-6, then tight again."""
    params = NODE_FILTER
    sensor = mini45(2, gamma_per_s=30.0)
    est = ContactEstimator(params)
    l0, th0 = 0.156, math.radians(-20.0)
    est.reset(l0 * math.sin(th0), 1e-6)
    misfit, variance = [], []
    for k in range(2000):
        t = (k + 1) * 0.01
        th = th0 + math.radians(-25.0) * t / 20.0
        r_x, r_y = l0 * math.sin(th), -l0 * math.cos(th)
        push = 0.030 if 8.0 <= t < 9.0 else 0.0
        truth = np.array([0.21 * F_Y, F_Y, r_x * F_Y - r_y * 0.21 * F_Y + push])
        out = est.update(0.01, 0.0, -r_y, *sensor.sample_10ms(lambda _: truth),
                         model=ProcessModel.PIVOTING)
        misfit.append(out.model_misfit)
        variance.append(out.variance_m2)
    before, during = max(misfit[100:790]), max(misfit[800:900])
    print(f"\nlow-passed ν²/S: plain pivot ≤ {before:.2f}, with the unexplained torque "
          f"{during:.1f} (gate {params.misfit_gate})")
    assert before < 0.5 * params.misfit_gate < params.misfit_gate < during
    loose_growth = variance[1200] - variance[1100]  # within the hold: q_sliding
    tight_growth = variance[1999] - variance[1899]  # after it
    assert loose_growth > 3.0 * tight_growth
