"""`prehensile-push bench frontier`: the real-time trade-off, measured, so the default is chosen.

Our DDS executor waits on data for one *batch period* (``PREHENSILE_PUSH_DDS_BATCH_MS``) and then
takes everything that came in: a longer period wakes each process less often (less CPU) but
delivers data and fires sim-time timers up to one period later; `containers` puts the five
controllers in one process (Cyclone's local delivery, one executor) against one process per
node. This section runs the main job (``bench loops``) at each batch period × layout, one after
the other in one invocation, and prints each run's figures beside issue 12's limits:

- real-time factor ≥ 0.98 (sim over wall time while the system runs);
- every loop ≥ 99 % of its nominal rate;
- timer period p99 ≤ nominal + 2 ms (the 100 Hz loops, sim time);
- total CPU of all node processes ≤ 100 % of one core;
- wrench-to-/arm/pose_command latency p99 ≤ one control period + 2 ms.

Asserts nothing: the figures depend on the machine's load, printed with them.
"""
import os
from pathlib import Path

from prehensile_push.bench_run import NOMINAL_HZ, bench_loops

BATCH_PERIODS_MS = (1.0, 2.0, 5.0, 10.0)
LAYOUTS = ("processes", "containers")
TIMED_NODES = ("admittance_controller", "state_estimator", "trajectory_planner")
RTF_MIN = 0.98
RATE_RATIO_MIN = 0.99
PERIOD_SLACK_MS = 2.0
CPU_MAX_PERCENT = 100.0


def _load() -> float:
    """Return the 1-minute load average (a quiet machine is below 1 on these 2 cores)."""
    return round(os.getloadavg()[0], 2)


def frontier_row(loops: dict, batch_ms: float, load_before: float) -> dict:
    """Reduce one ``bench_loops`` result to the frontier's figures and the goals each meets."""
    ratios = [n["ratio"] for n in loops["nodes"].values() if n["ratio"] is not None]
    p99s = [(loops["nodes"][name]["period_ms"] or {}).get("p99") for name in TIMED_NODES]
    p99s = [p for p in p99s if p is not None]
    nominal_period_ms = 1e3 / NOMINAL_HZ["admittance_controller"]
    latency = loops.get("wrench_to_command_latency_ms") or {}
    row = {"batch_ms": batch_ms, "layout": loops["layout"], "load_before": load_before,
           "real_time_factor": loops["real_time_factor"],
           "min_rate_ratio": min(ratios) if len(ratios) == len(NOMINAL_HZ) else None,
           "timer_p99_ms": max(p99s) if p99s else None,
           "cpu_percent_total": loops["cpu_percent_total"],
           "cpu_s_per_sim_s": loops["cpu_s_per_sim_s"],
           "latency_p99_ms": latency.get("p99"), "latency_p50_ms": latency.get("p50"),
           "goal_reached": loops["goal_reached"]}
    row["meets"] = {
        "real_time": row["real_time_factor"] is not None
        and row["real_time_factor"] >= RTF_MIN,
        "rates": row["min_rate_ratio"] is not None and row["min_rate_ratio"] >= RATE_RATIO_MIN,
        "timer_p99": row["timer_p99_ms"] is not None
        and row["timer_p99_ms"] <= nominal_period_ms + PERIOD_SLACK_MS,
        "cpu": row["cpu_percent_total"] <= CPU_MAX_PERCENT,
        "latency": row["latency_p99_ms"] is not None
        and row["latency_p99_ms"] <= loops["control_period_ms"] + PERIOD_SLACK_MS}
    return row


def machine_speed_x() -> float:
    """Bare PyBullet stepping of the main job's scene, × real time: this machine's speed today.

    A cloud VM's single-core speed varies between days (measured here: 4.7× one day, 3.4× the
    next, same code), so each frontier prints it beside its rows.
    """
    from prehensile_push.bench_run import MAIN_JOB, _bare_stepping, _scenario
    scenario, _ = _scenario(MAIN_JOB)
    return round(_bare_stepping(scenario, 5.0)[1], 2)


def bench_frontier(backend: str = "dds", batch_periods_ms=BATCH_PERIODS_MS,
                   layouts=LAYOUTS, repeats: int = 1) -> dict:
    """Run ``bench loops`` at every batch period × layout; print every run's row.

    Each configuration runs ``repeats`` times, interleaved: a slow minute of the machine hits
    every configuration alike.
    """
    rows = []
    speed_before = machine_speed_x()
    print(f"machine: bare stepSimulation × {speed_before} real time (load {_load()})")
    saved = os.environ.get("PREHENSILE_PUSH_DDS_BATCH_MS")
    try:
        for repeat in range(repeats):
            for layout in layouts:
                for batch_ms in batch_periods_ms:
                    os.environ["PREHENSILE_PUSH_DDS_BATCH_MS"] = f"{batch_ms:g}"
                    load_before = _load()
                    print(f"\n-- batch period {batch_ms:g} ms, {layout}, run {repeat + 1} "
                          f"(load {load_before}) --")
                    row = frontier_row(bench_loops(backend, layout), batch_ms, load_before)
                    rows.append(dict(row, repeat=repeat + 1))
    finally:
        if saved is None:
            os.environ.pop("PREHENSILE_PUSH_DDS_BATCH_MS", None)
        else:
            os.environ["PREHENSILE_PUSH_DDS_BATCH_MS"] = saved
    print_frontier(rows)
    speed_after = machine_speed_x()
    print(f"machine: bare stepSimulation × {speed_before} before, × {speed_after} after")
    return {"backend": backend, "rows": rows, "machine_speed_x": [speed_before, speed_after],
            "limits": {"real_time_factor_min": RTF_MIN, "rate_ratio_min": RATE_RATIO_MIN,
                       "timer_p99_max_ms": 1e3 / NOMINAL_HZ["admittance_controller"]
                       + PERIOD_SLACK_MS, "cpu_percent_total_max": CPU_MAX_PERCENT,
                       "latency_p99_max_ms": 1e3 / NOMINAL_HZ["admittance_controller"]
                       + PERIOD_SLACK_MS}}


def print_frontier(rows: list[dict]) -> None:
    """One line per run; a goal missed is marked with ``*``."""
    print(f"\n{'batch':>6} {'layout':11}{'load':>6}{'× real':>8}{'min rate':>9}"
          f"{'timer p99':>10}{'CPU %':>7}{'CPU s/s':>8}{'lat p99':>8}{'goal':>6}")
    print(f"{'[ms]':>6} {'':11}{'':>6}{'≥0.98':>8}{'≥0.99':>9}{'≤12 ms':>10}{'≤100':>7}"
          f"{'':>8}{'≤12 ms':>8}")
    for r in rows:
        m = r["meets"]

        def cell(value, ok: bool, width: int, digits: int = 2) -> str:
            text = "-" if value is None else f"{value:.{digits}f}"
            return f"{text + ('' if ok else '*'):>{width}}"
        print(f"{r['batch_ms']:6g} {r['layout']:11}{r['load_before']:6.2f}"
              f"{cell(r['real_time_factor'], m['real_time'], 8)}"
              f"{cell(r['min_rate_ratio'], m['rates'], 9, 3)}"
              f"{cell(r['timer_p99_ms'], m['timer_p99'], 10, 1)}"
              f"{cell(r['cpu_percent_total'], m['cpu'], 7, 0)}"
              f"{r['cpu_s_per_sim_s']:8.2f}"
              f"{cell(r['latency_p99_ms'], m['latency'], 8, 1)}"
              f"{'yes' if r['goal_reached'] else 'no':>6}")
    print("* = misses issue 12's limit; CPU s/s = CPU seconds of all nodes per simulated second")


def write_markdown(rows: list[dict], path: Path) -> None:
    """Write the same table as Markdown, for the README."""
    lines = ["| batch [ms] | layout | load | × real time | min rate | timer p99 [ms] | "
             "CPU % | CPU s / sim s | latency p99 [ms] |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        m = r["meets"]

        def cell(value, ok: bool, digits: int = 2) -> str:
            text = "–" if value is None else f"{value:.{digits}f}"
            return text if ok else f"**{text}**"
        lines.append(f"| {r['batch_ms']:g} | {r['layout']} | {r['load_before']:.2f} | "
                     f"{cell(r['real_time_factor'], m['real_time'])} | "
                     f"{cell(r['min_rate_ratio'], m['rates'], 3)} | "
                     f"{cell(r['timer_p99_ms'], m['timer_p99'], 1)} | "
                     f"{cell(r['cpu_percent_total'], m['cpu'], 0)} | "
                     f"{r['cpu_s_per_sim_s']:.2f} | "
                     f"{cell(r['latency_p99_ms'], m['latency'], 1)} |")
    path.write_text("\n".join(lines) + "\n")
