"""Statistics of `prehensile-push evaluate`: the 95 % Wilson interval, the report's summaries."""

import math
import re

import numpy as np

#: the per-trial figures summarized as {mean, std, median, max}
METRICS = (
    "l_error_mm",
    "theta_error_deg",
    "estimate_l_error_mm",
    "estimate_theta_error_deg",
    "time_to_goal_s",
    "final_grip_n",
    "peak_grip_n",
)
Z95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Return the Wilson score interval [low, high] of successes out of n; (0, 1) for n = 0."""
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"wilson_interval: need 0 ≤ successes ≤ n, got {successes} of {n}")
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def describe(values) -> dict:
    """Return {mean, std (sample, n − 1), median, max} of the finite values; all None if none."""
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"mean": None, "std": None, "median": None, "max": None}
    return {
        "mean": float(v.mean()),
        "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
        "median": float(np.median(v)),
        "max": float(v.max()),
    }


def summarize(records: list[dict]) -> dict:
    """Return the report object of a set of trial records (one variant).

    success_rate: successes / (trials − refused) (a refusal is not a failure), with its Wilson
    interval ci95; refused, dropped, no_effect: counts (no_effect: the perturbation moved θ back by
    less than 0.5°, still in the denominator); each metric over the trials that were not refused
    and have it (time_to_goal_s over the successes only).
    """
    refused = [r for r in records if r["outcome"] == "refused"]
    ran = [r for r in records if r["outcome"] != "refused"]
    successes = sum(r["success"] for r in ran)
    out = {
        "trials": len(records),
        "success_rate": successes / len(ran) if ran else None,
        "ci95": list(wilson_interval(successes, len(ran))),
        "refused": len(refused),
        "dropped": sum(bool(r["dropped"]) for r in records),
        "no_effect": sum(bool(r.get("no_effect")) for r in records),
    }
    for metric in METRICS:
        pool = [r for r in ran if r["success"]] if metric == "time_to_goal_s" else ran
        out[metric] = describe(r.get(metric) for r in pool)
    reasons: dict[str, int] = {}
    for r in records:
        if r["outcome"] in ("refused", "failed"):
            # numbers vary per trial: group the reasons by their words
            key = f"{r['outcome']}: " + re.sub(r"[-−]?\d+(\.\d+)?", "#", str(r["reason"]))
            reasons[key] = reasons.get(key, 0) + 1
    out["reasons"] = dict(sorted(reasons.items(), key=lambda kv: -kv[1]))
    return out
