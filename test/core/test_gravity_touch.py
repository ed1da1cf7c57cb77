"""G's touch after a turn: the free-air reference taken off in contact (core/free_air.py)."""
import math

import numpy as np
import pytest

from prehensile_push.core.free_air import FreeAirReference

PERIOD_S = 0.01
DRIFT_N_PER_S = 0.006  # f_x drift as in the diagnosed touch (−23 mN over a 2 s lowering) [N/s]


def _feed(reference, samples, off_surface):
    return [reference.update(s, off_surface) for s in samples]


def _drifting(start_s, seconds, f_y=0.0, noise=None):
    """Free-air samples whose f_x and τ drift linearly; f_y = ``f_y`` (the contact's reaction)."""
    out = []
    for i in range(round(seconds / PERIOD_S)):
        t = start_s + i * PERIOD_S
        sample = np.array([0.02 + DRIFT_N_PER_S * t, 0.3 + f_y, 0.004 + 1e-4 * t])
        if noise is not None:
            sample = sample + noise.normal(0.0, [0.008, 0.008, 0.0015])
        out.append(tuple(float(v) for v in sample))
    return out


def test_off_the_surface_the_wrench_is_passed_on_as_it_is():
    reference = FreeAirReference()
    samples = _drifting(0.0, 1.0)
    assert _feed(reference, samples, True) == samples
    assert reference.frozen is None


def test_the_touch_takes_off_the_free_air_just_before_it_not_the_turns_end():
    reference = FreeAirReference(period_s=PERIOD_S)
    _feed(reference, _drifting(0.0, 3.0), True)  # the turn (its end at 3 s)
    lowered = _feed(reference, _drifting(3.0, 2.0), False)  # lowered 2 s through free air
    # while lowered the re-tared reaction stays under the contact threshold: no contact seen
    assert max(abs(w[1]) for w in lowered) < 0.01
    assert reference.frozen is None
    contact = _feed(reference, _drifting(5.0, 2.0, f_y=0.75), False)
    assert reference.frozen is not None
    f_x_at_touch = 0.02 + DRIFT_N_PER_S * 5.0
    # the frozen f_x is the drift ≈ 0.3 s before the touch (guard 0.1 s + half the 0.4 s span)
    assert reference.frozen[0] == pytest.approx(f_x_at_touch - DRIFT_N_PER_S * 0.3, abs=2e-4)
    assert contact[0][1] == pytest.approx(0.75, abs=1e-9)
    # in contact the left-over f_x is the drift since then (≤ 2.3 s of it), not since the
    # turn's end (5 s): what the sample at the turn's end would have left is twice that
    turn_end_f_x = 0.02 + DRIFT_N_PER_S * 2.99
    left_over = contact[-1][0]
    assert left_over < 0.6 * (contact[-1][0] + reference.frozen[0] - turn_end_f_x)
    assert left_over == pytest.approx(DRIFT_N_PER_S * 2.29, abs=2e-4)


def test_the_reference_averages_the_noise_of_the_free_air():
    rng = np.random.default_rng(3)
    errors = []
    for _ in range(40):
        reference = FreeAirReference(span_s=0.4, guard_s=0.1, period_s=PERIOD_S)
        _feed(reference, _drifting(0.0, 1.0, noise=rng), True)
        _feed(reference, _drifting(1.0, 1.0, noise=rng), False)
        _feed(reference, _drifting(2.0, 0.3, f_y=0.75), False)
        true_f_y = 0.3  # the free air's f_y (no drift on it here)
        errors.append(reference.frozen[1] - true_f_y)
    # one sample's σ is 8 mN; the mean over 0.4 s (40 white samples) has σ ≈ 1.3 mN
    assert float(np.std(errors)) < 0.3 * 0.008


def test_the_lowerings_start_is_no_touch():
    """The arm's acceleration at the lowering's start read 0.2 N for 0.15 s (−40° → −25°)."""
    reference = FreeAirReference(period_s=PERIOD_S)
    _feed(reference, _drifting(0.0, 1.0), True)
    _feed(reference, _drifting(1.0, 0.15, f_y=0.2), False)  # the lowering starts
    assert not reference.touched
    assert reference.following[1] == pytest.approx(0.3, abs=1e-9), "the transient not averaged"
    _feed(reference, _drifting(1.15, 1.5), False)
    assert not reference.touched
    _feed(reference, _drifting(2.65, 0.2, f_y=0.75), False)
    assert not reference.touched, "a touch is confirmed after 0.25 s above the threshold"
    contact = _feed(reference, _drifting(2.85, 0.1, f_y=0.75), False)
    assert reference.touched
    # the reference as it stood before the reaction rose: ≈ 0.3 s before 2.65 s
    assert reference.frozen[0] == pytest.approx(0.02 + DRIFT_N_PER_S * 2.35, abs=2e-4)
    assert contact[-1][1] == pytest.approx(0.75, abs=1e-9)


def test_a_new_lift_forgets_the_last_touch():
    reference = FreeAirReference(period_s=PERIOD_S)
    _feed(reference, _drifting(0.0, 1.0), True)
    _feed(reference, _drifting(1.0, 1.0, f_y=0.75), False)
    first = reference.frozen
    assert first is not None
    _feed(reference, _drifting(2.0, 1.0), True)  # lifted for the next turn
    assert reference.frozen is None
    _feed(reference, _drifting(3.0, 1.0, f_y=0.75), False)
    assert reference.frozen[0] > first[0] + DRIFT_N_PER_S * 1.5  # the second touch's own


def test_never_lifted_nothing_is_taken_off_and_a_nan_is_passed_on_not_averaged():
    reference = FreeAirReference(period_s=PERIOD_S)
    sample = (0.1, 0.8, 0.01)
    assert reference.update(sample, False) == sample
    _feed(reference, _drifting(0.0, 1.0), True)
    nan = (math.nan, math.nan, math.nan)
    assert reference.update(nan, True) is nan
    assert reference.update(nan, False) is nan
    assert all(math.isfinite(v) for v in reference.following)


@pytest.mark.parametrize("kwargs", [{"span_s": 0.0}, {"guard_s": -0.1},
                                    {"contact_threshold_n": 0.0}, {"period_s": math.nan}])
def test_bad_settings_are_refused(kwargs):
    with pytest.raises(ValueError):
        FreeAirReference(**kwargs)
