"""Running one step of the task plan: its set point, its progress, a harder push on a stall.

A mixin of :class:`~prehensile_push.core.task_plan.TaskPlan` (its state), cut out to keep the
phase machine's file small; the primitives' own rules live in core/primitives.py.
"""
from __future__ import annotations

import math

from .geometry import angle_from_height_change, height_map
from .planning import PlanStep
from .primitives import (
    MOVES_L, Primitive, Progress, check_progress, default_params, friction_cone_rad,
    process_model_for, sideways_velocity,
)
from .task_params import HOLD, SetPoint, TaskPlanParams

#: the height's reading of θ counts only this far [rad] past θ̂ (its error: l̂'s and the
#: contact's compliance, ≈ 1° at 20°)
PIVOT_READING_MARGIN_RAD = math.radians(2.0)
#: P2 turned the rod away: |θ| by the height this far [rad] past the start (and beyond α),
#: and the gripping point this much lower [m]: the stall push's 3 N alone lowered it 2 mm
#: (the contact's compliance; measured: a rod still at 8.8° read as 11° from θ̂₀ = 6.5°)
TURNED_AWAY_RAD = math.radians(5.0)
TURNED_AWAY_DROP_M = 0.005
#: S turned the rod out of the friction cone: |θ̂| this far [rad] beyond α and past S's start
#: (S holds θ within ≈ 1° of its start while the tip sticks; measured: a rod G left at −13.7°
#: against α = 11.6° pivoted to −84° in 9 s of S's 4 N push, which then ran 30 s more)
SLIDE_LEFT_CONE_RAD = math.radians(5.0)


class StepRunning:
    """The running step's set point and progress, on the TaskPlan's state."""

    def _push_direction(self, step: PlanStep, params: TaskPlanParams, theta_hat: float) -> int:
        """How the gripping point moves while the running pivot turns the rod (0: no push rule).

        −1, it descends: P1 (alone or P1+2's P1 phase) raises |θ| and h = l·cos θ falls. +1, it
        rises: P2 (alone or P1+2's P2 phase) turning |θ| down towards 0 with the tip stuck, from
        half the cone's angle α on (nearer 0 the rise, ẋ_d·tan|θ|, is too small to tell a stall,
        and P2's torque there is large).
        """
        if step.primitive is Primitive.P1 or (step.primitive is Primitive.P1_2 and self.p1_phase):
            return -1
        if step.primitive not in (Primitive.P2, Primitive.P1_2) or self._step_start is None:
            return 0
        start, goal = self._step_start[1], step.theta_goal_rad
        towards_zero = theta_hat * start > 0.0 and (goal * start <= 0.0
                                                    or abs(goal) < abs(theta_hat))
        away_from_goal = abs(theta_hat - goal) > 2.0 * params.tolerance_theta_rad
        half_cone = 0.5 * friction_cone_rad(params.surface_mu)
        return 1 if towards_zero and away_from_goal and abs(theta_hat) >= half_cone else 0

    def _past_zero(self, step: PlanStep, theta_hat: float) -> bool:
        """Whether P2 (or P1+2's P2 phase) has turned the rod through 0 from its start."""
        return step.primitive in (Primitive.P2, Primitive.P1_2) and not self.p1_phase \
            and self._step_start is not None and theta_hat * self._step_start[1] <= 0.0

    def _can_push_harder(self, step: PlanStep, params: TaskPlanParams,
                         theta_hat: float) -> bool:
        return self._push_direction(step, params, theta_hat) != 0 \
            and params.stall_push_after_s > 0.0 \
            and self._push_factor() < params.stall_push_max_factor

    def _push_factor(self) -> float:
        """× the running step's f_d,y: the stall's push or the short grasp's, the larger."""
        return max(self.push_scale, self.short_grasp_scale)

    def _note_grasp_length(self, step: PlanStep, params: TaskPlanParams) -> None:
        """Keep P2's push at the moment about the grasp it has at the thesis's grasp length.

        The table's friction moment about the gripping point, μ_s·f_y·l·cos θ, turns the rod
        against the grip's torsion at N_min, which does not shrink with l (TaskPlanParams
        ``pivot_reference_l_m``). Only in P2 (alone or P1+2's P2 phase): P1's push has its own
        stall rule, read on the height, which falls fast beyond the cone. l̂ is the step's
        start's: l is held in a pivot, and each update's l̂ carries its noise.
        """
        p2_phase = step.primitive is Primitive.P2 \
            or (step.primitive is Primitive.P1_2 and not self.p1_phase)
        l_hat = self._step_start[0] if self._step_start is not None else 0.0
        if not p2_phase or params.pivot_reference_l_m <= 0.0 or l_hat <= 0.0:
            self.short_grasp_scale = 1.0
            return
        self.short_grasp_scale = min(max(1.0, params.pivot_reference_l_m / l_hat),
                                     params.stall_push_max_factor)

    def _push_on_stall(self, step: PlanStep, params: TaskPlanParams, l_hat: float,
                       theta_hat: float, height_m: float, now_ns: int) -> None:
        """Raise a pivot's push when the gripping point has not moved as the turn moves it.

        Near the friction cone's edge neither pivot's torque about the grasp is large (METHOD.md:
        P1's l·f_y·(sin|θ| − μ_s·cos θ), P2's l·f_y·(μ_s·cos θ − sin|θ|) against the grip's
        torsional limit at N_min); both grow with f_y, the limit does not. P1 lowers the gripping
        point (:meth:`_push_direction`), only above the goal's height g(l̂, θ_d) (4.16) by 4 × the
        descent: at the goal the grip holds the rod still on purpose. P2 raises it while |θ|
        falls; a tip that slides instead leaves it level (measured: 30 s at 9° with α = 11°, the
        gripper 15 cm along, θ̂ wandering 1–10°).
        """
        direction = self._push_direction(step, params, theta_hat)
        if direction == 0 and self._past_zero(step, theta_hat):
            # through 0 P2's torque is large again; a harder push would only speed the rod's
            # jump beyond the cone's far edge, which the estimate already trails (measured: θ̂
            # −9° with the rod at −52° at 1.5 × f_d,y, contact down to 0.07 N)
            self.push_scale, self._push_ref = 1.0, None
        above_goal = direction > 0 or height_m - height_map(l_hat, step.theta_goal_rad) \
            > 4.0 * params.stall_push_descent_m
        if not above_goal or not self._can_push_harder(step, params, theta_hat):
            self._push_ref = None
            return
        ref = self._push_ref
        if ref is None or direction * (height_m - ref[0]) > params.stall_push_descent_m:
            self._push_ref = (height_m, now_ns)
        elif (now_ns - ref[1]) * 1e-9 >= params.stall_push_after_s:
            self.push_scale = min(self._push_factor() * params.stall_push_factor,
                                  params.stall_push_max_factor)
            self._push_ref = (height_m, now_ns)

    def _note_height_and_side(self, step: PlanStep, theta_hat: float, height_m: float) -> None:
        """Keep the step's first gripping-point height and whether θ̂ has passed 0 (latched)."""
        if self._start_height_m is None:
            self._start_height_m = height_m
        if self._past_zero(step, theta_hat):
            self._crossed_zero = True

    def _pivot_reading(self, step: PlanStep, theta_hat: float, height_m: float) -> float:
        """Return θ [rad] for P1+2's switch and model: θ̂, or the height's if it is further on.

        Beyond the cone's far edge the rod jumps under the normal force, the tip sliding, faster
        than the estimate follows in the sliding model, which lets l̂ absorb the gripping
        point's descent (measured: θ̂ −5° → +1° with the rod −16° → −52°, the contact down to
        0.08 N; the switch at −30° never came and the rod overshot to −71°). With l fixed the
        descent itself tells |θ| (:func:`~prehensile_push.core.geometry.angle_from_height_change`
        from the step's start); it is read once θ̂ has been on the goal's side (through 0,
        or from a start on it).
        """
        if step.primitive is not Primitive.P1_2 or not self._reads_height():
            return theta_hat
        on_goal_side = self._crossed_zero or self._step_start[1] * step.theta_goal_rad > 0.0
        if not on_goal_side:
            return theta_hat
        by_height = self._angle_by_height(height_m)
        if by_height - PIVOT_READING_MARGIN_RAD <= abs(theta_hat):
            return theta_hat
        return math.copysign(by_height - PIVOT_READING_MARGIN_RAD, step.theta_goal_rad)

    def _reads_height(self) -> bool:
        """Whether the step has a start (θ̂₀ and a positive gripping-point height) to read from."""
        return self._step_start is not None and self._start_height_m is not None \
            and self._start_height_m > 0.0

    def _angle_by_height(self, height_m: float) -> float:
        """|θ| [rad] from the gripping point's height change since the step's start (4.20)."""
        return angle_from_height_change(self._step_start[1], self._start_height_m, height_m)

    def _turned_away_problem(self, step: PlanStep, params: TaskPlanParams, theta_hat: float,
                             height_m: float) -> str | None:
        """Why P2 (or P1+2's P2 phase) must stop: the rod pivots away on its start side.

        Pushed near the cone's edge (the stall push above) the rod can pass it on the side it
        started on, where the normal force turns it away from 0 as P1 does and nothing but G
        brings it back; the estimate, in the sliding model, does not see it (measured: from 9°
        at α = 9.9°, θ̂ 8–10° while the rod went to 70°). The gripping point's descent does:
        |θ| by the height (:func:`angle_from_height_change`) beyond the cone and 5° past the
        start, the gripping point 5 mm lower, before θ̂ has been on the other side of 0.
        """
        if step.primitive not in (Primitive.P2, Primitive.P1_2) or self.p1_phase \
                or not self._reads_height():
            return None
        start = self._step_start[1]
        if self._crossed_zero or (step.primitive is Primitive.P1_2
                                  and start * step.theta_goal_rad >= 0.0):
            return None  # (P1+2 from θ_d's side turns the rod away on purpose)
        by_height = self._angle_by_height(height_m)
        if by_height < max(abs(start) + TURNED_AWAY_RAD, friction_cone_rad(params.surface_mu)) \
                or self._start_height_m - height_m < TURNED_AWAY_DROP_M:
            return None
        return (f"{step.primitive.value} turned the rod away on its start side: the gripping "
                f"point fell {(self._start_height_m - height_m) * 1000:.0f} mm, |θ| ≈ "
                f"{math.degrees(by_height):.0f}° from {math.degrees(start):.1f}°, beyond the "
                f"friction cone (α = {math.degrees(friction_cone_rad(params.surface_mu)):.1f}°),"
                " where only G brings it back; stopped, the rod held")

    def _slide_left_cone_problem(self, step: PlanStep, params: TaskPlanParams,
                                 theta_hat: float) -> str | None:
        """Why S must stop: the push turned the rod out of the friction cone (None: it did not).

        S needs the tip stuck (|θ| < α, 4.1); beyond the cone the push pivots the rod under the
        normal force instead (P1's physics, 4.2), which no slide undoes.
        """
        if step.primitive is not Primitive.S or self._step_start is None:
            return None
        alpha = friction_cone_rad(params.surface_mu)
        start = self._step_start[1]
        if abs(theta_hat) < alpha + SLIDE_LEFT_CONE_RAD \
                or abs(theta_hat) - abs(start) < SLIDE_LEFT_CONE_RAD:
            return None
        return (f"S turned the rod out of the friction cone: θ̂ {math.degrees(start):.1f}° → "
                f"{math.degrees(theta_hat):.1f}°, beyond α = {math.degrees(alpha):.1f}°, where "
                "the tip cannot stick and the push pivots the rod; stopped, the rod held")

    def _command(self, step: PlanStep, params: TaskPlanParams, theta_hat: float,
                 height_m: float) -> SetPoint:
        """Return the running step's set point (Table 5.1; P1+2's switch; P2's speed)."""
        primitive = default_params(step.primitive)
        x_dot_d = 0.0
        theta_hat = self._pivot_reading(step, theta_hat, height_m)
        if self.switch is not None:
            in_p2 = not self.switch.in_p1
            x_dot_d = self.switch.update(theta_hat)
            if in_p2 and self.switch.in_p1:  # P1's push is its own (the thesis's 0.75 N first)
                self.push_scale, self.short_grasp_scale, self._push_ref = 1.0, 1.0, None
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
        return SetPoint(x_dot_d, primitive.y_dot_d_m_per_s,
                        primitive.f_d_y_n * self._push_factor())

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
