"""G's part of the task plan: the lift before a turn, the touch after it, when a touch ends G.

A mixin of :class:`~prehensile_push.core.task_plan.TaskPlan` (its state and ``_end``), cut out
to keep the phase machine's file small; the gravity rules themselves live in core/gravity.py.
"""
from __future__ import annotations

import math
from dataclasses import replace

from .estimator import ProcessModel
from .gravity import TurnAwayWatch, turned_away_in_contact
from .planning import PlanStep
from .primitives import Primitive, default_params, process_model_for
from .task_params import DONE, ESTIMATING, FAILED, HOLD, SetPoint, TaskPlanParams


class GravityRounds:
    """G's lift, touch and acceptance, on the TaskPlan's state."""

    def _touch_after_gravity(self) -> SetPoint:
        """After a G turn: lower the rod onto the surface and estimate in contact again."""
        self.gravity_round += 1
        self.gravity_turning = False
        # a sequence keeps the steps run so far (the status shows them; update re-joins them)
        self._ran = self.plan[:self.step_index + 1]
        self.phase, self.plan, self.step_index = ESTIMATING, [], 0
        self._converged_since_ns = None
        self.process_model = ProcessModel.STATIC
        return HOLD

    def _touch_after_away(self, why: str, params: TaskPlanParams) -> SetPoint:
        """Lower the rod after a sequence's G turn went away from θ_d, to measure θ in contact.

        The brake has clamped the grip; the touch tells a rod held below its centre of mass
        (G left out of the plans from then on) from the off-surface estimate's error
        (:meth:`_confirm_away`), and the plan after it goes on from where the rod is. It
        presses no harder than the first estimate's moment about the grasp, f·l·|sin θ₀|, at
        any angle: measured, the G touch's 2 N on a rod that had gone to −61° pivoted it in the
        120 N grasp to −82° (beyond the cone a push raises |θ|: P1), the gripper down to the
        minimum clearance.
        """
        self._away_from_rad = theta0 = self._step_start[1]
        first = default_params(Primitive(params.estimation_primitive)).f_d_y_n  # (auto's)
        self._away_press_n = first * max(abs(math.sin(theta0)), 0.2)
        self.reason = why
        return self._touch_after_gravity()

    def _confirm_away(self, theta_hat: float) -> None:
        """At the touch after a turn that went away: keep why G cannot work, if it did.

        Confirmed in contact: held below the centre of mass. Not confirmed twice: G's
        off-surface estimate cannot steer it in this grasp (measured: retried after each
        unconfirmed stop, three such sequences ran into the 150 s timeout in G turns).
        """
        if self._away_from_rad is None:
            return
        before, self._away_from_rad, self._away_press_n = self._away_from_rad, None, None
        self._away_stops += 1
        problem = turned_away_in_contact(before, theta_hat)
        if problem is None and self._away_stops >= 2:
            deg = math.degrees
            problem = (f"G's turns went away from θ_d {self._away_stops} times on the "
                       f"off-surface estimate, not confirmed in contact (θ̂ {deg(before):.1f}° → "
                       f"{deg(theta_hat):.1f}° the last time): G's off-surface estimate cannot "
                       "steer it in this grasp")
        self.gravity_problem = self.gravity_problem or problem

    def _away_found_no_surface(self, params: TaskPlanParams) -> str:
        """Why the task ends when the touch after a turn away reached the minimum clearance.

        No contact down to the clearance h means the tip lies less than h below the gripping
        point, |θ| > acos(h/l̂), past where the turn began: the rod fell away from hanging
        (measured: from −40° to −82°, caught late, its θ̂ read with k at its prior).
        """
        l_m, theta0 = self._step_start[0], self._away_from_rad
        self.plan = list(self._ran)  # the steps run stay in the status
        flat = math.acos(min(1.0, params.min_clearance_m / l_m))
        deg = math.degrees
        self.gravity_problem = (
            f"the touch after the turn found no surface above the minimum clearance "
            f"({params.min_clearance_m * 100:.1f} cm): |θ| > {deg(flat):.0f}° at l̂ = "
            f"{l_m * 100:.1f} cm, from θ̂ = {deg(theta0):.1f}° before the turn, so the rod fell "
            "away from hanging: it is held below its centre of mass")
        return f"re-planned after G: {self.gravity_problem}; stopped, the grip clamped"

    def _touch_params(self, params: TaskPlanParams) -> TaskPlanParams:
        """Return the settings to plan with after a G touch.

        The accepted part of the θ tolerance, so that a θ̂ the touch did not accept is planned
        another turn (not "already there"); in a sequence the settings as they are.
        """
        if not self.gravity_round or self.goal is None or self.goal[1] is None \
                or params.sequencing(self.goal):
            return params
        return replace(params, tolerance_theta_rad=params.gravity_accept_fraction
                       * params.tolerance_theta_rad)  # (its other settings as they are)

    def _after_gravity_touch(self, l_hat: float, theta_hat: float,
                             params: TaskPlanParams) -> SetPoint | None:
        """End the task when the touch found the goal (or no turns are left); None: plan again.

        In a sequence the plan after the touch tells whether G is still needed (update). θ̂
        within the tolerance but outside ``gravity_accept_fraction`` of it is turned again
        while a turn can still bring it closer (:meth:`_gravity_accepts`).
        """
        l_d, theta_d = self.goal
        rounds = f"{self.gravity_round} G turn{'s' if self.gravity_round > 1 else ''}"
        if self._gravity_accepts(theta_hat, params) and (
                l_d is None or abs(l_hat - l_d) <= params.tolerance_l_m):
            return self._end(DONE, f"goal reached (measured in contact after {rounds})")
        if self.gravity_round >= params.gravity_rounds and not params.sequencing(self.goal):
            return self._end(FAILED, f"G: θ̂ = {math.degrees(theta_hat):.2f}° in contact, "
                                     f"{math.degrees(abs(theta_hat - theta_d)):.2f}° from θ_d "
                                     f"after {rounds}")
        return None

    def _gravity_accepts(self, theta_hat: float, params: TaskPlanParams) -> bool:
        """Return whether the touch's θ̂ ends G.

        Within the accepted part of the tolerance, or within the tolerance where no further turn
        can bring it closer (turns used up; θ̂ at or past θ_d, which G, turning only towards
        hanging, cannot undo).
        """
        theta_d = self.goal[1]
        if theta_d is None:
            return True
        error = abs(theta_hat - theta_d)
        tolerance = params.tolerance_theta_rad
        if error <= params.gravity_accept_fraction * tolerance:
            return True
        can_turn_closer = theta_hat * theta_d > 0.0 and abs(theta_hat) > abs(theta_d) \
            and self.gravity_round < params.gravity_rounds
        return error <= tolerance and not can_turn_closer

    def _lift(self, step: PlanStep, params: TaskPlanParams, l_hat: float, height_m: float,
              now_ns: int) -> SetPoint:
        """G's first part: lift until the tip will clear the surface at θ_d, then turn.

        The grasp stays rigid (the grasp controller holds N_max while ẏ_d > 0); no stall
        counting while lifting (θ does not move on purpose).
        """
        self._progress_ref = None
        start_theta = self._step_start[1]
        tip_below_m = l_hat * max(math.cos(step.theta_goal_rad), math.cos(start_theta))
        if height_m >= tip_below_m + params.gravity_clearance_m or self._lifted_ns is not None:
            if self._lifted_ns is None:
                self._lifted_ns = now_ns
            if (now_ns - self._lifted_ns) * 1e-9 >= params.gravity_settle_s:
                self.gravity_turning = True
                self.process_model = process_model_for(Primitive.G, True)
            return HOLD
        self.process_model = process_model_for(Primitive.G, False)
        return SetPoint(0.0, params.gravity_lift_m_per_s, 0.0)

    def _turned_away(self, step: PlanStep, theta_hat: float, now_ns: int,
                     params: TaskPlanParams) -> str | None:
        """Return why the running G turn ends as a failure: it went away from θ_d (else None)."""
        if self._away is None:
            self._away = TurnAwayWatch(params.gravity_away_band_rad)
        if not self._away.update(now_ns * 1e-9, theta_hat, step.theta_goal_rad):
            return None
        deg = math.degrees
        return (f"G: the rod turned away from θ_d (θ̂ {deg(self._away.start_rad):.1f}° → "
                f"{deg(theta_hat):.1f}°, θ_d {deg(step.theta_goal_rad):.1f}°), as a rod held "
                "below its centre of mass turns under its weight (or the off-surface estimate "
                "erred that far): stopped, the grip clamped")
