"""The planner's online μ_s fit (core/friction.py): slip samples only where the tip may slide."""
import math

import pytest

from prehensile_push.core.friction import OnlineFriction

DT = 0.01  # s, the estimator's period


def _feed(fit, steps, speed_m_per_s, ratio, tip_may_slide=True, f_y=1.0, x0=0.0):
    x = x0
    for _ in range(steps):
        x += speed_m_per_s * DT
        fit.update(DT, x, -ratio * f_y, f_y, tip_may_slide=tip_may_slide)
    return x


def test_a_sliding_tip_gives_mu_at_the_cones_edge():
    fit = OnlineFriction(0.21)
    _feed(fit, 200, 0.01, 0.35)  # 1 cm/s on the cone's edge of a μ_s = 0.35 table
    assert fit.sliding_samples > 50 and fit.mu_for_planning == pytest.approx(0.35, rel=1e-6)


def test_a_moving_estimate_under_a_stuck_tip_primitive_only_bounds_mu_from_below():
    """S's estimate lag moved x̂_c with the tip stuck at |f_x|/f_y ≈ tan 1°: not slip."""
    fit = OnlineFriction(0.21)
    _feed(fit, 200, 0.01, 0.017, tip_may_slide=False)
    assert fit.sliding_samples == 0 and fit.fit is None
    assert fit.lower_bound == pytest.approx(0.017) and fit.mu_for_planning == 0.21
    # the same samples taken as slip would have planned with μ_s 0.017 (the defect)
    wrong = OnlineFriction(0.21)
    _feed(wrong, 200, 0.01, 0.017)
    assert wrong.mu_for_planning == pytest.approx(0.017)


def test_a_still_contact_point_bounds_mu_and_a_bound_above_the_prior_is_planned_with():
    fit = OnlineFriction(0.21)
    _feed(fit, 100, 0.0, 0.3)
    assert fit.sliding_samples == 0 and fit.mu_for_planning == pytest.approx(0.3)


def test_non_finite_or_off_surface_samples_are_skipped():
    fit = OnlineFriction(0.21)
    fit.update(DT, math.nan, 0.1, 1.0)
    fit.update(DT, 0.0, 0.5, 0.1)  # f_y below its 0.3 N: off the surface
    assert fit.sliding_samples == 0 and fit.lower_bound == 0.0
    with pytest.raises(ValueError):
        OnlineFriction(float("nan"))


def test_the_tip_may_slide_except_while_l_changes():
    from prehensile_push.core import Primitive
    from prehensile_push.core.primitives import tip_may_slide
    assert not tip_may_slide(Primitive.S) and not tip_may_slide(Primitive.GS)
    # P2's slip beyond a cone narrower than planned is how μ_s is learnt (test_honest_evidence)
    assert all(tip_may_slide(p) for p in (Primitive.P1, Primitive.P2, Primitive.P1_2, None))
