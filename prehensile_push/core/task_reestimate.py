"""When the task plan estimates again mid-task: after S in a sequence, a long gap, a clock jump.

A mixin of :class:`~prehensile_push.core.task_plan.TaskPlan` (its state), cut out to keep the
phase machine's file small. Each sends the plan back to ESTIMATING (rigid grasp, the two-level
press), from where it plans on.
"""
from __future__ import annotations

from .estimator import ProcessModel
from .planning import PlanStep
from .task_params import ESTIMATING, EXECUTING, HOLD, SetPoint, TaskPlanParams

#: A gap between fresh estimates beyond this [s] restarts the stall clock (100 Hz estimates).
SHORT_GAP_S = 0.05


class Reestimation:
    """The task plan's re-estimations, on the TaskPlan's state."""

    def _time_jumped_back(self, now_ns: int) -> None:
        """Estimate again after the clock went backwards (its source restarted: a new world).

        The timeout keeps counting across the jump; what was measured in the old time is void.
        """
        back_s = (self._last_ns - now_ns) * 1e-9
        self.start_ns = now_ns - (self._last_ns - self.start_ns)
        self._last_fresh_ns = None
        self._converged_since_ns = None
        if self.phase == EXECUTING:
            self._reestimate(f"re-estimating: the clock went back {back_s:.1f} s mid-task (its "
                             "source restarted)")

    def _reestimate(self, reason: str) -> None:
        self.phase, self.plan, self.step_index, self.switch = ESTIMATING, [], 0, None
        self.process_model = ProcessModel.STATIC
        self._converged_since_ns = None
        self.push_scale = 1.0
        self.reestimations += 1
        self.reason = reason

    def _after_gap(self, now_ns: int, params: TaskPlanParams) -> None:
        """Estimate again when the estimate is back after a long gap mid-task.

        After a short one, the stall clock restarts: time without an estimate (held still) is
        not the primitive's failure to move the rod.
        """
        gap_s = (now_ns - self._last_fresh_ns) * 1e-9
        if self.phase != EXECUTING or gap_s <= SHORT_GAP_S:
            return
        self._progress_ref = None
        if params.reestimate_after_gap_s <= 0.0 or gap_s <= params.reestimate_after_gap_s:
            return
        self._reestimate(f"re-estimating: the estimate was lost for {gap_s:.1f} s mid-task (a "
                         "restarted estimator starts from its prior)")

    def _estimate_after_slide(self, done: list[PlanStep]) -> SetPoint:
        """After a sequence's S: estimate again in the rigid grasp, then plan the rest.

        The steps run stay in the status (re-joined as after a G touch); the two-level press
        separates the torque bias, held through the slide, from r_x before the pivot at 0.75 N.
        """
        self._ran, self._after_slide = list(done), True
        self.phase, self.plan, self.step_index, self.switch = ESTIMATING, list(done), 0, None
        self._converged_since_ns = None
        self.process_model = ProcessModel.STATIC
        return HOLD
