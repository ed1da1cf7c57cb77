import math

import numpy as np
import pytest

from prehensile_push.core import fit_friction


def test_recovers_mu_s_from_noisy_sliding_samples():
    rng = np.random.default_rng(2)
    f_y = rng.uniform(0.3, 1.2, 400)
    f_x = 0.21 * f_y * rng.choice([-1, 1], 400) + rng.normal(0, 0.02, 400)  # slips both ways
    fit = fit_friction(f_x, f_y)
    assert fit.mu_s == pytest.approx(0.21, abs=0.01)
    assert math.degrees(fit.alpha_rad) == pytest.approx(11.9, abs=0.6)  # thesis: α ≈ 12°
    assert fit.rms_residual_n == pytest.approx(0.02, rel=0.2)


def test_intercept_and_contact_filter():
    f_y = np.array([0.0, 0.05, 0.5, 1.0, 1.5])
    f_x = 0.3 * f_y + 0.05
    fit = fit_friction(f_x, f_y, intercept=True)
    assert fit.n_samples == 3 and fit.mu_s == pytest.approx(0.3)
    assert fit.intercept_n == pytest.approx(0.05)


def test_rejects_bad_data():
    with pytest.raises(ValueError, match="NaN"):
        fit_friction([0.1, float("nan")], [0.5, 0.6])
    with pytest.raises(ValueError, match="at least 2"):
        fit_friction([0.1, 0.1], [0.5, 0.01])
