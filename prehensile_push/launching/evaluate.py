"""`prehensile-push evaluate`: Monte-Carlo trials of chapter 5, closed loop vs open loop.

    prehensile-push evaluate [--experiments NAME ...] [--trials N] [--seed S] [--jobs J]
                             [--json OUT] [--plots DIR]

Experiments (thesis chapter 5; default: all but random): estimation (6 per angle at five
angles), S (20 each to 6 and 10 cm), P1 (30 each to −45° and −60°), P1+2 (20 each to −45° and
−60° from positive angles), perturbation (10, pushed back at a progress drawn in 0.3–0.7),
materials (10 PLA and 10 wood, P1+2 to −45°), random (20 (initial, goal) pairs for `auto`),
random_both and random_both_one_grasp (the same 20 pairs with both goals for `auto`: the grasp's
orientation rule kept, and waived for S; README "Plans from any start").
--trials N sets the number per case. Every trial runs on the in-process transport (lockstep);
the ones with a goal also run the open-loop baseline on the identical draws
(nodes/open_loop_baseline.py).
The same --seed gives the same trials (launching/trials.py). A trial succeeds when the task
ended `done` in time with the rod held and the true final state within the scenario's
tolerances of the goal (estimation: the estimate within them of the truth); a start the planner
refuses counts as `refused`, not as a failure.
"""

import argparse
import json
import math
import os
import sys
import tempfile
import time
from multiprocessing import get_context
from pathlib import Path

import yaml

from .evaluation_report import VARIANTS, plots, table
from .stats import summarize
from .trials import (
    EXPERIMENTS,
    PLANNER_PARAMETERS,
    THESIS_EXPERIMENTS,
    Trial,
    controller_scenario,
    generate_trials,
    world_scenario,
)

NO_EFFECT_DEG = 0.5
SERIES_PERIOD_S = 0.1  # θ(t), l(t) kept for the plots at 10 Hz


def _downsample(series: list, period: float) -> list:
    out, next_t = [], -math.inf
    for row in series:
        if row[0] >= next_t:
            out.append([round(row[0], 3), round(row[1], 5), round(math.degrees(row[2]), 3)])
            next_t = row[0] + period
    return out


def push_back_deg(trial: Trial, true_series: list, duration_s: float) -> float | None:
    """Return how far the perturbation moved θ back [deg].

    The trigger found in the truth series by the
    bridge's own rule (scenario_world.ProgressTriggers, from the trial's true start), then the
    largest move against the goal over the push and 1 s after it. None if it never fired.
    """
    if trial.at_progress is None or trial.goal_theta_deg is None:
        return None
    th0, th_d = math.radians(trial.initial_theta_deg), math.radians(trial.goal_theta_deg)
    direction = 1.0 if th_d > th0 else -1.0
    start = next(
        ((t, th) for t, _, th in true_series if (th - th0) / (th_d - th0) >= trial.at_progress),
        None,
    )
    if start is None:
        return None
    t0, th_at = start
    back = [
        -(th - th_at) * direction for t, _, th in true_series if t0 <= t <= t0 + duration_s + 1.0
    ]
    return math.degrees(max([0.0] + back))


def run_trial(job: tuple) -> dict:
    """One trial on one variant (closed_loop | baseline): its record for the report.

    ``job``: (trial, variant) or (trial, variant, overrides), overrides {node: {name: value}}
    laid over the trial's own node parameters (``--param``).
    """
    import logging

    logging.disable(logging.WARNING)
    from prehensile_push.launching.run import RunOptions, run_inproc

    trial, variant, overrides = (*job, {})[:3]
    nominal, world = controller_scenario(trial), world_scenario(trial)
    node_parameters = {
        "sim_bridge": {"seed": trial.sim_seed, "grip_friction_scale": trial.grip_friction_scale},
        "state_estimator": {"seed": trial.estimator_seed},
        "trajectory_planner": dict(PLANNER_PARAMETERS.get(trial.case, {})),
    }
    for node, values in overrides.items():
        node_parameters[node] = {**node_parameters.get(node, {}), **values}
    if variant == "baseline":
        node_parameters["open_loop_baseline"] = {
            "primitive": trial.primitive,
            "nominal_l_m": trial.nominal_l_m,
            "nominal_theta_deg": trial.nominal_theta_deg,
        }
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="pp-eval-") as tmp:
        path = str(Path(tmp) / f"{trial.case}.yaml")  # the bridge's scenario: the draws
        Path(path).write_text(yaml.safe_dump(world.to_dict(), sort_keys=False))
        result, monitor = run_inproc(
            nominal,
            path,
            RunOptions(
                seed=trial.sim_seed,
                node_parameters=node_parameters,
                system="open_loop_baseline" if variant == "baseline" else "closed_loop",
            ),
        )
    wall = time.monotonic() - started
    reason = str(result["reason"] or "")
    refused = result["phase"] == "failed" and reason.startswith("goal unreachable")
    error, est = result["error"], result["estimate_error"]
    tol_l, tol_th = result["tolerances"]["l_mm"], result["tolerances"]["theta_deg"]
    held = not result["object_dropped"]
    in_time = result["phase"] == "done" and result["duration_s"] <= nominal.timeout_s
    if trial.primitive == "none":
        success = (
            in_time and held and bool(est) and est["l_mm"] <= tol_l and est["theta_deg"] <= tol_th
        )
    else:
        success = (
            in_time
            and held
            and bool(error)
            and error.get("l_mm", 0.0) <= tol_l
            and error.get("theta_deg", 0.0) <= tol_th
        )
    executing = [t for t, phase, _ in monitor.phases if phase == "executing"]
    t_exec = executing[0] if executing else None
    grips = [g for t, g in monitor.series["grip"] if t_exec is not None and t >= t_exec]
    true_series = monitor.series["true"]
    push = (
        push_back_deg(trial, true_series, world.perturbations[0].duration_s)
        if world.perturbations
        else None
    )
    outcome = (
        "refused" if refused else "success" if success else "dropped" if not held else "failed"
    )
    return {
        "experiment": trial.experiment,
        "case": trial.case,
        "index": trial.index,
        "variant": variant,
        "trial": trial.to_dict(),
        "outcome": outcome,
        "success": bool(success),
        "reason": reason,
        "phase": result["phase"],
        "dropped": not held,
        "plan": result["plan"],
        "l_error_mm": error.get("l_mm"),
        "theta_error_deg": error.get("theta_deg"),
        "estimate_l_error_mm": est.get("l_mm"),
        "estimate_theta_error_deg": est.get("theta_deg"),
        "time_to_goal_s": result["duration_s"] if success else None,
        "final_grip_n": result["final_grip_n"],
        "peak_grip_n": max(grips) if grips else None,
        "push_back_deg": push,
        "no_effect": None if trial.at_progress is None else (push is None or push < NO_EFFECT_DEG),
        "final_true": result["final_true"],
        "final_estimate": result["final_estimate"],
        "duration_s": result["duration_s"],
        "wall_time_s": round(wall, 2),
        "series": _downsample(true_series, SERIES_PERIOD_S),
    }


def jobs_of(trials: list[Trial], overrides: dict | None = None,
            baseline: bool = True) -> list[tuple]:
    """Every (trial, variant, overrides) to run: the baseline on the identical trials.

    Not for estimation (no goal) nor for ``auto`` (the baseline follows one primitive's path:
    nodes/open_loop_baseline.py refuses ``auto``), nor with ``baseline`` False.
    """
    return [
        (t, v, overrides or {}) for t in trials for v in VARIANTS
        if v == "closed_loop" or (baseline and t.primitive not in ("none", "auto"))
    ]


def parse_param(text: str) -> tuple[str, str, object]:
    """Return (node, name, value) of ``--param NODE.NAME=VALUE`` (VALUE read as ``-p`` reads it).

    Raises ValueError on a malformed argument.
    """
    from prehensile_push.ros.parameters import ParameterError, value_from_text
    key, sep, raw = text.partition("=")
    node, dot, name = key.partition(".")
    if not sep or not dot or not node or not name:
        raise ValueError(f"--param {text!r}: expected NODE.NAME=VALUE, e.g. "
                         f"state_estimator.bias_sigma0_nm=0")
    try:
        return node, name, value_from_text(raw)
    except ParameterError as exc:
        raise ValueError(f"--param {text!r}: {exc}") from None


def checked_param(node: str, name: str, value: object) -> object:
    """Return ``value`` for ``node``'s ``name`` (an int where a float is declared: as float).

    Raises ValueError unless ``node`` declares ``name`` and ``value`` has its type and range.

    A node ignores a parameter it does not declare, so a misspelt ``--param`` would run the
    whole evaluation unchanged: it is refused here, before any trial.
    """
    import difflib
    import importlib

    from prehensile_push.system import node_spec

    try:
        spec = node_spec(node)
    except KeyError:
        raise ValueError(f"--param: no node {node!r}") from None
    declared = {p.name: p for p in importlib.import_module(
        spec.node_class.partition(":")[0]).PARAMS}
    if name not in declared:
        near = difflib.get_close_matches(name, declared, n=3)
        raise ValueError(f"--param: {node} declares no {name!r}"
                         + (f" (did you mean {', '.join(near)}?)" if near else ""))
    param = declared[name]
    if isinstance(param.default, float) and type(value) is int:
        value = float(value)
    if type(value) is not type(param.default):
        raise ValueError(f"--param {node}.{name}: {value!r} is not a "
                         f"{type(param.default).__name__} ({param.description})")
    if not param.in_range(value):
        raise ValueError(f"--param {node}.{name}: {value!r} outside [{param.low}, "
                         f"{param.high}] ({param.description})")
    return value


def run_jobs(jobs: list[tuple], processes: int, progress: bool = True) -> list[dict]:
    from tqdm import tqdm

    records = []
    bar = tqdm(
        total=len(jobs),
        desc="trials",
        unit="run",
        file=sys.stderr,
        disable=not progress,
        bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}<{remaining} ETA, {rate_fmt}]",
    )
    if processes <= 1:
        for job in jobs:
            records.append(run_trial(job))
            bar.update()
    else:
        # fork: each worker runs whole trials; chunksize 1 keeps the long ones from queueing
        with get_context("fork").Pool(processes, maxtasksperchild=20) as pool:
            for record in pool.imap_unordered(run_trial, jobs, chunksize=1):
                records.append(record)
                bar.update()
    bar.close()
    order = {(job[0].experiment, job[0].case, job[0].index, job[1]): k
             for k, job in enumerate(jobs)}
    return sorted(
        records, key=lambda r: order[(r["experiment"], r["case"], r["index"], r["variant"])]
    )


def report(records: list[dict], trials: list[Trial], seed: int) -> dict:
    """Return the public JSON (issue 10).

    Keys: trials, seed, experiments {name: {trials, closed_loop,
    baseline}}, and closed_loop / baseline pooled over all experiments; plus `runs` (per trial).
    """
    def by(variant, exp=None):
        return [r for r in records
                if r["variant"] == variant and (exp is None or r["experiment"] == exp)]

    experiments = {}
    for name in dict.fromkeys(t.experiment for t in trials):
        n = sum(t.experiment == name for t in trials)
        base = by("baseline", name)
        experiments[name] = {
            "trials": n,
            "closed_loop": summarize(by("closed_loop", name)),
            "baseline": summarize(base) if base else None,
            "cases": sorted(dict.fromkeys(t.case for t in trials if t.experiment == name)),
        }
    base_all = by("baseline")
    return {
        "trials": len(trials),
        "seed": seed,
        "experiments": experiments,
        "closed_loop": summarize(by("closed_loop")),
        "baseline": summarize(base_all) if base_all else None,
        "runs": [{k: v for k, v in r.items() if k != "series"} for r in records],
    }


def evaluate(
    experiments: list[str], trials: int | None, seed: int, jobs: int, progress: bool = True,
    overrides: dict | None = None, baseline: bool = True,
) -> tuple[dict, list[dict]]:
    trial_list = generate_trials(experiments, seed, trials)
    records = run_jobs(jobs_of(trial_list, overrides, baseline), jobs, progress)
    doc = report(records, trial_list, seed)
    doc["node_parameters"] = overrides or {}
    return doc, records


def evaluate_main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="prehensile-push evaluate",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--experiments",
        nargs="+",
        default=list(THESIS_EXPERIMENTS),
        choices=list(EXPERIMENTS),
        metavar="NAME",
        help=f"of {', '.join(EXPERIMENTS)} (default: {' '.join(THESIS_EXPERIMENTS)})",
    )
    parser.add_argument(
        "--trials", type=int, default=None, help="trials per case (default: the thesis's)"
    )
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="parallel processes (default: all cores)",
    )
    parser.add_argument("--json", default=None, help="write the report here")
    parser.add_argument(
        "--plots", default=None, help="write histograms and θ(t) figures into this directory"
    )
    parser.add_argument(
        "--fixed", nargs="*", default=None, metavar="SCENARIO",
        help="instead of randomized trials: these scenarios (default: all shipped) as they are, "
             "on --seeds, one table row per run (what `batch` runs)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2],
                        help="with --fixed: the seeds each scenario runs on")
    parser.add_argument(
        "--param", action="append", default=[], metavar="NODE.NAME=VALUE",
        help="a node parameter for every trial, over the trials' own (repeatable), e.g. "
             "state_estimator.bias_sigma0_nm=0 for an ablation; the report records them")
    parser.add_argument("--no-baseline", action="store_true",
                        help="run the closed loop only (no open-loop baseline runs)")
    args = parser.parse_args(argv)
    overrides: dict[str, dict] = {}
    for text in args.param:
        try:
            node, name, value = parse_param(text)
            value = checked_param(node, name, value)
        except (ValueError, yaml.YAMLError) as error:
            parser.error(str(error))
        overrides.setdefault(node, {})[name] = value
    if args.fixed is not None:
        from .batch import run_fixed
        return run_fixed(args.fixed, args.seeds, max(1, args.jobs),
                         args.json or "results/batch.json")
    if args.trials is not None and args.trials < 1:
        parser.error("--trials must be at least 1")
    started = time.monotonic()
    doc, records = evaluate(args.experiments, args.trials, args.seed, max(1, args.jobs),
                            overrides=overrides, baseline=not args.no_baseline)
    doc["wall_time_s"] = round(time.monotonic() - started, 1)
    doc["jobs"] = max(1, args.jobs)
    print(table(doc))
    print(
        f"\n{doc['trials']} trials, {len(records)} runs in {doc['wall_time_s']:.0f} s "
        f"on {doc['jobs']} processes"
    )
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(doc, indent=2))
        print(f"report in {args.json}")
    if args.plots:
        for path in plots(records, doc, args.plots):
            print(f"plot {path}")
    return 0
