"""The results file (public keys) and the one-screen summary of a run."""
import math

import numpy as np

from prehensile_push.core import contact_vector_from_state
from prehensile_push.core.estimator import virtual_measurement
from prehensile_push.scenarios import Scenario


def _last(series: list, default=None):
    return series[-1] if series else default


def _at_or_before(series: list, t: float):
    """Return the last sample of a time series at or before t (rows start with the time)."""
    chosen = None
    for row in series:
        if row[0] <= t + 1e-9:
            chosen = row
        else:
            break
    return chosen


def model_residual(series: dict) -> dict | None:
    """How far the sensed wrench is from the estimator's measurement model, over the contact.

    The model (4.24–4.26): the wrench at the gripping point is the table's force on the rod,
    f = f_table, τ = r_x·f_y − r_y·f_x. Here it is evaluated with the simulator's true contact
    force and contact vector r (the truth, l and θ), against the wrench the estimator was fed
    (its filtered ``/object/contact_wrench``, so the filter's lag is part of the difference);
    ``z_rms_mm``: the virtual measurement z = (τ + r_y·f_x)/f_y against the true r_x. The rod's
    weight, the mount and calibration errors, drift and noise make it non-zero; a simulator
    whose wrench were the model would give 0.
    """
    sensed, force, truth = (series.get(k) or [] for k in ("contact_wrench", "true_force", "true"))
    if len(sensed) < 2 or len(force) < 2 or len(truth) < 2:
        return None
    s, f, x = (np.array(v, float) for v in (sensed, force, truth))
    t = s[:, 0]
    f_x, f_y = np.interp(t, f[:, 0], f[:, 1]), np.interp(t, f[:, 0], f[:, 2])
    l_m, theta = np.interp(t, x[:, 0], x[:, 1]), np.interp(t, x[:, 0], x[:, 2])
    # the core's rules, sample by sample (one place each: geometry, 4.26)
    r_x, r_y = np.array([contact_vector_from_state(a, b) for a, b in zip(l_m, theta)]).T
    contact = (f_y > 0.3) & (s[:, 2] > 0.3)  # both agree the rod presses on the table
    if contact.sum() < 10:
        return None
    s, f_x, f_y, r_x, r_y = s[contact], f_x[contact], f_y[contact], r_x[contact], r_y[contact]
    tau_model = r_x * f_y - r_y * f_x  # (4.24) with the true r and f
    z = np.array([virtual_measurement(fx, fy, tau, ry)
                  for fx, fy, tau, ry in zip(s[:, 1], s[:, 2], s[:, 3], r_y)])
    rms = lambda v: float(np.sqrt(np.mean(np.square(v))))  # noqa: E731
    return {"samples": int(contact.sum()),
            "force_rms_n": round(rms(np.hypot(s[:, 1] - f_x, s[:, 2] - f_y)), 5),
            "torque_rms_nm": round(rms(s[:, 3] - tau_model), 6),
            "z_rms_mm": round(rms(z - r_x) * 1e3, 3),
            "z_mean_mm": round(float(np.mean(z - r_x)) * 1e3, 3)}


def _running_real_time_factor(monitor, wall_s: float) -> float | None:
    """Return sim time over wall time from the first /clock the monitor saw to the last.

    The running system's pace: start-up (a second or more of imports and URDF loading per
    process before the first step) is not the loop keeping up with real time.
    """
    stamps, arrivals = monitor.stamps.get("sim_bridge"), monitor.arrivals.get("sim_bridge")
    if not stamps or len(stamps) < 2 or arrivals[-1] <= arrivals[0]:
        return round(monitor.now_s() / wall_s, 2) if wall_s > 0 else None
    return round((stamps[-1] - stamps[0]) * 1e-9 / (arrivals[-1] - arrivals[0]), 2)


def _unfinished_reason(scenario: Scenario, monitor, status) -> str:
    """Say why a run without a reason of its own ended (else "").

    The run stops at the scenario's ``timeout_s`` of simulated time, the planner's own timeout
    counts from its first estimate, a few seconds later: a task still running then ended with
    no reason (session 29: three sequences in G turns at 150 s).
    """
    if status.phase in ("done", "failed") or monitor.dropped \
            or monitor.now_s() < scenario.timeout_s:
        return ""
    step = f", {status.primitive}" if status.phase == "executing" and status.primitive else ""
    return (f"run ended at its {scenario.timeout_s:.0f} s limit with the task still "
            f"{status.phase}{step}")


def compute_results(scenario: Scenario, monitor, wall_s: float, backend: str) -> dict:
    status = monitor.task
    end_s = monitor.end_time_s if monitor.end_time_s is not None else monitor.now_s()
    truth = _last(monitor.series["true"])
    axis = _last(monitor.series["axis"])
    estimate = _last(monitor.series["estimate"])
    grips = [g for _, g in monitor.series["grip"]]
    grip_at_end = _at_or_before(monitor.series["grip"], end_s)
    result: dict = {
        "scenario": scenario.name,
        "backend": backend,
        "seed": scenario.seed,
        "primitive": scenario.primitive,
        "plan": list(status.plan),
        "phase": status.phase,
        "reason": status.reason or _unfinished_reason(scenario, monitor, status),
        "goal": {"l_m": scenario.goal_l_m,
                 "theta_deg": None if scenario.goal_theta_rad is None
                 else math.degrees(scenario.goal_theta_rad)},
        "final_true": None if truth is None
        else {"l_m": truth[1], "theta_deg": math.degrees(truth[2])},
        "final_true_axis_theta_deg": None if axis is None else math.degrees(axis[2]),
        "final_estimate": None if estimate is None else {
            "l_m": estimate[1], "theta_deg": math.degrees(estimate[2]),
            "variance_m2": estimate[3]},
        "duration_s": round(end_s, 3),
        "wall_time_s": round(wall_s, 2),
        "real_time_factor": _running_real_time_factor(monitor, wall_s),
        # the same over the whole wall time, process start-up (imports, URDF loading) included
        "real_time_factor_with_startup": round(monitor.now_s() / wall_s, 2) if wall_s > 0
        else None,
        "object_dropped": bool(monitor.dropped),
        # the planner's own fit (NaN → None: the tip never slid), next to the table's true μ_s
        "surface_mu_estimate":
        None if math.isnan(getattr(monitor, "surface_mu_estimate", math.nan))
        else round(monitor.surface_mu_estimate, 4),
        "surface_mu_true": scenario.surface_mu,
        # the published /surface/pose against the simulator's true surface (scoring only)
        "surface_calibration_error": monitor.surface_calibration_error(),
        # issue 14: where the surface was estimated (surface.known false), the angle between the
        # published normal and the true one, scored here from /sim truth (no node sees it)
        **({} if scenario.surface_known else {
            "surface_estimate_error_deg": monitor.surface_normal_error_deg()}),
        "max_grip_n": max(grips) if grips else None,
        "min_grip_n": min(grips) if grips else None,
        "min_commanded_clearance_m": None if math.isinf(monitor.min_commanded_clearance_m)
        else monitor.min_commanded_clearance_m,
        "final_grip_n": None if grip_at_end is None else grip_at_end[1],
        "phases": [{"t_s": round(t, 3), "phase": ph, "primitive": pr}
                   for t, ph, pr in monitor.phases],
        "model_residual": model_residual(monitor.series),
    }
    rate, period, wall_period = monitor.rates()
    result["loop_rate_hz"], result["period_ms"] = rate, period
    result["period_p99_ms"] = {node: stats["p99"] for node, stats in period.items()}
    if backend == "dds":
        result["wall_period_ms"] = wall_period
    # the newest wrench sample's stamp to the admittance command that used it (its /diagnostics)
    result["wrench_to_command_latency_ms"] = dict(monitor.command_latency_ms) or None
    error, estimate_error = {}, {}
    if truth is not None:
        if scenario.goal_l_m is not None:
            error["l_mm"] = abs(truth[1] - scenario.goal_l_m) * 1e3
        if scenario.goal_theta_rad is not None:
            error["theta_deg"] = abs(math.degrees(truth[2] - scenario.goal_theta_rad))
        if estimate is not None:
            estimate_error = {"l_mm": abs(estimate[1] - truth[1]) * 1e3,
                              "theta_deg": abs(math.degrees(estimate[2] - truth[2]))}
    result["error"], result["estimate_error"] = error, estimate_error
    tol_l_mm, tol_th = scenario.tolerance_l_m * 1e3, math.degrees(scenario.tolerance_theta_rad)
    estimate_ok = bool(estimate_error) and estimate_error["l_mm"] <= tol_l_mm \
        and estimate_error["theta_deg"] <= tol_th
    held = not monitor.dropped
    if scenario.primitive == "none":
        success = status.phase == "done" and estimate_ok and held
    else:
        goal_ok = bool(error) and error.get("l_mm", 0.0) <= tol_l_mm \
            and error.get("theta_deg", 0.0) <= tol_th
        success = status.phase == "done" and goal_ok and estimate_ok and held \
            and end_s <= scenario.timeout_s
    result["success"] = bool(success)
    result["tolerances"] = {"l_mm": tol_l_mm, "theta_deg": tol_th}
    return result


def summary(result: dict) -> str:
    def fmt_state(state):
        if not state:
            return "—"
        return f"l = {state['l_m'] * 100:6.2f} cm, θ = {state['theta_deg']:7.2f}°"

    goal = result["goal"]
    parts = []
    if goal["l_m"] is not None:
        parts.append(f"l_d = {goal['l_m'] * 100:.2f} cm")
    if goal["theta_deg"] is not None:
        parts.append(f"θ_d = {goal['theta_deg']:.2f}°")
    goal_text = ", ".join(parts) or "estimate only"
    axis = result["final_true_axis_theta_deg"]
    errors = ", ".join(f"{k} {v:.3f}" for k, v in result["error"].items()) or "—"
    estimate_errors = ", ".join(
        f"{k} {v:.3f}" for k, v in result["estimate_error"].items()) or "—"
    final_grip = result['final_grip_n'] or float('nan')
    max_grip = result['max_grip_n'] or float('nan')
    cpu = result.get("cpu_percent")
    lines = [
        f"scenario {result['scenario']}  ({result['backend']}, seed {result['seed']}): "
        + ("SUCCESS" if result["success"] else "FAILED"),
        f"  primitive {result['primitive']}  plan {'→'.join(result['plan']) or '—'}  "
        f"ended '{result['phase']}': {result['reason']}",
        f"  goal        {goal_text}",
        f"  final true  {fmt_state(result['final_true'])}   (rod axis θ = "
        + (f"{axis:.2f}°)" if axis is not None else "—)"),
        f"  estimate    {fmt_state(result['final_estimate'])}",
        "  error vs goal  " + errors + "   estimate error  " + estimate_errors,
        f"  grip  final {final_grip:.1f} N, max {max_grip:.1f} N"
        f"   dropped: {'yes' if result['object_dropped'] else 'no'}",
        f"  time  {result['duration_s']:.2f} s simulated, {result['wall_time_s']:.1f} s wall "
        f"(×{result['real_time_factor']} real time)",
        ("  CPU  " + ", ".join(f"{k} {v:.0f}%" for k, v in cpu.items())
         + f"  (total {sum(cpu.values()):.0f}% of one core)") if cpu else "",
        "  loop rates  " + ", ".join(
            f"{k} {v:.0f} Hz (p99 {result['period_p99_ms'].get(k, float('nan')):.1f} ms)"
            for k, v in result["loop_rate_hz"].items()),
    ]
    return "\n".join(line for line in lines if line)
