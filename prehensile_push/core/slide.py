"""S's sideways motion: the gripping point moves along the rod, so θ stays (an addition).

The thesis slides with ẋ_d = 0 (Table 5.1) from θ ≈ 0. From a rod leaning at θ ≠ 0 a gripper
moving along ŷ only keeps r_x = l·sin θ (the tip sticks), so θ grows as l shrinks,
θ = asin(r_x / l): 5° at 15.6 cm is 7.8° at 10 cm and 13° at 6 cm, at the cone's edge. Moving
the gripping point along r = c − g = l·(sin θ, −cos θ) instead keeps θ: Δx = −tan θ·Δy. The
push then stays along the rod, the grasp carries no sideways load, and the rod slides along its
own axis rather than across the tips (what squeezes a round rod out of them: tip_patch.py in the
simulator).

The descent Δy is the gripping point's measured height change (the admittance controller sets
the rate, ẏ_r = s·ẏ_d, not the planner), and θ is θ̂ when S starts: θ̂'s noise during the slide
would steer the gripper sideways. With θ̂ δθ off the rod the sideways error is tan δθ of the
slide: 0.9 mm over 5 cm at 1°.
"""
from __future__ import annotations

import math


def along_rod_x_m(theta_rad: float, descent_m: float) -> float:
    """Return the sideways step Δx [m] that keeps the gripping point on the rod for Δy [m].

    Δx = −tan θ·Δy (task frame: r = l·(sin θ, −cos θ), METHOD.md); Δy < 0 descending.
    """
    return -math.tan(theta_rad) * descent_m


class AlongRod:
    """The sideways rate [m/s] of a slide along a rod at θ [rad], from the measured heights."""

    def __init__(self, theta_rad: float) -> None:
        if not math.isfinite(theta_rad) or abs(theta_rad) >= math.pi / 2:
            raise ValueError(f"theta_rad must be finite and within ±90°, got {theta_rad}")
        self.theta_rad = float(theta_rad)
        self._last: tuple[int, float] | None = None  # (time [ns], height [m])

    def x_rate(self, now_ns: int, height_m: float) -> float:
        """Return ẋ_d [m/s] for the height change since the last call (0 on the first)."""
        last, self._last = self._last, (now_ns, height_m)
        if last is None or now_ns <= last[0] or not math.isfinite(height_m):
            return 0.0
        return along_rod_x_m(self.theta_rad, height_m - last[1]) / ((now_ns - last[0]) * 1e-9)
