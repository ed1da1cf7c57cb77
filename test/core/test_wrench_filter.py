import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from prehensile_push.core import WrenchLowPass, WrenchLowPassParams


def step_response(dts, gamma=3.0):
    f = WrenchLowPass(WrenchLowPassParams(gamma, 3), initial=np.zeros(3))
    for dt in dts:
        out = f.update(dt, [1.0, 2.0, 0.5])
    return out, sum(dts)


def test_step_response_is_exact_for_any_sample_period():
    for dts in ([1e-3] * 500, [1e-2] * 50, [0.25, 0.25],
                list(np.random.default_rng(0).uniform(1e-4, 4e-3, 300))):
        out, t = step_response(dts)
        expected = (1 - math.exp(-3.0 * t)) * np.array([1.0, 2.0, 0.5])
        assert np.allclose(out, expected, rtol=1e-9), dts[:3]


def test_matches_thesis_euler_form_at_1khz():
    # (5.2) ŵ += γ Δt (w − ŵ): the exact gain differs by < 0.2 % at γΔt = 0.003.
    f = WrenchLowPass(WrenchLowPassParams(3.0, 1), initial=[0.0])
    assert abs(f.gain(1e-3) - 3e-3) / 3e-3 < 2e-3
    # Large steps stay a low-pass (Euler would overshoot at γΔt = 1.5).
    assert 0.0 < f.gain(0.5) < 1.0


def test_noise_reduction_matches_theory():
    rng = np.random.default_rng(1)
    f = WrenchLowPass(WrenchLowPassParams(3.0, 1), initial=[0.0])
    out = np.array([f.update(1e-3, [x])[0] for x in rng.normal(0, 0.06, 60000)])[5000:]
    a = f.gain(1e-3)
    assert np.std(out) == pytest.approx(0.06 * math.sqrt(a / (2 - a)), rel=0.15)  # ≈ 2.3 mN


@given(st.sampled_from([float("nan"), float("inf"), -float("inf")]), st.integers(0, 2))
def test_non_finite_sample_raises_and_keeps_state(bad, idx):
    f = WrenchLowPass(WrenchLowPassParams(3.0, 3), initial=[0.1, 0.2, 0.3])
    sample = [1.0, 1.0, 1.0]
    sample[idx] = bad
    with pytest.raises(ValueError, match="finite"):
        f.update(1e-3, sample)
    assert np.allclose(f.value, [0.1, 0.2, 0.3])


def test_first_sample_initialises_and_params_validated():
    f = WrenchLowPass(WrenchLowPassParams())
    assert f.value is None
    assert np.allclose(f.update(1e-3, [0.3, 0.7, 0.01]), [0.3, 0.7, 0.01])
    with pytest.raises(ValueError, match="gamma_per_s"):
        WrenchLowPassParams(gamma_per_s=0.0)
    with pytest.raises(ValueError, match="dt_s"):
        f.update(0.0, [0, 0, 0])
