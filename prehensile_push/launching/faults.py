"""`prehensile-push faults`: kill -9 each process in turn mid-task, respawn it, measure.

Over DDS with one OS process per node (run.py, as `launch --backend dds`), each trial starts the
whole system on a scenario, kills one process with SIGKILL at a random moment of estimation, a
pivot or a slide (fault_probe.py), and restarts it as a launch file's ``respawn=True`` would.
One row per killed process:

- ``rod_held``: true only if ``/sim/object_dropped`` (ground truth, scoring only) never became
  true in any trial (``null`` for the sim bridge: a restarted bridge is a new simulated world);
- ``goal_reached``: trials whose task still ended "done: goal reached";
- ``safe_hold_ms``: worst over the trials of the time from the kill until every node that
  consumes the dead stream reported its hold (its watchdog's onset; ``null`` if one never did:
  see ``not_held``); ``hold_ms_by_node`` the worst per node; ``hold_sim_ms_by_node`` the
  same holds on the nodes' clock (sim time, what the simulated rod moves in);
- ``resume_s``: worst time from the kill to the restarted process's first output;
- ``data_lost_s``: worst gap in that output stream (sim time; wall time for the bridge);
- ``node_died_from_input``: whether any other node exited on its own during a trial.

The recorder's two rows (``bag_recorder``: kill -9 and respawn; ``bag_recorder_disk_full``: its
disk fills) measure from the bags it wrote instead: recorder_faults.py.

Hostile rows (hostile.py, ``--hostile`` or faults named ``KIND:TARGET``, e.g.
``flood:/wrist_ft/wrench``): a peer process writes bad samples instead of a kill; the same
columns (the kill's hold, resume and data lost are "—"), plus ``cpu_under_flood_percent`` (the
worst reader's CPU under the attack) beside ``cpu_normal_percent`` (the same node before it),
``flooder_cpu_percent``, ``rejects_by_node`` and ``max_log_lines_per_s``.

``--json PATH`` writes {"rows": [...], "trials": N, "machine": {...}, "trial_results": ...}.
"""
import argparse
import json
import os
import random
import sys
import shutil
import time
from contextlib import nullcontext
from pathlib import Path

from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario

from .fault_probe import MOMENTS, FaultTrial
from .hostile import (DEFAULT_HOSTILE, format_hostile_table, is_hostile, parse,
                      run_hostile_trial, summarize_hostile)
from .recorder_faults import (DISK_FULL, RECORDER, RECORDER_FAULTS, RecorderTrial,
                              recorder_process, small_tmpfs, tmpfs_unavailable)

#: Every process of the system, in the order they are killed; "none" is the baseline row (the
#: same scenarios, nothing killed), to tell a fault's effect from the run's own outcome.
FAULTS = ("none", "ft_compensator", "state_estimator", "trajectory_planner",
          "admittance_controller", "grasp_controller", "sim_bridge") + RECORDER_FAULTS
#: The scenario each moment is found in.
SCENARIOS = {"estimation": "p1_to_minus45", "pivot": "p1_to_minus45", "slide": "s_to_10cm"}


def run_trial(fault: str, moment: str, rng: random.Random, log_dir: Path) -> dict:
    """Run one trial over DDS; return its measures and outcome."""
    from .run import RunOptions, run_dds
    path = scenario_file(SCENARIOS[moment])
    scenario = load_scenario(path)
    respawn, extra, disk = () if fault == "none" else (fault,), (), nullcontext()
    if fault in RECORDER_FAULTS:
        bag_root = log_dir / "bags"
        bag_root.mkdir(parents=True, exist_ok=True)
        trial = RecorderTrial(fault, moment, rng, bag_root)
        extra = (recorder_process(bag_root),)
        respawn = (RECORDER,) if fault == RECORDER else ()  # a full disk stays full
        if fault == DISK_FULL:
            disk = small_tmpfs(bag_root)
    else:
        trial = FaultTrial(fault, moment, rng)
    options = RunOptions(backend="dds", log_dir=str(log_dir), respawn=respawn, hook=trial,
                         extra_processes=extra)
    with disk:
        result, _monitor = run_dds(scenario, str(path), options)
        measures = trial.measures()  # the bags are read before the tmpfs goes
        if fault == DISK_FULL:  # keep the bag for a look after the run
            shutil.copytree(bag_root, log_dir / "bags_from_tmpfs", dirs_exist_ok=True)
    measures.update({
        "fault": fault, "moment": moment, "scenario": scenario.name,
        "rod_held": not result["object_dropped"],
        "goal_reached": result.get("phase") == "done" and result.get("reason") == "goal reached",
        "success": bool(result.get("success")), "phase": result.get("phase"),
        "reason": result.get("reason"), "min_grip_n": result.get("min_grip_n"),
        "min_commanded_clearance_m": result.get("min_commanded_clearance_m"),
        # the recorder stopping on a full disk is the trial's subject, not a node dying
        "nodes_exited": [n for n in result.get("nodes_exited", []) if n != RECORDER],
        "respawns": len(result.get("respawns", [])), "logs": str(log_dir)})
    return measures


def _worst(values):
    values = [v for v in values if v is not None]
    return max(values) if values else None


def summarize(fault: str, trials: list[dict]) -> dict:
    """Return the row of one fault over its trials (the public keys first)."""
    killed = [t for t in trials if t["killed"]]
    held_everywhere = all(not t["not_held"] for t in killed)
    by_node: dict[str, float] = {}
    sim_by_node: dict[str, float] = {}
    for t in killed:
        for node, ms in t["hold_ms"].items():
            by_node[node] = max(ms, by_node.get(node, ms))
        for node, ms in t.get("hold_sim_ms", {}).items():
            sim_by_node[node] = max(ms, sim_by_node.get(node, ms))
    grips = [t["min_grip_n"] for t in trials if t["min_grip_n"] is not None]
    clearances = [t["min_commanded_clearance_m"] for t in trials
                  if t["min_commanded_clearance_m"] is not None]
    return {
        "fault": fault, "trials": len(trials),
        "rod_held": None if fault == "sim_bridge" else all(t["rod_held"] for t in trials),
        "goal_reached": sum(t["goal_reached"] for t in trials),
        "safe_hold_ms": _worst(t["safe_hold_ms"] for t in killed) if held_everywhere else None,
        "resume_s": _worst(t["resume_s"] for t in killed),
        "data_lost_s": _worst(t["data_lost_s"] for t in killed),
        "node_died_from_input": any(t["nodes_exited"] for t in trials),
        "killed": len(killed), "moments": sorted({t["moment"] for t in trials}),
        "hold_ms_by_node": by_node,
        "hold_sim_ms_by_node": sim_by_node,
        "safe_hold_sim_ms": max(sim_by_node.values()) if sim_by_node and held_everywhere
        else None,
        "not_held": sorted({n for t in killed for n in t["not_held"]}),
        "min_grip_n": min(grips) if grips else None,
        "min_commanded_clearance_m": min(clearances) if clearances else None,
        "ends": sorted({f"{t['phase']}: {t['reason']}" for t in trials}),
        **(_recorder_columns(fault, trials) if fault in RECORDER_FAULTS else {}),
    }


def _recorder_columns(fault: str, trials: list[dict]) -> dict:
    """Whether every bag read back; for the full disk, whether the recorder stopped cleanly."""
    bags = [b for t in trials for b in t["bags"]]
    out = {"bags_readable": bool(bags) and all(b["readable"] for b in bags),
           "bags": len(bags), "traceback_in_log": any(t["traceback_in_log"] for t in trials)}
    if fault == DISK_FULL:
        out["stopped_cleanly"] = all(t["recorder_exit_code"] == 1 and t["recorder_error"]
                                     and not t["traceback_in_log"] for t in trials)
        out["recorder_errors"] = sorted({t["recorder_error"] or "" for t in trials})
    return out


def run_matrix(faults, trials: int, moments, seed: int, log_root: Path,
               progress=None) -> dict:
    """Run ``trials`` per fault (moments in turn); return the table and the raw trials."""
    rng = random.Random(seed)
    load_before = os.getloadavg()
    started = time.monotonic()
    rows, raw = [], []
    for fault_index, fault in enumerate(faults):
        results = []
        for index in range(trials):
            if is_hostile(fault):
                name = fault.replace(":", "-").replace("/", "_")
                results.append(run_hostile_trial(fault, rng, log_root / f"{name}-{index}"))
                if progress is not None:
                    progress(results[-1])
                continue
            # moments in turn, offset per fault: one trial each still covers every moment
            moment = moments[(fault_index + index) % len(moments)]
            if fault == "none":  # the baseline: each scenario in turn (no kill, no moment)
                moment = ("pivot", "slide")[index % 2]
            trial = run_trial(fault, moment, rng, log_root / f"{fault}-{index}")
            results.append(trial)
            if progress is not None:
                progress(trial)
        raw += results
        rows.append(summarize_hostile(fault, results) if is_hostile(fault)
                    else summarize(fault, results))
    return {"rows": rows, "trials": trials, "seed": seed, "moments": list(moments),
            "machine": {"cpus": os.cpu_count(), "load_before": [round(v, 2) for v in load_before],
                        "load_after": [round(v, 2) for v in os.getloadavg()],
                        "wall_s": round(time.monotonic() - started, 1)},
            "trial_results": raw}


def _cell(value) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "NO"
    return f"{value:g}" if isinstance(value, float) else str(value)


def format_table(report: dict) -> str:
    """Return the rows as a Markdown table."""
    lines = ["| fault (kill -9, respawn) | trials | rod held | goal reached "
             "| safe hold ms (worst) | in sim time | resume s | data lost s "
             "| node died from input |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in [r for r in report["rows"] if not is_hostile(r["fault"])]:
        held = "not judged" if row["fault"] == "sim_bridge" else _cell(row["rod_held"])
        if row["fault"] == "none":
            lines.append(f"| none (baseline) | {row['trials']} | {held} | {row['goal_reached']} "
                         "| — | — | — | — | " + ("YES" if row["node_died_from_input"] else "no")
                         + " |")
            continue
        hold = _cell(row["safe_hold_ms"]) if not row["not_held"] else \
            f"— (no hold from {', '.join(row['not_held'])})"
        lines.append(f"| {row['fault']} | {row['trials']} | {held} | {row['goal_reached']} | "
                     f"{hold} | {_cell(row.get('safe_hold_sim_ms'))} | "
                     f"{_cell(row['resume_s'])} | {_cell(row['data_lost_s'])} | "
                     f"{'YES' if row['node_died_from_input'] else 'no'} |")
    hostile = [r for r in report["rows"] if is_hostile(r["fault"])]
    if len(hostile) == len(report["rows"]):
        lines = []  # hostile rows only: no kill table
    if hostile:
        lines += ["", format_hostile_table(hostile)] if lines else [format_hostile_table(hostile)]
    machine = report["machine"]
    lines.append(f"\n{report['trials']} trial(s) per fault, moments {', '.join(report['moments'])}"
                 f"; {machine['cpus']} CPUs, load {machine['load_before'][0]:.1f} before, "
                 f"{machine['load_after'][0]:.1f} after; {machine['wall_s']:.0f} s")
    return "\n".join(lines)


def faults_main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="prehensile-push faults",
        description="Kill -9 each process mid-task over DDS, respawn it, and measure the holds, "
                    "the rejoining and the outcome (ground truth scores the rod); --hostile: "
                    "a peer process writes bad samples to the nodes' topics instead.")
    parser.add_argument("--trials", type=int, default=1, help="trials per fault (default 1)")
    parser.add_argument("--faults", default=",".join(FAULTS),
                        help=f"comma-separated processes to kill (default: {','.join(FAULTS)})"
                             ", or attacks KIND:TARGET (KIND: malformed, nan, stamps, frame_id, "
                             "flood; TARGET: a topic, a node or all)")
    parser.add_argument("--moments", default=",".join(MOMENTS),
                        help="comma-separated moments taken in turn per trial: estimation, "
                             "pivot, slide (default: all three)")
    parser.add_argument("--hostile", action="store_true",
                        help="add the hostile-peer rows: " + ", ".join(DEFAULT_HOSTILE)
                        + " (any KIND:TARGET may also be named in --faults)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the kill moments")
    parser.add_argument("--json", help="write the table and every trial's numbers here")
    parser.add_argument("--log-dir", default="results/faults_logs",
                        help="node logs, one directory per trial")
    args = parser.parse_args(argv)
    faults = [f.strip() for f in args.faults.split(",") if f.strip()]
    if args.hostile:  # alone: the baseline and the hostile rows; with --faults: those too
        faults = (["none"] if args.faults == ",".join(FAULTS) else faults) \
            + list(DEFAULT_HOSTILE)
    moments = [m.strip() for m in args.moments.split(",") if m.strip()]
    bad = [m for m in moments if m not in MOMENTS]
    for fault in faults:
        try:
            if is_hostile(fault):
                parse(fault)
            elif fault not in FAULTS:
                bad.append(fault)
        except ValueError as exc:
            bad.append(str(exc))
    if bad or args.trials < 1 or not faults or not moments:
        print(f"error: unknown fault or moment {bad}, or --trials < 1 (faults: "
              f"{', '.join(FAULTS)}; moments: {', '.join(MOMENTS)})", file=sys.stderr)
        return 2
    if DISK_FULL in faults and tmpfs_unavailable():
        print(f"note: skipping {DISK_FULL}: {tmpfs_unavailable()}", file=sys.stderr)
        faults.remove(DISK_FULL)
        if not faults:
            return 0
    from prehensile_push.ros.runner import _sigterm_as_interrupt, configure_logging
    configure_logging()
    _sigterm_as_interrupt()

    def progress(trial: dict) -> None:
        if is_hostile(trial["fault"]):
            print(f"{trial['fault']} during {trial['phase_at_attack']}: CPU "
                  f"{trial['cpu_normal_percent']} -> {trial['cpu_under_attack_percent']} %, "
                  f"rejects {trial['rejects']}, end {trial['phase']}: {trial['reason']}",
                  file=sys.stderr)
            return
        print(f"{trial['fault']} killed during {trial['phase_at_kill']}: held "
              f"{trial['hold_ms']} ms, resumed {trial['resume_s']} s, end "
              f"{trial['phase']}: {trial['reason']}", file=sys.stderr)
    report = run_matrix(faults, args.trials, moments, args.seed, Path(args.log_dir), progress)
    print(format_table(report))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(report, indent=1))
    return 0
