import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prehensile_push.core import (
    ContactEstimator, EstimatorParams, ProcessModel, virtual_measurement,
)

L = 0.16  # thesis 5.2: l_GT = 16 cm, f_y = 0.75 N
F_Y = 0.75


def planar_wrench(r_x, r_y, f_x, f_y):
    return np.array([f_x, f_y, r_x * f_y - r_y * f_x])  # (4.24)


def test_virtual_measurement_inverts_the_torque_balance():
    z = virtual_measurement(*planar_wrench(0.05, -0.12, 0.18, 0.75), -0.12)
    assert z == pytest.approx(0.05)  # (4.26)


def converge(theta, r0, feed, seed, mini45, seconds=3.0):
    sensor = mini45(seed, feed=feed)
    est = ContactEstimator(EstimatorParams(r_x0_m=r0))
    r_x, r_y = L * math.sin(theta), -L * math.cos(theta)
    out, errs = None, []
    for k in range(int(seconds / 0.01)):
        ramp = min(1.0, (k + 1) * 0.01 / 0.5)  # contact builds up over 0.5 s
        w = sensor.sample_10ms(lambda _: planar_wrench(r_x, r_y, 0.0, F_Y * ramp))
        out = est.update(0.01, 0.0, -r_y, *w)
        errs.append(abs(math.degrees(out.theta_rad - theta)))
    # Settling time: after it the error stays below 1.5° (noise std of θ̂ ≈ 0.3°).
    above = [i for i, e in enumerate(errs) if e > 1.5]
    t_settle = (above[-1] + 1) * 0.01 if above else 0.0
    return out, t_settle, float(np.mean(errs[-100:]))


@pytest.mark.parametrize("feed", ["lowpass", "mean"])
def test_converges_from_any_initial_guess_within_16cm(feed, mini45):
    rng = np.random.default_rng(5)
    times = []
    for theta_deg in (-40, -20, 0, 20, 40):  # 5 angles × 6 runs, as in 5.2
        for run in range(6):
            r0 = rng.uniform(-0.16, 0.16)
            out, t_settle, mean_err = converge(math.radians(theta_deg), r0, feed,
                                               10000 + 100 * theta_deg + run, mini45)
            assert t_settle < 2.0  # the thesis waits ≈ 2 s in its initial estimation
            assert mean_err < 0.4  # mean |θ̂ − θ| over the last second [deg]
            # thesis: < 1°
            assert out.theta_rad == pytest.approx(math.radians(theta_deg), abs=math.radians(1.0))
            assert out.l_m == pytest.approx(L, abs=0.002)
            assert 0.0 < out.variance_m2 < 1e-5
            times.append(t_settle)
    print(f"\n{feed}: settled within 1.5° after: median {np.median(times):.2f} s, "
          f"max {max(times):.2f} s")


def pivot_tracking(model, feed, mini45, seed=1):
    """Rod pivoting at fixed l = 0.156 m from −20° to −45° at 3°/s (P1), gripper x fixed."""
    sensor = mini45(seed, feed=feed)
    l, th0, th1 = 0.156, math.radians(-20.0), math.radians(-45.0)
    est = ContactEstimator(EstimatorParams())
    est.reset(l * math.sin(th0), 1e-5)
    t_move = 25.0 / 3.0
    errs = []
    for k in range(int((t_move + 1.0) / 0.01)):
        def truth(ms, k=k):
            t = k * 0.01 + (ms + 1) * 1e-3
            th = th0 + (th1 - th0) * min(t / t_move, 1.0)
            return planar_wrench(l * math.sin(th), -l * math.cos(th), 0.21 * F_Y, F_Y)
        w = sensor.sample_10ms(truth)
        t = (k + 1) * 0.01
        th = th0 + (th1 - th0) * min(t / t_move, 1.0)
        out = est.update(0.01, 0.0, l * math.cos(th), *w, model=model)
        if 1.0 < t < t_move:
            errs.append(math.degrees(out.theta_rad - th))
    return float(np.sqrt(np.mean(np.square(errs))))


@pytest.mark.parametrize("feed, ratio", [("lowpass", 0.85), ("mean", 0.6)])
def test_pivoting_model_tracks_a_pivot_better_than_static(feed, ratio, mini45):
    static = pivot_tracking(ProcessModel.STATIC, feed, mini45)
    pivot = pivot_tracking(ProcessModel.PIVOTING, feed, mini45)
    print(f"\n{feed}: RMS angle error while pivoting at 3°/s: static {static:.2f}°, "
          f"pivoting {pivot:.2f}°")
    assert pivot < ratio * static
    assert pivot < 1.0


def p2_sweep(model, mini45, torque_bias_nm=0.00375, seed=3):
    """P2: tip stuck at x_c = 0, gripper moves so that θ goes +15° → −15° at l = 0.16 m. A torque
    bias (residual calibration error) biases z by ≈ 5 mm."""
    sensor = mini45(seed, feed="mean")
    est = ContactEstimator(EstimatorParams())
    est.reset(L * math.sin(math.radians(15.0)), 1e-5)
    rows = []
    n = 1000
    for k in range(n):
        th = math.radians(15.0 - 30.0 * (k + 1) / n)
        r_x, r_y = L * math.sin(th), -L * math.cos(th)
        w = sensor.sample_10ms(
            lambda _: planar_wrench(r_x, r_y, -0.1, F_Y) + [0, 0, torque_bias_nm])
        out = est.update(0.01, -r_x, -r_y, *w, model=model)  # gripping point g = c − r
        rows.append((th, out.l_m - L, out.r_x_m - r_x))
    return np.array(rows)


def test_length_estimate_corrects_itself_near_zero_angle(mini45):
    rows = p2_sweep(ProcessModel.SLIDING, mini45)
    th, l_err = np.degrees(rows[:, 0]), np.abs(rows[:, 1])
    near_zero = l_err[np.abs(th) < 1.0].mean()
    far = l_err[np.abs(th) > 12.0].mean()
    print(f"\n|l error| at |θ| < 1°: {near_zero * 1000:.2f} mm, at |θ| > 12°: {far * 1000:.2f} mm")
    assert near_zero < 0.25 * far  # 5.3.3: at θ = 0, l = −r_y is known


def test_sliding_model_tracks_tip_fixed_motion_better_than_static(mini45):
    sliding = np.sqrt(np.mean(p2_sweep(ProcessModel.SLIDING, mini45, 0.0)[100:, 2] ** 2))
    static = np.sqrt(np.mean(p2_sweep(ProcessModel.STATIC, mini45, 0.0)[100:, 2] ** 2))
    assert sliding < 0.7 * static


def test_gating_and_non_finite_policy():
    est = ContactEstimator(EstimatorParams(r_x0_m=0.01))
    out = est.update(0.01, 0.0, 0.15, 0.0, 0.05, 0.001)
    assert not out.updated and not out.in_contact and "no contact" in out.skip_reason
    assert out.r_x_m == 0.01
    out = est.update(0.01, 0.0, 0.15, float("nan"), 0.75, 0.01)
    assert not out.updated and out.skip_reason == "non-finite wrench sample"
    assert out.r_x_m == 0.01 and math.isfinite(out.variance_m2)
    out = est.update(0.01, 0.0, 0.15, 0.0, 0.75, 0.75 * 0.03)
    assert out.updated and out.measurement_m == pytest.approx(0.03)
    for args in ((float("nan"), 0.0, 0.15), (0.01, float("inf"), 0.15),
                 (0.01, 0.0, float("nan")), (0.01, 0.0, -0.1)):
        with pytest.raises(ValueError):
            est.update(*args, 0.0, 0.75, 0.0)


wrench_value = st.one_of(st.floats(-5, 5),
                         st.sampled_from([float("nan"), float("inf"), -float("inf")]))


@settings(max_examples=50, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0.02, 0.3), st.floats(-0.05, 0.05), wrench_value, wrench_value,
                  wrench_value, st.sampled_from(list(ProcessModel))),
        min_size=1,
        max_size=60,
    )
)
def test_variance_never_negative_and_state_always_finite(seq):
    est = ContactEstimator(EstimatorParams())
    for y_g, x_g, f_x, f_y, tau, model in seq:
        out = est.update(0.01, x_g, y_g, f_x, f_y, tau, model=model)
        assert out.variance_m2 >= 0.0
        assert all(math.isfinite(v) for v in (out.r_x_m, out.l_m, out.theta_rad, out.variance_m2))


def test_params_validation():
    with pytest.raises(ValueError, match="w_m2"):
        EstimatorParams(w_m2=0.0)
    with pytest.raises(ValueError, match="contact_threshold_n"):
        EstimatorParams(contact_threshold_n=float("nan"))
