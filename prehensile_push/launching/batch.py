"""Fixed runs: scenarios as they are × seeds in lockstep, in parallel processes, one table.

    prehensile-push evaluate --fixed [SCENARIO ...] [--seeds 1 2 3] [--jobs 2] [--json OUT]
    prehensile-push batch [SCENARIO ...] [--seeds 1 2 3] [--jobs 2] [--out OUT]   (the alias)

With no scenario given, every file in config/scenarios/ runs, from its own start (no
randomization: that is what `evaluate`'s trials do). Prints a markdown table (one row per run)
and a summary; writes all results as JSON (default results/batch.json). `batch` is kept as a
thin alias of `evaluate --fixed` for the commands already written down.
"""
import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from prehensile_push.paths import share_dir


def _one(args: tuple[str, int]) -> dict:
    import logging
    logging.disable(logging.WARNING)  # a batch prints its own table
    from prehensile_push.launching.run import RunOptions, run_inproc
    from prehensile_push.scenarios import load_scenario
    path, seed = args
    result, _ = run_inproc(load_scenario(path), path, RunOptions(seed=seed))
    return result


def _fmt(value, digits=2) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    return f"{value:.{digits}f}"


def table(results: list[dict]) -> str:
    rows = ["| scenario | seed | success | error l [mm] | error θ [°] | est. error l [mm] "
            "| est. error θ [°] | final grip [N] | duration [s] |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(results, key=lambda r: (r["scenario"], r["seed"])):
        success = 'yes' if r['success'] else 'NO: ' + str(r['reason'])
        rows.append(f"| {r['scenario']} | {r['seed']} | {success} | "
                    f"{_fmt(r['error'].get('l_mm'))} | {_fmt(r['error'].get('theta_deg'))} | "
                    f"{_fmt(r['estimate_error'].get('l_mm'))} | "
                    f"{_fmt(r['estimate_error'].get('theta_deg'))} | "
                    f"{_fmt(r['final_grip_n'], 1)} | {_fmt(r['duration_s'], 1)} |")
    return "\n".join(rows)


def run_fixed(scenarios: list[str], seeds: list[int], jobs: int, out: str) -> int:
    """Run each scenario on each seed; print the table; 0 if every run met its criteria."""
    from prehensile_push.paths import scenario_file
    paths = [str(scenario_file(s)) for s in scenarios] or sorted(
        str(p) for p in (share_dir() / "config" / "scenarios").glob("*.yaml"))
    runs = [(p, seed) for p in paths for seed in seeds]
    from tqdm import tqdm
    results = []
    with ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = [pool.submit(_one, run) for run in runs]
        for future in tqdm(as_completed(futures), total=len(futures), desc="runs",
                           file=sys.stderr):
            results.append(future.result())
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(results, indent=2))
    print(table(results))
    passed = sum(r["success"] for r in results)
    print(f"\n{passed}/{len(results)} runs met their success criteria; results in {out}")
    return 0 if passed == len(results) else 1


def batch_main(argv: list[str]) -> int:
    """`prehensile-push batch`: the alias of `evaluate --fixed` (its old options kept)."""
    parser = argparse.ArgumentParser(prog="prehensile-push batch", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenarios", nargs="*",
                        help="scenario files or names (default: all shipped)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--jobs", type=int, default=2, help="parallel processes")
    parser.add_argument("--out", default="results/batch.json")
    args = parser.parse_args(argv)
    print("batch = evaluate --fixed (the same runs)", file=sys.stderr)
    return run_fixed(args.scenarios, args.seeds, args.jobs, args.out)
