"""Running one step of the task plan: its set point, its progress, a harder push on a stall.

A mixin of :class:`~prehensile_push.core.task_plan.TaskPlan` (its state), cut out to keep the
phase machine's file small; the primitives' own rules live in core/primitives.py.
"""
from __future__ import annotations

from .geometry import height_map
from .planning import PlanStep
from .primitives import (
    MOVES_L, Primitive, Progress, check_progress, default_params, process_model_for,
    sideways_velocity,
)
from .task_params import HOLD, SetPoint, TaskPlanParams


class StepRunning:
    """The running step's set point and progress, on the TaskPlan's state."""

    def _can_push_harder(self, step: PlanStep, params: TaskPlanParams) -> bool:
        in_p1 = step.primitive is Primitive.P1 or (step.primitive is Primitive.P1_2
                                                   and self.p1_phase)
        return in_p1 and params.stall_push_after_s > 0.0 \
            and self.push_scale < params.stall_push_max_factor

    def _push_on_stall(self, step: PlanStep, params: TaskPlanParams, l_hat: float,
                       height_m: float, now_ns: int) -> None:
        """Raise P1's push when the gripping point has not descended for a while.

        Only above the goal's height g(l̂, θ_d) (4.16) by 4 × the descent: at the goal the grip
        holds the rod still on purpose (the brake, with or without the estimate's stop).
        """
        above_goal = height_m - height_map(l_hat, step.theta_goal_rad) \
            > 4.0 * params.stall_push_descent_m
        if not above_goal or not self._can_push_harder(step, params):
            self._push_ref = None
            return
        ref = self._push_ref
        if ref is None or ref[0] - height_m > params.stall_push_descent_m:
            self._push_ref = (height_m, now_ns)
        elif (now_ns - ref[1]) * 1e-9 >= params.stall_push_after_s:
            self.push_scale = min(self.push_scale * params.stall_push_factor,
                                  params.stall_push_max_factor)
            self._push_ref = (height_m, now_ns)

    def _command(self, step: PlanStep, params: TaskPlanParams, theta_hat: float) -> SetPoint:
        """Return the running step's set point (Table 5.1; P1+2's switch; P2's speed)."""
        primitive = default_params(step.primitive)
        x_dot_d = 0.0
        if self.switch is not None:
            x_dot_d = self.switch.update(theta_hat)
        elif step.primitive is Primitive.P2:
            x_dot_d = sideways_velocity(theta_hat, step.theta_goal_rad, primitive.x_dot_d_m_per_s)
        elif step.primitive is Primitive.S:
            x_dot_d = self._x_rate  # along the rod (core/slide.py); 0: the thesis's ẋ_d
        if step.primitive is Primitive.G:  # turning: the arm holds, the grasp brakes the rod
            self.process_model = process_model_for(Primitive.G, True)
            return HOLD
        if step.primitive is Primitive.GS:  # the grasp lets the rod slide, the arm rises
            self.process_model = process_model_for(Primitive.GS)
            elapsed_s = (self._last_ns - (self._step_start_ns or self._last_ns)) * 1e-9
            # along the rod as estimated in contact at the start (not θ̂'s noise of each step)
            return SetPoint(*params.gravity_slide.set_point(elapsed_s, self._step_start[1]))
        self.process_model = process_model_for(step.primitive, self.p1_phase, theta_hat,
                                               params.surface_mu)
        return SetPoint(x_dot_d, primitive.y_dot_d_m_per_s, primitive.f_d_y_n * self.push_scale)

    def _progress(self, step: PlanStep, l_hat: float, theta_hat: float, now_ns: int,
                  params: TaskPlanParams) -> Progress:
        """REACHED within the stop tolerance, or within the goal's once the variable settled.

        OVERSHOOT only when past the goal by more than the goal's tolerance.
        """
        sliding = step.primitive.value in MOVES_L
        tolerance = params.tolerance_l_m if sliding else params.tolerance_theta_rad
        stop = params.stop_tolerance_l_m if sliding else params.stop_tolerance_theta_rad
        goal = (step.l_goal_m, step.theta_goal_rad)
        progress = check_progress(step.primitive, self._step_start, goal, (l_hat, theta_hat),
                                  stop, stop)
        error = abs((l_hat - step.l_goal_m) if sliding else (theta_hat - step.theta_goal_rad))
        if progress is Progress.OVERSHOOT and error <= tolerance:
            return Progress.REACHED
        value = l_hat if sliding else theta_hat
        if self._settle_ref is None or abs(value - self._settle_ref[0]) > 0.1 * tolerance:
            self._settle_ref = (value, now_ns)
        elif error <= tolerance and (now_ns - self._settle_ref[1]) * 1e-9 >= params.settle_s:
            return Progress.REACHED
        return progress
