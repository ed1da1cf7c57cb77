"""S's sideways motion along the rod (core/slide.py) and its use in the task plan."""
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from prehensile_push.core import height_map
from prehensile_push.core.slide import AlongRod, along_rod_x_m
from prehensile_push.core.task_plan import TaskPlan, TaskPlanParams

MS = 1_000_000  # ns


@given(st.floats(-1.2, 1.2), st.floats(0.05, 0.3), st.floats(0.001, 0.04))
def test_a_step_along_the_rod_keeps_theta(theta, l_m, slide_m):
    # the gripping point moves towards the contact along r = l·(sin θ, −cos θ)
    dy = -slide_m * math.cos(theta)
    dx = along_rod_x_m(theta, dy)
    r_x, r_y = l_m * math.sin(theta) - dx, -l_m * math.cos(theta) - dy
    assert math.atan2(r_x, -r_y) == pytest.approx(theta, abs=1e-9)
    assert math.hypot(r_x, r_y) == pytest.approx(l_m - slide_m, abs=1e-9)


def test_rate_from_the_measured_heights():
    along = AlongRod(math.radians(5.0))
    assert along.x_rate(0, 0.15) == 0.0  # no earlier height
    rate = along.x_rate(10 * MS, 0.15 - 0.0002)  # 2 cm/s down
    assert rate == pytest.approx(math.tan(math.radians(5.0)) * 0.02)
    assert along.x_rate(10 * MS, 0.149) == 0.0  # no time passed
    with pytest.raises(ValueError, match="theta_rad"):
        AlongRod(float("nan"))


def _sliding(params, theta):
    task = TaskPlan((0.10, None))
    start = height_map(0.156, theta)
    heights = [start] * 12 + [start - 0.0002 * k for k in range(1, 6)]
    out = None
    for k, h in enumerate(heights):
        out = task.update(k * 10 * MS, params, (0.156, theta, 1e-8), True, h)
    assert task.phase == "executing" and task.plan[0].primitive.value == "S"
    return out


def test_s_follows_the_rod_unless_told_to_keep_x():
    theta = math.radians(-4.0)
    params = TaskPlanParams(primitive="S", min_estimation_s=0.1)
    out = _sliding(params, theta)
    # 0.2 mm per 10 ms down: ẋ = −tan θ·ẏ = tan(−4°)·0.02 m/s (towards the contact's side)
    assert out.x_dot_d_m_per_s == pytest.approx(math.tan(theta) * 0.02)
    keep_x = TaskPlanParams(primitive="S", min_estimation_s=0.1, slide_along_rod=False)
    assert _sliding(keep_x, theta).x_dot_d_m_per_s == 0.0
