"""Grasp (gripping-force) controller (thesis 4.13–4.23).

The grip is a brake. The admittance controller ties the gripper's descent to the surface
reaction, ẏ_r = ẏ_d·(1 − f_y/f_d,y). The grasp controller picks the reaction f_r,y at which
that descent follows the exponential height trajectory ẏ = β·(ȳ_d − y) (4.15–4.18), with
ȳ_d = g(l_d, θ_d) (4.16, 4.20) the height at which the rod is in the goal state, so the motion
stops (s = 0) just as the goal is reached:

    f_r,y = f_d,y·(1 − β·(ȳ_d − y)/ẏ_d),  clamped to [0, f_d,y]             (4.19)

and a PI controller on e_f = f_r,y − f_y sets the grip (4.21–4.23):

    N = K_p·e_f + K_i·∫e_f dt,  clamped to [N_min, N_max].

Sign check with f_y ≥ 0 the surface reaction: f_y < f_r,y means the rod yields too easily
and the gripper descends faster than the trajectory, so the grip must rise: e_f > 0 → N up,
the thesis's sign.

A pivot that lifts the gripping point (P2 turning |θ| towards 0: core.primitives.
PivotHeightTarget) inverts the causality: a looser grip lets the rod turn and push the gripper
up faster. The admittance rises at the trajectory's rate at the same reaction, f_r,y from
(4.19), now above f_d,y (clamped to [f_d,y, 2·f_d,y], the descent's range mirrored: the rise
rate at most |ẏ_d|), and the error's sign turns: e_f = f_y − f_r,y (below the trajectory, the
grip falls; past the goal height, f_r,y = f_d,y brakes as in the descent).

The integral is kept as the integral term u_i = K_i·∫e_f [N], started at N_0 (thesis: N_0 =
N_max, a rigid grasp). Anti-windup by conditional integration: while the output is saturated
the integral moves only up to the saturation's edge (u_p + u_i = the limit), not into it, and
u_i stays within [N_min, N_max].
"""
from __future__ import annotations

from dataclasses import dataclass

from . import _checks


@dataclass(frozen=True)
class GraspParams:
    """Set points, gains and grip range of :class:`GraspController`.

    f_d_y_n: desired reaction f_d,y > 0 [N]; y_dot_d_m_per_s: approach velocity ẏ_d < 0 [m/s]
    (the admittance controller's); beta_per_s: decay β > 0 [1/s] of the height trajectory;
    k_p_n_per_n: K_p ≥ 0 [N/N]; k_i_per_s: K_i ≥ 0 [N/(N·s)]; n_min_n, n_max_n: grip range [N];
    n_0_n: initial grip [N] (None: N_max, the thesis's rigid start).
    Defaults: Table 5.1, P1.
    """

    f_d_y_n: float = 0.75
    y_dot_d_m_per_s: float = -0.02
    beta_per_s: float = 0.75
    k_p_n_per_n: float = 300.0
    k_i_per_s: float = 750.0
    n_min_n: float = 5.0
    n_max_n: float = 120.0
    n_0_n: float | None = None

    def __post_init__(self) -> None:
        _checks.positive("f_d_y_n", self.f_d_y_n, "N")
        v = _checks.finite("y_dot_d_m_per_s", self.y_dot_d_m_per_s, "m/s")
        if v >= 0.0:
            raise ValueError(f"y_dot_d_m_per_s must be < 0 [m/s] (towards the surface), got {v}")
        _checks.positive("beta_per_s", self.beta_per_s, "1/s")
        _checks.non_negative("k_p_n_per_n", self.k_p_n_per_n, "N/N")
        _checks.non_negative("k_i_per_s", self.k_i_per_s, "1/s")
        lo = _checks.non_negative("n_min_n", self.n_min_n, "N")
        hi = _checks.finite("n_max_n", self.n_max_n, "N")
        if hi <= lo:
            raise ValueError(f"n_max_n ({hi} N) must be > n_min_n ({lo} N)")
        if self.n_0_n is not None:
            n0 = _checks.finite("n_0_n", self.n_0_n, "N")
            if not lo <= n0 <= hi:
                raise ValueError(
                    f"n_0_n ({n0} N) must lie in [n_min_n, n_max_n] = [{lo}, {hi}] N")

    @property
    def initial_grip_n(self) -> float:
        return self.n_max_n if self.n_0_n is None else self.n_0_n


def reference_force(
    f_d_y_n: float, beta_per_s: float, y_dot_d_m_per_s: float, goal_height_m: float,
    height_m: float, rising: bool = False,
) -> float:
    """Return the reference reaction f_r,y [N] (4.18–4.19), clamped to [0, f_d,y].

    Heights [m] of the goal ȳ_d and of the gripping point y, β [1/s], ẏ_d < 0 [m/s];
    ``rising``: the way to the goal lifts the gripping point, clamped to [f_d,y, 2·f_d,y]
    (module docstring).
    """
    f_d = _checks.positive("f_d_y_n", f_d_y_n, "N")
    beta = _checks.positive("beta_per_s", beta_per_s, "1/s")
    v_d = _checks.finite("y_dot_d_m_per_s", y_dot_d_m_per_s, "m/s")
    if v_d == 0.0:
        raise ValueError("y_dot_d_m_per_s must be non-zero [m/s]")
    e_y = (_checks.finite("goal_height_m", goal_height_m, "m")
           - _checks.finite("height_m", height_m, "m"))
    f_r = f_d * (1.0 - beta * e_y / v_d)  # (4.19)
    if rising:
        return min(max(f_r, f_d), 2.0 * f_d)
    return min(max(f_r, 0.0), f_d)


@dataclass(frozen=True)
class GraspOutput:
    """The output of one :meth:`GraspController.step`.

    grip_force_n N [N] to command; reference_force_n f_r,y [N]; force_error_n e_f [N];
    desired_height_rate_m_per_s β·(ȳ_d − y) [m/s] (None while holding); saturated: N at a
    bound; holding: N_max held because no estimate/goal was given.
    """

    grip_force_n: float
    reference_force_n: float | None
    force_error_n: float | None
    desired_height_rate_m_per_s: float | None
    saturated: bool
    holding: bool


class GraspController:
    """PI gripping-force controller following the reference reaction (4.19–4.23)."""

    def __init__(self, params: GraspParams) -> None:
        self.params = params
        self._u_i = params.initial_grip_n
        self._last = params.initial_grip_n

    @property
    def grip_force_n(self) -> float:
        """The last commanded grip [N] (N_0 before the first step)."""
        return self._last

    def reset(self) -> None:
        """Back to the start: integral term at N_0."""
        self._u_i = self.params.initial_grip_n
        self._last = self.params.initial_grip_n

    def _hold_output(self) -> GraspOutput:
        self._u_i = self.params.n_max_n
        self._last = self.params.n_max_n
        return GraspOutput(self.params.n_max_n, None, None, None, True, True)

    def step(
        self,
        dt_s: float,
        f_y_n: float,
        height_m: float,
        goal_height_m: float | None,
        rising: bool = False,
    ) -> GraspOutput:
        """One period ``dt_s`` [s] (50 Hz in the thesis).

        f_y_n: surface reaction [N] (filtered); height_m: gripping point's height y above the
        surface [m] (in contact y = g(l̂, θ̂) = −r_y, 4.20); goal_height_m: ȳ_d = g(l_d, θ_d) [m]
        (4.16), or None when there is no valid estimate/goal — then N_max is held; ``rising``:
        the way to ȳ_d lifts the gripping point (module docstring).
        """
        dt = _checks.positive("dt_s", dt_s, "s")
        f_y = _checks.finite("f_y_n", f_y_n, "N")
        y = _checks.finite("height_m", height_m, "m")
        if goal_height_m is None:
            return self._hold_output()
        y_goal = _checks.finite("goal_height_m", goal_height_m, "m")
        p = self.params

        f_r = reference_force(p.f_d_y_n, p.beta_per_s, p.y_dot_d_m_per_s, y_goal, y,
                              rising)  # (4.19)
        e_f = f_y - f_r if rising else f_r - f_y  # (4.22): > 0 raises the grip
        u_p = p.k_p_n_per_n * e_f
        u_i = self._u_i + p.k_i_per_s * e_f * dt  # (4.23), as the integral term
        u_i = min(max(u_i, p.n_min_n), p.n_max_n)
        n_unsat = u_p + u_i  # (4.21)
        # Conditional integration: do not integrate further into a saturation, but up to its
        # edge. Freezing u_i at the last unsaturated step instead left the grip up to one
        # step's K_i·|e_f|·dt above the limit for as long as e_f stayed: S at e_f = −3.9 N held
        # 2.15 N where N_min is 1 N (15·3.9·0.02 = 1.2 N), and with high fingertip friction
        # the rod could not slide (2·μ_g·N > f_d,y).
        if n_unsat > p.n_max_n and e_f > 0.0:
            u_i = max(self._u_i, min(u_i, p.n_max_n - u_p))
            n_unsat = u_p + u_i
        elif n_unsat < p.n_min_n and e_f < 0.0:
            u_i = min(self._u_i, max(u_i, p.n_min_n - u_p))
            n_unsat = u_p + u_i
        n = min(max(n_unsat, p.n_min_n), p.n_max_n)
        self._u_i, self._last = u_i, n
        rate = p.beta_per_s * (y_goal - y)  # (4.18)
        return GraspOutput(n, f_r, e_f, rate, n != n_unsat, False)
