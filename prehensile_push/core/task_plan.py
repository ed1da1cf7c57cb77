"""The task plan (thesis 4.1): estimate, run the primitives, hold; the planner node's logic.

Phases: waiting (for a goal) → estimating (rigid grasp, descend along −ŷ with the primitive's
ẏ_d; the admittance stops at f_d,y; wait until σ < threshold for ``min_estimation_s``) →
executing (one primitive, or for ``auto`` the plan of :func:`plan_primitives`; with both l_d and
θ_d given, a sequence of :func:`~prehensile_push.core.sequencer.plan_sequence`, re-planned from the
new estimate after each primitive) → done | failed.
The plan holds (ẏ_d = 0: the admittance holds) when the goal is reached, when it is overshot
(failed, with the reason), at the minimum clearance, on a stall (no progress for
``stall_timeout_s``) and on its own timeout; an unreachable goal is refused with the reason
before anything moves.

Pure: the caller gives the time [ns], the estimate and the gripping point's height each step
and sends the returned :class:`SetPoint` on.
"""
from __future__ import annotations

import math

from .estimator import ProcessModel
from .gravity import TurnAwayWatch
from .planning import PlanStep, Unreachable, orientation_problem, plan_primitives, plan_single
from .primitives import MOVES_L, P12Switch, Primitive, Progress, default_params
from .sequencer import plan_task_sequence
from .slide import AlongRod
from .task_gravity import GravityRounds
from .task_params import (  # noqa: F401 (the phases: re-exported)
    DONE, ESTIMATING, EXECUTING, FAILED, HOLD, PRIMITIVE_CHOICES, WAITING, SetPoint,
    TaskPlanParams,
)
from .task_reestimate import Reestimation
from .task_step import StepRunning
#: The clock going back by more than this [ns] means its source restarted (not a reordering).
CLOCK_RESTART_NS = 1_000_000_000


class TaskPlan(GravityRounds, Reestimation, StepRunning):
    """The phase machine of the task; :meth:`update` once per planner step.

    G's lift, touch and acceptance come from a mixin (core/task_gravity.py), the re-estimations
    from another (core/task_reestimate.py), a step's set point and progress from a third
    (core/task_step.py).
    """

    def __init__(self, goal: tuple[float | None, float | None] | None = None) -> None:
        self.goal = goal  # (l_d [m] or None: free, θ_d [rad] or None: free)
        self._estimating_since_ns: int | None = None  # the estimation round's press clock
        self._phase = WAITING
        self.reason = ""
        self.plan: list[PlanStep] = []
        self.step_index = 0
        self.switch: P12Switch | None = None
        #: G: lifted clear, now turning under gravity (the estimator's gravity model)
        self.gravity_turning = False
        self.gravity_round = 0  # G turns made (each followed by a touch)
        self._lifted_ns: int | None = None  # when G's lift reached its height
        self.process_model = ProcessModel.STATIC
        self.start_ns: int | None = None
        self._converged_since_ns: int | None = None
        self._step_start: tuple[float, float] | None = None
        self._step_start_ns: int | None = None
        self._start_height_m: float | None = None  # the step's first gripping-point height [m]
        self._crossed_zero = False  # P2, P1+2: θ̂ has been on the other side of 0 from the start
        self._progress_ref: tuple[float, int] | None = None
        self._settle_ref: tuple[float, int] | None = None
        #: × the running step's f_d,y (raised on a pivot's stall, see TaskPlanParams)
        self.push_scale = 1.0
        #: × P2's f_d,y in a grasp shorter than the thesis's (TaskPlanParams pivot_reference_l_m)
        self.short_grasp_scale = 1.0
        self._push_ref: tuple[float, int] | None = None
        self._last_fresh_ns: int | None = None  # the last update with a fresh estimate
        self._last_ns: int | None = None  # the previous update's time
        self.reestimations = 0
        self._grasp_rad: float | None = None  # the grasp's orientation against the normal
        self._ran: list[PlanStep] = []  # a sequence's steps before its last G turn
        self._along_rod: AlongRod | None = None  # S's sideways motion (core/slide.py)
        self._x_rate = 0.0  # its rate for this update [m/s]
        self._variance_m2 = 0.0  # the latest estimate's l̂ variance (the sequencer's l band)
        self._away: TurnAwayWatch | None = None  # the running G turn's (core/gravity.py)
        #: why G cannot work in this grasp, measured in contact after a turn went away (None:
        #: not found); the sequencer leaves G out from then on
        self.gravity_problem: str | None = None
        self._away_from_rad: float | None = None  # θ̂ before a turn that went away
        self._away_press_n: float | None = None  # the touch's press after it [N]
        self._away_stops = 0  # G turns stopped as gone away, in this task
        #: a sequence's re-estimation after S runs (TaskPlanParams.reestimate_after_slide)
        self._after_slide = False

    # -- state for the status ----------------------------------------------------------------
    @property
    def phase(self) -> str:
        """Return the phase: waiting, estimating, executing, done or failed."""
        return self._phase

    @phase.setter
    def phase(self, value: str) -> None:
        if value == ESTIMATING and self._phase != ESTIMATING:
            self._estimating_since_ns = None  # each round starts at the full press
        self._phase = value

    @property
    def current_step(self) -> PlanStep | None:
        """The step being executed, or None."""
        if self.phase == EXECUTING and self.step_index < len(self.plan):
            return self.plan[self.step_index]
        return None

    def active_primitive(self, params: TaskPlanParams) -> Primitive:
        """Return the primitive whose set points apply: the step's, else the estimating one's."""
        step = self.current_step
        if step is not None:
            return step.primitive
        name = params.primitive
        return Primitive(params.estimation_primitive if name in ("auto", "none") else name)

    @property
    def p1_phase(self) -> bool:
        """Whether P1+2 has switched to its P1 phase."""
        return bool(self.switch and self.switch.in_p1)

    @property
    def sub_phase(self) -> str | None:
        """G's sub-phase (``lift`` | ``turn``) while G runs, else None."""
        step = self.current_step
        if step is None or step.primitive is not Primitive.G:
            return None
        return "turn" if self.gravity_turning else "lift"

    # -- inputs ------------------------------------------------------------------------------
    def set_goal(self, goal: tuple[float | None, float | None]) -> bool:
        """Take a new goal unless a task runs (False: ignored); after the end, run again."""
        if self.phase not in (WAITING, DONE, FAILED):
            return False
        self.goal = goal
        if self.phase != WAITING:  # from estimation again
            self.phase, self.reason, self.plan = ESTIMATING, "", []
        return True

    def update(self, now_ns: int, params: TaskPlanParams,
               state: tuple[float, float, float] | None, fresh: bool,
               height_m: float, gripper_vs_normal_rad: float | None = None) -> SetPoint:
        """One step at ``now_ns``: the set points, after any change of phase.

        ``state``: the estimate (l̂ [m], θ̂ [rad], σ [m²]) or None, ``fresh``: whether it is
        recent; ``height_m``: the gripping point's height above the surface;
        ``gripper_vs_normal_rad``: the grasp's orientation (TaskFrame.gripper_vs_normal_rad),
        checked against each planned primitive's (None: not checked).
        """
        if self.phase == WAITING:
            if self.goal is not None or params.primitive == "none":
                self.goal = self.goal or (None, None)
                self.phase, self.start_ns = ESTIMATING, now_ns
            return HOLD
        if self.phase in (DONE, FAILED):
            return HOLD
        if self.start_ns is None:
            self.start_ns = now_ns
        if self._last_ns is not None and now_ns < self._last_ns - CLOCK_RESTART_NS:
            self._time_jumped_back(now_ns)
            self._last_ns = now_ns
        self._last_ns = now_ns if self._last_ns is None else max(now_ns, self._last_ns)
        if (now_ns - self.start_ns) * 1e-9 > params.timeout_s:
            return self._end(FAILED, f"timeout after {params.timeout_s:.0f} s")
        if height_m < params.min_clearance_m + 1e-4:
            return self._end(FAILED, self._away_found_no_surface(params)
                             if self._away_from_rad is not None else
                             f"gripping point reached the minimum clearance "
                             f"({params.min_clearance_m * 100:.1f} cm above the surface)")
        if not fresh or state is None:
            return SetPoint(waiting_for="estimate")  # hold still (the grip holds N_max meanwhile)
        if self._last_fresh_ns is not None:
            self._after_gap(now_ns, params)
        self._last_fresh_ns = now_ns
        l_hat, theta_hat, variance = state
        self._variance_m2 = variance if math.isfinite(variance) else 0.0
        if self.phase == ESTIMATING:
            if self._estimating_since_ns is None:
                self._estimating_since_ns = now_ns
            converged = variance < params.sigma_threshold_m2
            self._converged_since_ns = (self._converged_since_ns or now_ns) if converged else None
            since_ns = self._converged_since_ns
            if not converged or (now_ns - since_ns) * 1e-9 < params.min_estimation_s:
                primitive = default_params(self.active_primitive(params))
                press = params.gravity_touch_force_n \
                    if self.gravity_round and not self._after_slide else primitive.f_d_y_n
                press = self._away_press_n or press  # after a turn away: gently (task_gravity)
                held_s = (now_ns - self._estimating_since_ns) * 1e-9
                if int(held_s / params.estimation_press_period_s) % 2:
                    press *= params.estimation_low_press_factor
                return SetPoint(0.0, primitive.y_dot_d_m_per_s, press)
            if params.primitive == "none":
                return self._end(DONE, "estimated")
            self._grasp_rad = gripper_vs_normal_rad
            after_slide, self._after_slide = self._after_slide, False
            if self.gravity_round and not after_slide:
                self._confirm_away(theta_hat)
                ended = self._after_gravity_touch(l_hat, theta_hat, params)
                if ended is not None:
                    return ended
            unreachable = self._make_plan(l_hat, theta_hat, params)
            if unreachable is not None:
                after_g = bool(self.gravity_round) and params.sequencing(self.goal)
                if after_g or after_slide:
                    self.plan = list(self._ran)  # the steps run stay in the status
                reason = "re-planned after S" if after_slide else \
                    "re-planned after G" if after_g else "goal unreachable"
                return self._end(FAILED, f"{reason}: {unreachable.reason}")
            if self.plan and self.plan[0].primitive is Primitive.G \
                    and self.gravity_round >= params.gravity_rounds:
                return self._end(FAILED, f"G: θ̂ = {math.degrees(theta_hat):.2f}° in contact "
                                         f"after {self.gravity_round} G turns, G still needed")
            if not self.plan:
                return self._end(DONE, "already at the goal")
            mismatch = next(filter(None, (  # each step's grasp (Table 5.1); a rule of primitives
                orientation_problem(step.primitive, gripper_vs_normal_rad,
                                    params.orientation_tolerance_rad)
                for step in self.plan)), None)
            if mismatch is not None:
                self.plan = []
                return self._end(FAILED, f"refused: {mismatch}")
            ran = self._ran if (self.gravity_round or after_slide) \
                and params.sequencing(self.goal) else []
            self.plan = ran + self.plan
            self.phase, self.step_index, self.reason = EXECUTING, len(ran), ""
            self._begin_step(l_hat, theta_hat)
        return self._execute(now_ns, params, l_hat, theta_hat, height_m)

    # -- the plan ----------------------------------------------------------------------------
    def _end(self, phase: str, reason: str) -> SetPoint:
        self.phase, self.reason = phase, reason
        self.process_model = ProcessModel.STATIC
        return HOLD

    def _make_plan(self, l_hat: float, theta_hat: float,
                   params: TaskPlanParams) -> Unreachable | None:
        """Plan from the estimate to the goal (a free variable keeps its estimate)."""
        l_d, theta_d = self.goal
        goal = (l_hat if l_d is None else l_d, theta_hat if theta_d is None else theta_d)
        planning = self._touch_params(params)
        if params.sequencing(self.goal):
            result = plan_task_sequence(params, (l_hat, theta_hat), goal, self._grasp_rad,
                                        l_sigma_m=math.sqrt(max(self._variance_m2, 0.0)),
                                        gravity_problem=self.gravity_problem)
        elif params.primitive == "auto":
            try:
                result = plan_primitives((l_hat, theta_hat), goal, params.surface_mu,
                                         l_tol_m=params.tolerance_l_m,
                                         theta_tol_rad=planning.tolerance_theta_rad,
                                         min_clearance_m=params.min_clearance_m,
                                         angle_margin_rad=params.cone_margin_rad,
                                         rod_weight_n=params.rod_weight_n,
                                         mu_grip_max=params.mu_grip_max,
                                         gripper_floor_n=params.gripper_floor_n)
            except ValueError as exc:
                result = Unreachable(str(exc))
        else:
            result = plan_single(Primitive(params.primitive), (l_hat, theta_hat), goal)
        if isinstance(result, Unreachable):
            return result
        self.plan = list(result.steps)
        part = params.gravity_first_fraction if self.gravity_round == 0 else (
            params.gravity_later_fraction if self.goal[1] is not None
            and abs(self.goal[1] - theta_hat) > 2.0 * params.tolerance_theta_rad else 1.0)
        if part < 1.0:
            # k unmeasured (first turn) or uncertain: aim part of the way; the touch after it
            # measures where the rod is and k
            self.plan = [PlanStep(s.primitive, s.l_goal_m,
                                  theta_hat + part * (s.theta_goal_rad - theta_hat))
                         if s.primitive is Primitive.G else s for s in self.plan]
        return None

    def _begin_step(self, l_hat: float, theta_hat: float) -> None:
        step = self.plan[self.step_index]
        self._step_start = (l_hat, theta_hat)
        self._step_start_ns = self._last_ns  # GS: its release, then its rise, from here
        self._start_height_m, self._crossed_zero = None, False  # P2's, P1+2's height reading
        self._along_rod = AlongRod(theta_hat) if step.primitive is Primitive.S else None
        self._progress_ref = self._settle_ref = self._push_ref = None
        self.push_scale = 1.0
        self.gravity_turning = False
        self._lifted_ns = None
        self._away = None
        self.switch = P12Switch(default_params(step.primitive), step.theta_goal_rad) \
            if step.primitive is Primitive.P1_2 else None

    def _execute(self, now_ns: int, params: TaskPlanParams, l_hat: float,
                 theta_hat: float, height_m: float) -> SetPoint:
        step = self.plan[self.step_index]
        self._note_height_and_side(step, theta_hat, height_m)
        self._note_grasp_length(step, params)
        self._push_on_stall(step, params, l_hat, theta_hat, height_m, now_ns)
        self._x_rate = self._along_rod.x_rate(now_ns, height_m) \
            if self._along_rod is not None and params.slide_along_rod else 0.0
        if step.primitive is Primitive.G and not self.gravity_turning:
            return self._lift(step, params, l_hat, height_m, now_ns)
        if step.primitive is Primitive.G:
            away = self._turned_away(step, theta_hat, now_ns, params)
            if away is not None:  # in a sequence the touch tells whether it really did
                return self._touch_after_away(away, params) if params.sequencing(self.goal) \
                    else self._end(FAILED, away)
        away = self._turned_away_problem(step, params, theta_hat, height_m)
        if away is not None:  # P2 near the cone's edge: only G brings the rod back
            return self._end(FAILED, away)
        left = self._slide_left_cone_problem(step, params, theta_hat)
        if left is not None:  # in a sequence the rest is planned from where the rod went
            return self._after_slide_left_cone(left, l_hat, theta_hat, params)
        if not params.stop_on_estimate:
            return self._command(step, params, theta_hat, height_m)
        progress = self._progress(step, l_hat, theta_hat, now_ns, params)
        # on to the next step not yet reached; in a sequence, also past a step that overshot its
        # goal (an intermediate angle passed is no failure: the rest is planned from there)
        sequencing = params.sequencing(self.goal)
        while progress is Progress.REACHED or (sequencing and progress is Progress.OVERSHOOT):
            if step.primitive is Primitive.G:
                return self._touch_after_gravity()
            if sequencing:
                ended = self._replan(l_hat, theta_hat, params)
                if ended is not None:
                    return ended
            else:
                self.step_index += 1
                if self.step_index >= len(self.plan):
                    return self._end(DONE, "goal reached")
            self._begin_step(l_hat, theta_hat)
            step = self.plan[self.step_index]
            if step.primitive is Primitive.G:  # re-planned into G: it lifts first
                return self._lift(step, params, l_hat, height_m, now_ns)
            progress = self._progress(step, l_hat, theta_hat, now_ns, params)
        if progress is Progress.OVERSHOOT and step.primitive is Primitive.G:
            # past the turn's aim (the lifted rod creeps in the grasp before the turn: measured
            # 0.8°/s at 120 N): the touch measures where it is, the plan after it decides
            return self._touch_after_gravity()
        if progress is Progress.OVERSHOOT:
            return self._end(FAILED, f"overshoot: {step.primitive.value} passed its goal (l̂ = "
                                     f"{l_hat * 100:.2f} cm, θ̂ = {math.degrees(theta_hat):.2f}°)")
        sliding = step.primitive.value in MOVES_L
        moving = l_hat if sliding else theta_hat
        scale = params.tolerance_l_m if sliding else params.tolerance_theta_rad
        if self._progress_ref is None or abs(moving - self._progress_ref[0]) > 0.5 * scale \
                or self._can_push_harder(step, params, theta_hat):  # stalls count at the top push
            self._progress_ref = (moving, now_ns)
        elif (now_ns - self._progress_ref[1]) * 1e-9 > params.stall_timeout_s:
            return self._end(FAILED, f"stalled: {step.primitive.value} made no progress for "
                                     f"{params.stall_timeout_s:.0f} s")
        return self._command(step, params, theta_hat, height_m)

    def _after_slide_left_cone(self, problem: str, l_hat: float, theta_hat: float,
                               params: TaskPlanParams) -> SetPoint:
        """Stop an S that pivoted the rod: alone, fail; in a sequence, plan on from there."""
        if not params.sequencing(self.goal):
            return self._end(FAILED, problem)
        self.reason = problem
        ended = self._replan(l_hat, theta_hat, params)
        if ended is not None:
            return ended
        self._begin_step(l_hat, theta_hat)
        return HOLD  # the next step's set point from the next update on

    def _replan(self, l_hat: float, theta_hat: float, params: TaskPlanParams) -> SetPoint | None:
        """After a step of a sequence: plan the rest from the new estimate (None: go on).

        The steps run so far stay in :attr:`plan` (the status shows the whole sequence).
        """
        done = self.plan[:self.step_index + 1]
        if len(done) > 4 * len(PRIMITIVE_CHOICES):  # re-plans that never end (a defect)
            return self._end(FAILED, f"re-planned {len(done)} times without reaching the goal")
        unreachable = self._make_plan(l_hat, theta_hat, params)
        new, self.plan = self.plan, done
        if unreachable is None and not new:
            return self._end(DONE, "goal reached")
        if done[-1].primitive is Primitive.S and params.reestimate_after_slide:
            return self._estimate_after_slide(done)  # the rest (or its verdict) from there
        if unreachable is not None:
            return self._end(FAILED, f"re-planned after {done[-1].primitive.value}: "
                                     f"{unreachable.reason}")
        self.plan, self.step_index = done + new, len(done)
        return None
