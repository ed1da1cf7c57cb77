"""trajectory_planner's parameters: names, defaults, units, ranges (nodes/trajectory_planner.py).

Cut out of the node's file to keep it small; the README's nodes table lists them with their
defaults. Each maps onto a field of the core's TaskPlanParams (or the node's own plumbing:
rates, timeouts, the goal) in the node's ``_plan_params``.
"""
import math

from prehensile_push.nodes.watchdog import WATCHDOG_PARAM
from prehensile_push.ros.declare import Param

PARAMS = [
    Param("rate_hz", 100.0, "planner rate [Hz]", 1.0, 1000.0, live=False),
    Param("primitive", "auto",
          "S | P1 | P2 | P1+2 | G | GS | auto (planned from the goal) | none (estimate, then "
          "hold)",
          live=False),
    Param("gripper_mass_kg", 0.784, "the gripper's own mass beyond the F/T sensor (URDF), "
          "subtracted from the calibrated payload to give the rod's weight [kg]", 0.0, 20.0,
          live=False),
    Param("mu_grip_max", 1.0, "the highest plausible fingertip friction μ_g, for the gravity-"
          "sliding rule [-]", 0.01, 3.0),
    Param("gripper_floor_n", 0.5, "the gripper's smallest commandable grip [N]", 0.0, 100.0),
    Param("gravity_lift_m_per_s", 0.02, "G: lift rate off the surface [m/s]", 0.001, 0.1),
    Param("gravity_clearance_m", 0.03, "G: the rod's tip at θ_d clears the surface by this "
          "[m]", 0.005, 0.3),
    Param("gravity_slide_release_s", 3.0, "GS: the arm holds this long while the grip is "
          "lowered to the slip [s]", 0.0, 30.0),
    Param("gravity_slide_rise_m_per_s", 0.01, "GS: the arm's rise while the rod slides out, "
          "its tip on the surface [m/s]", 0.001, 0.05),
    Param("goal_l_m", math.nan,
          "goal l_d [m] if no /task/goal is published (NaN: free / wait for the topic)",
          live=False),
    Param("goal_theta_deg", math.nan,
          "goal θ_d [deg] if no /task/goal is published (NaN: free / wait for the topic)",
          live=False),
    Param("estimation_primitive", "P1",
          "whose f_d,y, ẏ_d are used while estimating when primitive is auto/none", live=False),
    Param("sigma_threshold_m2", 5e-6,
          "estimation has converged when σ of r̂_x is below this [m²]", 1e-12, 1.0),
    Param("min_estimation_s", 2.0,
          "estimate at least this long in contact before moving [s]", 0.0, 60.0),
    Param("estimation_low_press_factor", 0.5, "while estimating, the press alternates "
          "between f_d,y and this × f_d,y (1: one level, the thesis's; two let the estimator "
          "tell the wrench drift's torque bias from r_x) [-]", 0.05, 1.0),
    Param("estimation_press_period_s", 1.0, "... each level held this long [s]", 0.05, 60.0),
    Param("min_clearance_m", 0.02,
          "stop (failed) when the gripping point comes this close to the surface [m]", 0.0, 0.5),
    Param("retare_before_contact", True, "ask ft_compensator to re-tare (~/retare) before the "
          "task touches the surface, as practitioners do (the thesis blames F/T bias and drift "
          "for its estimation errors, 6.1)", live=False),
    Param("retare_timeout_s", 10.0, "give up waiting for the re-tare after this and go on "
          "(the start-up calibration must finish first) [s]", 0.1, 60.0),
    Param("stop_on_estimate", True, "end the task when the estimate reaches the goal (false: "
          "hold only on the timeout; the grasp PI alone must stop the pivot at θ_d)"),
    Param("orientation_tolerance_deg", 10.0, "refuse a primitive whose gripper orientation to "
          "the surface normal (Table 5.1: S 45°, P1/P2 0°) the grasp is further from [deg]",
          0.0, 90.0),
    Param("surface_mu_prior", 0.21, "surface friction μ_s assumed until the tip has slid "
          "(then fitted online, thesis 5.3.3; 0.21: the thesis's table) [-]", 0.0, 2.0),
    Param("tolerance_l_m", 0.002, "goal reached when |l̂ − l_d| is below this [m]", 1e-5, 0.1),
    Param("tolerance_theta_deg", 1.0, "goal reached when |θ̂ − θ_d| is below this [deg]",
          0.01, 30.0),
    Param("stop_tolerance_l_m", 0.0005, "stop S when |l̂ − l_d| is below this [m] (tighter "
          "than the goal's tolerance: the estimate has noise)", 1e-6, 0.1),
    Param("stop_tolerance_theta_deg", 0.3, "stop a pivot when |θ̂ − θ_d| is below this [deg]",
          0.01, 30.0),
    Param("settle_s", 1.0, "also stop when within the goal's tolerance and the variable has not "
          "moved for this long [s]", 0.1, 60.0),
    Param("stall_timeout_s", 8.0,
          "failed when the primitive's variable has not moved for this long [s]", 0.5, 600.0),
    Param("stall_push_after_s", 1.5, "a pivot pushes harder (f_d,y × stall_push_factor) when "
          "the gripping point has not moved by stall_push_descent_m for this long: P1 down, P2 "
          "(from half the cone's angle towards 0) up (0: never) [s]", 0.0, 60.0),
    Param("stall_push_descent_m", 0.0005, "the height change that counts as the pivot turning "
          "the rod [m]", 1e-5, 0.05),
    Param("stall_push_factor", 1.5, "how much harder each time [-]", 1.0, 10.0),
    Param("stall_push_max_factor", 4.0, "at most this × the primitive's f_d,y [-]", 1.0, 20.0),
    Param("pivot_reference_l_m", 0.156, "P2 (and P1+2's P2 phase) in a grasp shorter than this "
          "pushes with f_d,y × this / l̂ (up to stall_push_max_factor), so that the table's "
          "friction moment about the grasp stays at the thesis's 15.6 cm grasp's (0: never) [m]",
          0.0, 1.0),
    Param("sequence_gravity", True, "auto with both l_d and θ_d: plan G into a sequence where "
          "no surface primitive reaches (false: refuse those goals; G's turn overshoots)"),
    Param("reestimate_after_slide", True, "auto with both l_d and θ_d: after S, estimate again "
          "in the rigid grasp (the two-level press) before the next step, so that the torque "
          "bias the slide held is measured again before a 0.75 N pivot"),
    Param("slide_along_rod", True, "S moves the gripping point along the rod (θ̂ at S's start), "
          "so θ stays while l shrinks (false: the thesis's ẋ_d = 0, and θ = asin(r_x / l) grows; "
          "core/slide.py)"),
    Param("l_goal_sigmas", 2.0, "auto with both goals: an l_d longer than l̂ by at most this many "
          "of l̂'s standard deviations counts as reached in l, not refused as longer than l "
          "(0: l̂'s value only) [-]", 0.0, 10.0),
    Param("cone_margin_deg", 0.0, "plan P1 only beyond the friction cone's angle α + this, P2 "
          "and S only inside α − this (auto) [deg]", 0.0, 30.0),
    Param("slide_cone_fraction", 0.6, "in a sequence (auto) S slides only where |θ̂| ≤ this × "
          "(α − cone_margin_deg); else a pivot first brings θ to half the cone or 0 (1: "
          "anywhere the tip sticks) [-]", 0.0, 1.0),
    Param("timeout_s", 120.0, "failed when the task takes longer than this [s]", 1.0, 3600.0),
    # 80 ms: with the 10 ms tick, the hold within 100 ms of the estimate's last sample (issue 15)
    Param("estimate_timeout_s", 0.08, "hold when the estimate is older than this [s]", 0.01, 10.0),
    WATCHDOG_PARAM,
    Param("reestimate_after_gap_s", 0.5, "estimate again (rigid grasp) when the estimate comes "
          "back after a gap longer than this mid-task, e.g. a restarted estimator (0: never) "
          "[s]", 0.0, 60.0),
]
