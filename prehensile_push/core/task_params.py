"""The task plan's settings, phases and output (core/task_plan.py re-exports them).

Pure data: :class:`TaskPlanParams` (SI units, angles in radians; the planner node's PARAMS give
them in the user's units) and the :class:`SetPoint` the plan returns each step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .gravity import AWAY_BAND_RAD
from .gravity_slide import SlideTimeline

#: ``primitive``: one of Primitive's names, ``auto`` (planned from the goal) or ``none``
#: (estimate, then hold).
PRIMITIVE_CHOICES = ("S", "P1", "P2", "P1+2", "G", "GS", "auto", "none")
#: the task's phases (TaskPlan.phase)
WAITING, ESTIMATING, EXECUTING = "waiting", "estimating", "executing"
DONE, FAILED = "done", "failed"


@dataclass(frozen=True)
class TaskPlanParams:
    """The plan's settings (SI units, angles in radians); see the planner node's PARAMS."""

    primitive: str = "auto"
    estimation_primitive: str = "P1"  # whose f_d,y, ẏ_d to estimate with for auto / none
    sigma_threshold_m2: float = 5e-6
    min_estimation_s: float = 2.0
    #: while estimating, the press alternates every ``estimation_press_period_s`` [s] between
    #: the primitive's f_d,y and this × it (1: one level, the thesis's): at one level the wrench
    #: drift's torque bias cannot be told from r_x (core/estimator.py), at two it can
    estimation_low_press_factor: float = 0.5
    estimation_press_period_s: float = 1.0
    min_clearance_m: float = 0.02
    surface_mu: float = 0.21
    tolerance_l_m: float = 0.002
    tolerance_theta_rad: float = math.radians(1.0)
    stop_tolerance_l_m: float = 0.0005
    stop_tolerance_theta_rad: float = math.radians(0.3)
    settle_s: float = 1.0
    stall_timeout_s: float = 8.0
    timeout_s: float = 120.0
    #: False: no stop on the estimate (reached / overshoot / stall): the grasp PI alone must
    #: brake the pivot at the goal (the thesis's claim); the task ends on its timeout
    stop_on_estimate: bool = True
    #: how far [rad] the grasp's orientation may be from the one a primitive requires (Table 5.1:
    #: S at 45° to the normal, the pivots at 0°) before the plan is refused
    orientation_tolerance_rad: float = math.radians(10.0)
    #: A pivot pushes harder when the gripping point has not moved by ``stall_push_descent_m``
    #: for ``stall_push_after_s``: f_d,y × the factor, up to ``stall_push_max_factor`` × the
    #: primitive's (0 s: never). P1 (alone or P1+2's P1 phase) lowers it as it turns the rod
    #: (h = l·cos θ); P2 (alone or P1+2's P2 phase) raises it while |θ| falls towards 0, from
    #: half the cone's angle on. Near the friction cone's edge the table's torque about the
    #: grasp is too small to turn the rod even at N_min (P1's f_y·l·sin(|θ| − α)/cos α, P2's
    #: f_y·l·sin(α − |θ|)/cos α); it grows with f_y, the grip's torsional limit does not. The
    #: height, not θ̂, tells the stall: a stuck rod leaves the estimate free to wander in the
    #: pivoting model (measured: ±6° over 30 s), a P2 tip that slides instead of sticking in the
    #: sliding model (1–10°). Through 0, and in P1+2's P1 phase, the thesis's f_d,y again.
    stall_push_after_s: float = 1.5
    stall_push_factor: float = 1.5
    stall_push_max_factor: float = 4.0
    #: P2 (alone or P1+2's P2 phase) in a grasp shorter than this [m] pushes with f_d,y ×
    #: this / l̂ (up to ``stall_push_max_factor``) from its start: the table's friction moment
    #: about the grasp, μ_s·f_y·l·cos θ, is what turns the rod against the grip's torsion at
    #: N_min, and Table 5.1's 0.75 N was set for the thesis's 15.6 cm grasp (5.3.3). Shorter
    #: (S leaves 6–9 cm in a sequence) the tip slides along with the gripper instead (measured:
    #: l 5.9 cm, 34 s of P2 moved the rod 0.5° while θ̂ went 10° in the sliding model). 0: never.
    pivot_reference_l_m: float = 0.156
    stall_push_descent_m: float = 0.0005
    #: plan P1 only beyond α + this, P2 and S only inside α − this [rad] (the cone's edge, where
    #: neither pivot's torque is large, METHOD.md "with margin"; α from the planner's μ_s)
    cone_margin_rad: float = 0.0
    #: in a sequence (auto) S slides only where |θ̂| ≤ this × (α − cone margin), else a pivot
    #: first brings the rod to ±w = half of it (or 0): the push along the rod meets the table
    #: at θ, the planner's μ_s is nominal (α 9.6–13.9° over the scenarios' ±20 %), θ̂ errs by
    #: 1–3°, and θ grew 10.5° → 12.6° over a 6.5 cm slide at the edge before the rod left
    #: the tips (random goals, draw 7). 0.6: w plus P2's 1° tolerance at α ≈ 12°. 1: the cone.
    slide_cone_fraction: float = 0.6
    #: G lifts the gripping point at this rate [m/s] until the rod's tip at θ_d clears the
    #: surface by ``gravity_clearance_m`` [m] (the tip drops as |θ| falls: l·cos θ grows)
    gravity_lift_m_per_s: float = 0.02
    gravity_clearance_m: float = 0.03
    #: hold this long [s] at the lift's top before the turn: the wrist wrench settles (the
    #: arm's stop and the last of the contact in the filtered torque), which is θ₀'s reference
    gravity_settle_s: float = 1.0
    #: the measured rod weight [N] (calibrated payload minus the gripper's own; None: not yet)
    #: for the gravity-sliding rule, the fingertips' highest plausible μ_g and the gripper's
    #: smallest grip [N] (core.gravity.gravity_slide_problem)
    rod_weight_n: float | None = None
    mu_grip_max: float = 1.0
    gripper_floor_n: float = 0.5
    #: GS (gravity sliding): the arm's unload, release and rise (core/gravity_slide.py)
    gravity_slide: SlideTimeline = SlideTimeline()
    #: G is checked by touch: after each turn the rod is lowered onto the surface and estimated
    #: in contact (as at the start), then re-planned; at most this many turns
    gravity_rounds: int = 5
    #: the first turn, made with the weight moment k still unmeasured (a low prior: it reads the
    #: turn as larger than it is), aims this fraction of the way; the touch after it measures k
    gravity_first_fraction: float = 0.6
    #: later turns aim this fraction of the remaining way while it is more than twice the goal's
    #: tolerance (measured: with the full way, 2 of 3 runs overshot θ_d, which no primitive
    #: undoes outside the cone: k measured over a short turn is uncertain by tens of %)
    gravity_later_fraction: float = 0.75
    #: the touch after a turn ends G when θ̂ is within this fraction of the goal's tolerance
    #: (within the whole tolerance only when no turn can bring it closer: turns used up, or θ̂
    #: at or past θ_d). The touch's contact estimate is itself off by up to 1.3° after a turn,
    #: mostly towards hanging, as the first estimate is (measured, README "Gravity pivoting
    #: (G)"), and a turn approaches θ_d from one side: accepting θ̂ anywhere within ±1.5° left
    #: the rod 1.8° off
    gravity_accept_fraction: float = 0.5
    #: the touch after a turn presses with this reaction [N] (the first estimate: the
    #: primitive's 0.75 N). The wrist's force drift over the touch enters θ̂ as
    #: (δτ + r_y·δf_x − r_x·δf_y)/f_y (4.26): measured, 10–20 mN over the 2 s in contact put
    #: θ̂ 1.0–1.7° off at 0.75 N; the same drift at 2 N is 2.7 × smaller in θ̂
    gravity_touch_force_n: float = 2.0
    #: a G turn whose θ̂ moves this far [rad] from the turn's start away from θ_d ends the task
    #: (the grasp below the centre of mass: the weight turns the rod away from hanging; the
    #: grasp controller's brake clamps the grip by the same rule, core.gravity.turned_away)
    gravity_away_band_rad: float = AWAY_BAND_RAD
    #: an estimate lost for longer than this [s] while executing is not trusted when it comes
    #: back (a restarted estimator starts from its prior): the task estimates again, in the
    #: rigid grasp, then plans from where the rod is (0: never)
    reestimate_after_gap_s: float = 0.5
    #: ``auto`` with both goals: after S, estimate again in the rigid grasp (the two-level
    #: press, ``min_estimation_s``) before the next step. S holds the torque bias β while the
    #: wrist drifts, and the pivots after it run at 0.75 N, where 10 mN·m of bias is 13 mm of
    #: r_x (core/estimator.py, ``tie_bias_after_hold``); the press tells β from r_x again
    reestimate_after_slide: bool = True
    #: ``auto`` with both goals: plan G into a sequence where no surface primitive reaches
    #: (False: refuse those goals instead; G's turn overshoots, README "Gravity pivoting (G)")
    sequence_gravity: bool = True
    #: S moves the gripping point along the rod as θ̂ had it when S started, so θ stays (False:
    #: the thesis's ẋ_d = 0, θ = asin(r_x / l) grows as l shrinks; core/slide.py)
    slide_along_rod: bool = True
    #: ``auto`` with both goals: an l_d longer than l̂ by at most this many of l̂'s standard
    #: deviations counts as reached in l (the estimate cannot tell them apart; 0: l̂'s value
    #: only). Measured: a touch after G put l̂ 6 mm short (σ 2.9 mm), and l_d 5 mm above l̂ was
    #: refused mid-task as "longer than l", which only GS could then reach
    l_goal_sigmas: float = 2.0

    def sequencing(self, goal: tuple[float | None, float | None] | None) -> bool:
        """Whether ``goal`` is planned as a sequence from any start (auto, both l_d and θ_d)."""
        return self.primitive == "auto" and goal is not None and None not in goal

    def __post_init__(self) -> None:
        if self.primitive not in PRIMITIVE_CHOICES:
            raise ValueError(f"primitive: {self.primitive!r} is not one of {PRIMITIVE_CHOICES}")
        if self.estimation_primitive not in PRIMITIVE_CHOICES[:4]:
            raise ValueError(f"estimation_primitive: {self.estimation_primitive!r} is not one of "
                             f"{PRIMITIVE_CHOICES[:4]}")


@dataclass(frozen=True)
class SetPoint:
    """What to command: (ẋ_d, ẏ_d) [m/s] and f_d,y [N] in the task frame.

    ``waiting_for`` names a missing input while holding.
    """

    x_dot_d_m_per_s: float = 0.0
    y_dot_d_m_per_s: float = 0.0
    f_d_y_n: float = 0.0
    waiting_for: str | None = None


HOLD = SetPoint()
