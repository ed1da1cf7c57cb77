"""Hand map for the planar rod–gripper–surface system (seed 001 §5, specialised).

Given the rod's state relative to the gripping point, r = c − g (task frame, see
:mod:`.geometry`), a manipulation mode and a gripper displacement (Δx, Δy) [m] in the task
frame, predict the rod's new state. This is the one place for the kinematics: the
estimator's process models (4.27–4.29) and the planner use it.

Modes (the rod tip starts on the surface):
  * RIGID — coordinated manipulation (seed 001, 35–36): the rod is fixed in the grasp, r is
    unchanged and the tip moves with the gripper (it lifts off for Δy > 0, and Δy < 0 is not
    feasible against a rigid surface).
  * SLIDING — the tip sticks on the surface, the rod moves in the grasp (slides along itself
    and/or turns): c fixed, so r' = r − Δg. This is (4.28) with the sign derived from r = c − g:
    Δr_x = −Δx_g (the thesis writes +Δx_f·x̂). Valid for S (push along the rod) and for P2
    (sideways motion, tip held by surface friction).
  * PIVOTING — the rod turns in the grasp about the gripping point with l fixed, the tip stays
    on the surface and slides along it (P1): r_y' = r_y − Δy and r_x' = sign(r_x)·√(l² − r_y'²).
    Its linearisation is (4.29), Δr_x = sign(r_x)·r_y/√(l² − r_y²)·Δy (same sign as the thesis);
    the exact form is used here, which stays finite near θ = 0. Δx only slides the tip.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from . import _checks
from .geometry import RodState


class HandMode(Enum):
    RIGID = "rigid"
    SLIDING = "sliding"
    PIVOTING = "pivoting"


@dataclass(frozen=True)
class HandMapResult:
    """Predicted rod state after the displacement.

    state: r' (and l', θ'); tip_height_m: the tip's height above the surface after the move [m]
    (0 while it stays on the surface, > 0 if it lifts off, < 0 if the move would push it into
    the surface); tip_slip_m: the tip's displacement along x̂ on the surface [m];
    feasible: False if the move is impossible in this mode (gripper at/below the surface, or the
    tip pushed into it); a note says why.
    """

    state: RodState
    tip_height_m: float
    tip_slip_m: float
    feasible: bool
    note: str = ""


def apply_hand_map(state: RodState, dx_m: float, dy_m: float, mode: HandMode) -> HandMapResult:
    """Rod state after the gripping point moves by (dx_m, dy_m) [m] (task frame) under ``mode``."""
    dx = _checks.finite("dx_m", dx_m, "m")
    dy = _checks.finite("dy_m", dy_m, "m")
    r_x, r_y = state.r_x_m, state.r_y_m
    new_r_y = r_y - dy  # r_y = −y_g for every mode in contact
    if mode is HandMode.RIGID:
        if dy < 0.0:
            return HandMapResult(state, dy, dx, False,
                                 "a rigid grasp cannot move into a rigid surface")
        return HandMapResult(state, dy, dx, True, "tip lifts off" if dy > 0.0 else "")
    if new_r_y >= 0.0:
        return HandMapResult(state, 0.0, 0.0, False, "gripping point would reach the surface")
    if mode is HandMode.SLIDING:
        # c fixed: r' = c − g' = r − Δg (4.28; thesis sign +Δx_f differs, derived from r = c − g).
        return HandMapResult(RodState(r_x - dx, new_r_y), 0.0, 0.0, True)
    if mode is HandMode.PIVOTING:
        l_m = state.l_m
        if -new_r_y > l_m:
            # The gripper rises above the length to the tip: the tip lifts off, rod hangs as is.
            return HandMapResult(RodState(0.0, -l_m), -new_r_y - l_m, 0.0, True, "tip lifts off")
        sign = 1.0 if r_x >= 0.0 else -1.0  # pivot from exactly vertical: +x̂ by convention
        new_r_x = sign * math.sqrt(max(l_m * l_m - new_r_y * new_r_y, 0.0))  # exact (4.29)
        slip = (dx + new_r_x) - r_x  # c' − c = (g' + r') − (g + r) along x̂
        return HandMapResult(RodState(new_r_x, new_r_y), 0.0, slip, True)
    raise ValueError(f"unknown hand mode {mode!r}")
