"""The surface probe's settings (SI), each with why it has its value (pure).

The sequence they set is core.surface_probe's (its module docstring says what each phase does).
"""
from dataclasses import dataclass
import math


@dataclass(frozen=True)
class ProbeParams:
    """Settings of the touch sequence (SI)."""

    touch_offsets_m: tuple[tuple[float, float], ...] = ((0.0, 0.0), (0.05, 0.0), (0.0, 0.05))
    move_speed_m_per_s: float = 0.02
    approach_speed_m_per_s: float = 0.01
    contact_force_n: float = 0.3
    press_force_n: float = 1.5
    rest_s: float = 0.4
    drag_distance_m: float = 0.004
    drag_speed_m_per_s: float = 0.003
    #: the drag's normal-force levels, × ``press_force_n``: none above 1 (module docstring)
    drag_levels: tuple[float, ...] = (1.0, 0.4)
    #: the drag's samples are averaged in blocks of this many before the fit (see _locate)
    drag_average_samples: int = 5
    force_gain_m_per_s_n: float = 0.002  # normal-force regulation while dragging
    retract_m: float = 0.015
    max_travel_m: float = 0.08
    # hold at the start before reporting done: the planner re-tares the F/T sensor as soon as the
    # surface is published, and a re-tare 0.5 s after the return cost P1 2.7° (measured: a flat
    # table found by touch, seed 2: θ 2.85° off with 0.5 s, 0.16° with 3 s; 0.08° given)
    settle_s: float = 3.0
    poise_s: float = 0.3  # hold above each touch before descending: the force's free-air zero
    wrench_timeout_s: float = 0.1
    point_sigma_m: float = 3e-4
    force_sigma_rad: float = math.radians(6.0)
    # per 100 Hz sample: the residual of the model in a stick/slip drag measured 5e-3 N·m RMS in
    # the simulator (the slips' jolts), against 3e-4 of the ATI's filtered white noise
    torque_sigma_nm: float = 5e-3
    torque_bias_sigma_nm: float = 3e-3  # the drift since the re-tare (README: σ 0.002 N·m)
    # the soft grasp's give c [m/N]: tightly held near zero. The drag never presses above
    # 1.5 N, so a give of the simulator's order (|c| ≈ 1.3 mm/N) biases r_y by |c|·f̄_y ≈ 1.4 mm
    # at most, while the two levels (a factor 2.5 apart, the lower one's f_x swing ±0.13 N
    # against the slips' 6 mN·m torque residual) tell c only to several mm/N: a loose prior let
    # the noise into c and, through it, into r_y (c took −2.6 mm/N and put the height 4.5 mm
    # off on a table tilted 5° about the grasp axis with σ 2 mm/N, −6.6 and 10 mm with 5; on
    # the same drag's samples σ 0.5 mm/N gives 1.6 mm)
    compliance_sigma_m_per_n: float = 5e-4
    # the check that the tip loaded sideways at all (σ stays near the 0.3 m prior if not); the
    # drag leaves σ ≈ 1 mm (the simulator's drag, with the give's prior above)
    max_contact_height_sigma_m: float = 0.005
    #: turn the gripper to the found normal before the hold (module docstring); the tip clears
    #: the surface by this during the turn (G's lift clears it by the same 3 cm), and the turn
    #: runs at this rate (slow: the rod is held in the grasp, in free air)
    realign: bool = True
    #: also turn the grasp axis into the found plane (False: only about the grasp axis, the
    #: angle Table 5.1's rule checks; the axis stays out of the plane by the tilt about x̂)
    realign_into_plane: bool = False
    #: where it stays out of the plane by more than this, it is turned towards the plane to
    #: this [rad] (core.realign.within_grasp_tilt; TaskFrame refuses past 10°)
    max_grasp_tilt_rad: float = math.radians(7.0)
    turn_clearance_m: float = 0.03
    turn_speed_rad_per_s: float = math.radians(5.0)
    #: a re-alignment past this fails the probe instead of turning [rad]: the issue's tables
    #: tilt up to 10°, and a found normal much further from the prior is a wrong fit (seed 3 of
    #: the 5° table, session 24: the touches put the normal 16.7° off, and the gripper turned
    #: towards it in free air)
    max_turn_rad: float = math.radians(15.0)
    #: turn the grasp only until its angle to the found normal is within this [rad] of the
    #: set-up angle (0: all the way; core.realign.kept_angle_rad). 5°: half the planner's
    #: orientation tolerance; measured with the touches at −25° on tables tilted ±10°/5° about
    #: the grasp axis (5 seeds each), P1 within 1.5° in 11 of 15 against 8 of 15 all the way
    realign_within_rad: float = math.radians(5.0)
