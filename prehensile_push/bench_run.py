"""`prehensile-push bench loops | lockstep | estimator`: the running system against its limits.

loops [--backend dds|rclpy]: the main job (config/scenarios/p1_to_minus45.yaml) in real time, one
process per node: per node the achieved rate against the nominal one and the period p50/p99/max
(sim time, and wall time over DDS), CPU % per process and in total, the run's real-time factor,
and the wrench-to-/arm/pose_command latency p50/p99/max (the admittance controller measures it:
the newest wrench sample's stamp to the command's publish time, sim time).

lockstep: × real time of the in-process closed loop on the same scenario, next to the simulator
stepping the same scene with no nodes (``SimWorld.step``: physics plus the sensor models) and
PyBullet's bare ``stepSimulation`` of it: the limits an in-process run stands on.

estimator: in the static estimation experiment (estimate_theta_0, ``ESTIMATOR_SEEDS`` seeds), the
RMS error of r̂_x over time since contact, against the Cramér–Rao bound for the simulated ATI's
white noise and the samples so far: σ_z/√n, σ_z propagated from the sensor's per-axis σ through
the geometry of the start (wrench at the gripping point, then z of 4.26), n the 1 kHz samples
since contact. The bound counts white noise only; bias, drift, the mount and calibration errors
and the filter's lag are what the estimator's error has on top of it.

Each prints a table, asserts nothing (timing depends on the machine's load) and returns a dict
for ``--json``.
"""
import math
import time

import numpy as np

from prehensile_push.launching.run import RunOptions, run_dds, run_inproc
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario

MAIN_JOB = "p1_to_minus45"
ESTIMATION = "estimate_theta_0"
ESTIMATOR_SEEDS = (1, 2, 3, 4, 5)
ESTIMATOR_TIMES_S = (0.1, 0.25, 0.5, 1.0, 1.5, 2.0)  # the estimation ends after ~2 s
NOMINAL_HZ = {"sim_bridge": 1000.0, "ft_compensator": 1000.0, "admittance_controller": 100.0,
              "state_estimator": 100.0, "trajectory_planner": 100.0, "grasp_controller": 50.0}


def _scenario(name: str):
    path = str(scenario_file(name))
    return load_scenario(path), path


def bench_loops(backend: str = "dds", layout: str = "processes") -> dict:
    """Run the main job with one process per node (or per container); report rates and CPU."""
    scenario, path = _scenario(MAIN_JOB)
    options = RunOptions(backend="dds", rclpy_nodes=tuple(NOMINAL_HZ) if backend == "rclpy"
                         else (), layout=layout)
    result, _ = run_dds(scenario, path, options)
    nodes = {}
    for node, nominal in NOMINAL_HZ.items():
        rate = result["loop_rate_hz"].get(node)
        nodes[node] = {"rate_hz": rate, "nominal_hz": nominal,
                       "ratio": None if not rate else round(rate / nominal, 3),
                       "period_ms": result["period_ms"].get(node),
                       "wall_period_ms": (result.get("wall_period_ms") or {}).get(node),
                       "cpu_percent": result.get("cpu_percent", {}).get(node)}
    cpu = result.get("cpu_percent", {})
    control_period_ms = 1e3 / NOMINAL_HZ["admittance_controller"]
    cpu_s = sum(result.get("cpu_s", {}).values())
    out = {"backend": result["backend"], "real_time_factor": result["real_time_factor"],
           "real_time_factor_with_startup": result.get("real_time_factor_with_startup"),
           "wall_time_s": result["wall_time_s"], "duration_s": result["duration_s"],
           "layout": layout, "cpu_percent_by_process": cpu,
           "cpu_percent_total": round(sum(cpu.values()), 1), "cpu_s_total": round(cpu_s, 1),
           # load-independent: CPU seconds of all nodes per simulated second, start-up included
           "cpu_s_per_sim_s": round(cpu_s / result["duration_s"], 3)
           if result["duration_s"] else None, "nodes": nodes,
           "wrench_to_command_latency_ms": result.get("wrench_to_command_latency_ms"),
           "control_period_ms": control_period_ms,
           "goal_reached": result["phase"] == "done"}
    print(f"main job ({MAIN_JOB}) over {out['backend']} ({layout}): × {out['real_time_factor']} "
          f"real time, CPU {out['cpu_percent_total']} % of one core in total "
          f"({', '.join(f'{name} {c:g}' for name, c in cpu.items())})")
    print(f"  (× {out['real_time_factor_with_startup']} with start-up; {out['wall_time_s']} s "
          f"wall for {out['duration_s']} s simulated; {out['cpu_s_total']} CPU s, "
          f"{out['cpu_s_per_sim_s']} CPU s per simulated s)")
    print(f"{'':38}{'period, sim [ms]':^24}{'period, wall [ms]':^24}")
    stat_heads = f"{'p50':>8}{'p99':>8}{'max':>8}"
    print(f"{'node':16}{'rate':>8}{'nominal':>8}{'ratio':>6}{stat_heads * 2}{'CPU %':>7}")
    for node, n in nodes.items():
        print(f"{node[:16]:16}{_num(n['rate_hz']):>8}{n['nominal_hz']:8.0f}"
              f"{_num(n['ratio'], 3):>6}{_stats(n['period_ms'])}{_stats(n['wall_period_ms'])}"
              f"{_num(n['cpu_percent']):>7}")
    latency = out["wrench_to_command_latency_ms"] or {}
    print(f"wrench to /arm/pose_command latency [ms]: p50 {_num(latency.get('p50'), 2)}, "
          f"p99 {_num(latency.get('p99'), 2)}, max {_num(latency.get('max'), 2)} "
          f"(one control period: {control_period_ms:g} ms)")
    return out


def _num(value, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _stats(stats: dict | None) -> str:
    stats = stats or {}
    return "".join(f"{_num(stats.get(k), 2):>8}" for k in ("p50", "p99", "max"))


def _bare_stepping(scenario, sim_s: float) -> tuple[float, float]:
    """Return (× real time of SimWorld.step, of bare stepSimulation) over ``sim_s``."""
    import pybullet as p

    from sim_bridge.scenario_world import world_config
    from sim_bridge.world import SimWorld
    world = SimWorld(world_config(scenario))
    try:
        steps = int(sim_s / world.dt_s)
        g, q = world.gripping_point_pose()
        started = time.perf_counter()
        for _ in range(steps):
            world.command_pose(g, q)
            world.step()
        world_x = sim_s / (time.perf_counter() - started)
        started = time.perf_counter()
        for _ in range(steps):
            p.stepSimulation(physicsClientId=world.c)
        bare_x = sim_s / (time.perf_counter() - started)
    finally:
        world.close()
    return world_x, bare_x


def bench_lockstep() -> dict:
    """In-process closed loop against the simulator alone and PyBullet alone, same scene."""
    scenario, path = _scenario(MAIN_JOB)
    result, _ = run_inproc(scenario, path, RunOptions())
    ours = result["real_time_factor"]
    world_x, bare_x = _bare_stepping(scenario, min(result["duration_s"], 10.0))
    out = {"scenario": MAIN_JOB, "ours_x_real_time": ours,
           "simulator_alone_x_real_time": round(world_x, 2),
           "pybullet_alone_x_real_time": round(bare_x, 2),
           "ratio": round(ours / world_x, 3), "ratio_is": "ours / simulator alone"}
    print(f"{'in-process closed loop':34}{ours:8.2f} × real time")
    print(f"{'simulator alone (SimWorld.step)':34}{world_x:8.2f} × real time")
    print(f"{'PyBullet alone (stepSimulation)':34}{bare_x:8.2f} × real time")
    print(f"{'ratio ours / simulator alone':34}{ours / world_x:8.3f}")
    return out


def z_noise_sigma_m(scenario, f_y_n: float = 0.75) -> float:
    """σ of one 1 kHz sample of z (4.26) from the simulated ATI's white noise, at the start.

    Propagates the per-axis σ through the wrench at the gripping point in the task frame
    (forces rotated, torque about ẑ including the lever of the sensor-to-gripping-point offset)
    and z = (τ + r_y·f_x)/f_y, linearised at f_x = 0, f_y = ``f_y_n``.
    """
    from sim_bridge.floats import rot
    from sim_bridge.scenario_world import world_config
    from sim_bridge.world import SimWorld
    config = world_config(scenario)
    world = SimWorld(config)
    try:
        s_pos, s_quat = world.wrist_sensor_pose()
        g_pos, _ = world.gripping_point_pose()
        T, R = world.task_frame(), rot(s_quat)
    finally:
        world.close()
    ati = config.ati
    sigma = np.array([*ati.noise_force_n, *ati.noise_torque_nm], float)
    r_y = -float((g_pos - world.surface_pose()[0]) @ T[:, 1])
    lever = s_pos - g_pos  # torque about the gripping point = τ_s + (s − g) × f
    x_hat, y_hat, z_hat = T[:, 0], T[:, 1], T[:, 2]
    # rows: d(f_x, f_y, τ)/d(sensor f, sensor τ)
    J = np.zeros((3, 6))
    J[0, :3], J[1, :3] = x_hat @ R, y_hat @ R
    J[2, :3] = np.cross(z_hat, lever) @ R  # ẑ·((s − g) × R f) = (ẑ × (s − g))·(R f)
    J[2, 3:] = z_hat @ R
    dz = np.array([r_y, 0.0, 1.0]) @ J / f_y_n  # z at f_x = 0: ∂z/∂f_y ∝ z, taken at z = r_x ≈ 0
    return float(np.sqrt(np.sum((dz * sigma) ** 2)))


def bench_estimator() -> dict:
    """RMS of r̂_x − r_x over ESTIMATOR_SEEDS against the Cramér–Rao bound, over time."""
    scenario, path = _scenario(ESTIMATION)
    sigma_z = z_noise_sigma_m(scenario)
    errors = {t: [] for t in ESTIMATOR_TIMES_S}
    for seed in ESTIMATOR_SEEDS:
        _, monitor = run_inproc(scenario, path, RunOptions(seed=seed))
        force = np.array(monitor.series["true_force"], float)
        onset = force[np.argmax(force[:, 2] > 0.3), 0] if np.any(force[:, 2] > 0.3) else None
        if onset is None:
            continue
        estimate = np.array(monitor.series["estimate"], float)
        truth = np.array(monitor.series["true"], float)
        for t in ESTIMATOR_TIMES_S:
            at = onset + t
            if at > estimate[-1, 0]:
                continue
            l_hat, th_hat = (np.interp(at, estimate[:, 0], estimate[:, k]) for k in (1, 2))
            l_true, th_true = (np.interp(at, truth[:, 0], truth[:, k]) for k in (1, 2))
            errors[t].append(l_hat * math.sin(th_hat) - l_true * math.sin(th_true))
    rows = []
    print(f"r̂_x after contact, {ESTIMATION}, {len(ESTIMATOR_SEEDS)} seeds; σ_z per 1 kHz sample "
          f"{sigma_z * 1e3:.2f} mm (the ATI's white noise through the geometry)")
    print(f"{'t [s]':>7}{'RMS [mm]':>10}{'Cramér–Rao [mm]':>17}{'RMS / bound':>13}")
    for t, e in errors.items():
        if not e:
            continue
        rms = float(np.sqrt(np.mean(np.square(e))))
        bound = sigma_z / math.sqrt(1000.0 * t)
        rows.append({"t_s": t, "rms_m": rms, "cramer_rao_m": bound, "ratio": rms / bound,
                     "runs": len(e)})
        print(f"{t:7.2f}{rms * 1e3:10.2f}{bound * 1e3:17.3f}{rms / bound:13.1f}")
    return {"scenario": ESTIMATION, "seeds": list(ESTIMATOR_SEEDS), "sigma_z_m": sigma_z,
            "rows": rows, "ratio_is": "RMS / Cramér–Rao bound"}
