"""The open-loop baseline's plan (issue 10, item 3): a gripper trajectory computed before the run.

What Holladay et al.'s pivoting does and the thesis argues against: from the *nominal* start
(l₀, θ₀) and nominal friction, the hand map (:mod:`.hand_map`) gives the gripping-point path that
takes the rod to the goal; the grip is held at the primitive's N_min; no force feedback and no
estimator. Task frame throughout (x along the surface, y the height above it) [m, s, rad].

Segments, each at the primitive's Table 5.1 speed:

1. approach: straight down from the start g₀ to the nominal contact height l₀·cos θ₀, minus a
   preload depth δ = f_d,y / k (k: the nominal stiffness of the arm's compliance in series with
   the table; the depth that would give f_d,y if the nominal model were right);
2. dwell ``dwell_s`` (the contact settles);
3. the primitive, with the contact point c = (x₀ + l₀·sin θ₀, 0) fixed on the surface:
   * S (SLIDING, tip sticks): g moves along the rod towards c, r = c − g shrinking from l₀ to l_d
     at |ẏ_d|;
   * P1 (PIVOTING, x fixed): g moves down from l₀·cos θ₀ to l₀·cos θ_d at |ẏ_d|;
   * P2 / P1+2's first phase (SLIDING sideways with l fixed): g on the circle about c,
     g = c − l₀·(sin θ, −cos θ), at the sideways speed |ẋ_d| until θ reaches the goal (P2) or the
     switch angle (P1+2), then P1 to θ_d;
4. hold.

The preload δ stays on every point of the path (the gripper is commanded δ below the nominal
contact), so the commanded force is nominally f_d,y everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .primitives import Primitive, default_params

#: Nominal series stiffness of the simulated arm's Cartesian compliance (1000 N/m) and the
#: rod–table contact (5000 N/m): 1 / (1/1000 + 1/5000) [N/m].
NOMINAL_CONTACT_STIFFNESS_N_PER_M = 1.0 / (1.0 / 1000.0 + 1.0 / 5000.0)


@dataclass(frozen=True)
class OpenLoopPlan:
    """A piecewise-linear gripping-point path in the task frame.

    Fields: ``times_s`` [s] (from the start
    of the approach) and ``points_m`` (N × 2: x, y [m]); ``grip_n`` [N] held throughout;
    ``motion_start_s``: when the primitive's motion begins; ``end_s``: end of the final hold.
    """

    times_s: np.ndarray
    points_m: np.ndarray
    grip_n: float
    motion_start_s: float
    end_s: float

    def at(self, t_s: float) -> np.ndarray:
        """Return the commanded gripping point (x, y) [m] at ``t_s`` [s] (held outside)."""
        t = min(max(t_s, self.times_s[0]), self.times_s[-1])
        return np.array(
            [
                np.interp(t, self.times_s, self.points_m[:, 0]),
                np.interp(t, self.times_s, self.points_m[:, 1]),
            ]
        )


def _segment(points: list, times: list, target: np.ndarray, speed: float, steps: int = 1) -> None:
    start = points[-1]
    length = float(np.linalg.norm(target - start))
    duration = length / speed if speed > 0 else 0.0
    for k in range(1, steps + 1):
        points.append(start + (target - start) * k / steps)
        times.append(times[-1] + duration / steps)


def plan_open_loop(
    primitive: str,
    start_xy_m: tuple[float, float],
    nominal_l_m: float,
    nominal_theta_rad: float,
    goal_l_m: float | None,
    goal_theta_rad: float | None,
    *,
    stiffness_n_per_m: float = NOMINAL_CONTACT_STIFFNESS_N_PER_M,
    dwell_s: float = 0.5,
    hold_s: float = 1.0,
    arc_steps: int = 60,
) -> OpenLoopPlan:
    """Plan the open-loop path.

    The path for ``primitive`` (S, P1, P2, P1+2) from the gripping point
    ``start_xy_m`` (task frame) and the nominal rod state, to the goal (a None goal variable
    keeps its nominal start value).
    """
    prim = Primitive(primitive)
    params = default_params(prim)
    l0, th0 = float(nominal_l_m), float(nominal_theta_rad)
    l_d = l0 if goal_l_m is None else float(goal_l_m)
    th_d = th0 if goal_theta_rad is None else float(goal_theta_rad)
    if not (l0 > 0 and l_d > 0 and abs(th0) < math.pi / 2 and abs(th_d) < math.pi / 2):
        raise ValueError(
            f"open-loop plan: bad nominal state or goal (l₀ {l0}, θ₀ {th0}, l_d {l_d}, θ_d {th_d})"
        )
    delta = params.f_d_y_n / stiffness_n_per_m
    x0, y0 = float(start_xy_m[0]), float(start_xy_m[1])
    c_x = x0 + l0 * math.sin(th0)  # the nominal contact point, fixed on the surface (hand map)
    v_y = abs(params.y_dot_d_m_per_s)
    points = [np.array([x0, y0])]
    times = [0.0]
    _segment(points, times, np.array([x0, l0 * math.cos(th0) - delta]), v_y)  # 1. approach
    points.append(points[-1].copy())
    times.append(times[-1] + dwell_s)  # 2. dwell
    motion_start = times[-1]

    def on_circle(theta: float, length: float) -> np.ndarray:
        return np.array([c_x - length * math.sin(theta), length * math.cos(theta) - delta])

    if prim is Primitive.S:  # 3. S
        _segment(points, times, on_circle(th0, l_d), v_y)
    else:
        if prim in (Primitive.P2, Primitive.P1_2):
            # P2 through θ = 0 on the circle about c at the sideways speed, to the goal (P2) or the
            # switch angle on the goal's side (P1+2)
            switch = (
                th_d
                if prim is Primitive.P2
                else math.copysign(min(params.switch_angle_rad, abs(th_d)), th_d)
            )
            v_x = max(params.x_dot_d_m_per_s, 1e-4)
            for k in range(1, arc_steps + 1):
                th_k = th0 + (switch - th0) * k / arc_steps
                _segment(points, times, on_circle(th_k, l0), v_x * 1.0)
                # the sideways speed sets the pace: scale the segment's time to its x extent
                dx = abs(points[-1][0] - points[-2][0])
                dy = abs(points[-1][1] - points[-2][1])
                times[-1] = times[-2] + max(dx / v_x, dy / v_y)
        if prim in (Primitive.P1, Primitive.P1_2):
            # P1: x fixed, down to the goal's height; the tip slides out along the surface
            _segment(points, times, np.array([points[-1][0], l0 * math.cos(th_d) - delta]), v_y)
    points.append(points[-1].copy())
    times.append(times[-1] + hold_s)  # 4. hold
    return OpenLoopPlan(np.array(times), np.array(points), params.n_min_n, motion_start, times[-1])
