"""The evaluation's report for people: the thesis-like table and the figures (--plots).

Split from evaluate.py (which runs the trials and builds the JSON report this reads).
"""
from pathlib import Path

#: the two ways every trial with a goal runs
VARIANTS = ("closed_loop", "baseline")


def _f(stat: dict | None, digits: int = 1) -> str:
    if not stat or stat.get("mean") is None:
        return "—"
    return f"{stat['mean']:.{digits}f} ± {stat['std']:.{digits}f} ({stat['max']:.{digits}f})"


def table(doc: dict) -> str:
    """Return a markdown table like the thesis's: per experiment and pooled, both variants."""
    rows = [
        "| experiment | variant | trials | success [95 % CI] | refused | dropped | no effect | "
        "error l [mm] | error θ [°] | est. error l [mm] | est. error θ [°] | time to goal [s] | "
        "final grip [N] | peak grip [N] |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def row(name: str, variant: str, s: dict | None, n: int) -> None:
        if s is None:
            return
        rate = (
            "—"
            if s["success_rate"] is None
            else f"{100 * s['success_rate']:.0f} % "
            f"[{100 * s['ci95'][0]:.0f}, {100 * s['ci95'][1]:.0f}]"
        )
        rows.append(
            f"| {name} | {variant.replace('_', ' ')} | {n} | {rate} | {s['refused']} | "
            f"{s['dropped']} | "
            f"{s['no_effect']} | {_f(s['l_error_mm'], 2)} | {_f(s['theta_error_deg'], 2)} | "
            f"{_f(s['estimate_l_error_mm'], 2)} | {_f(s['estimate_theta_error_deg'], 2)} | "
            f"{_f(s['time_to_goal_s'])} | {_f(s['final_grip_n'])} | {_f(s['peak_grip_n'])} |"
        )

    for name, e in doc["experiments"].items():
        for variant in VARIANTS:
            row(name, variant, e[variant], e["trials"])
    for variant in VARIANTS:
        row("**all**", variant, doc[variant], doc["trials"])
    lines = [
        "\n".join(rows),
        "",
        "errors: mean ± std (worst) over the trials that ran; time to goal over the "
        "successes; success over trials − refused.",
    ]
    for name, e in doc["experiments"].items():
        for variant in VARIANTS:
            if e[variant] and e[variant]["reasons"]:
                lines.append(
                    f"{name}, {variant.replace('_', ' ')}: "
                    + "; ".join(f"{k} ×{v}" for k, v in e[variant]["reasons"].items())
                )
    return "\n".join(lines)


def plots(records: list[dict], doc: dict, directory: str) -> list[str]:
    """Write the figures; return their paths.

    Per experiment: histograms of the final errors (closed loop vs baseline) and θ(t) over the
    trials (like the thesis's figures 5.7–5.16).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(directory)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in doc["experiments"]:
        recs = [r for r in records if r["experiment"] == name]
        metrics = [
            "l_error_mm",
            "theta_error_deg",
            "estimate_l_error_mm",
            "estimate_theta_error_deg",
            "final_grip_n",
        ]
        fig, axes = plt.subplots(1, len(metrics), figsize=(4 * len(metrics), 3.2))
        for ax, metric in zip(axes, metrics):
            for variant, color in zip(VARIANTS, ("tab:blue", "tab:orange")):
                v = [r[metric] for r in recs if r["variant"] == variant and r[metric] is not None]
                if v:
                    ax.hist(v, bins=15, alpha=0.6, color=color, label=variant.replace("_", " "))
            ax.set_title(metric, fontsize=9)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7)
        fig.suptitle(
            f"{name}: final errors and grip over {doc['experiments'][name]['trials']} trials"
        )
        fig.tight_layout()
        path = out_dir / f"{_slug(name)}_histograms.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(str(path))
        variants = [v for v in VARIANTS if any(r["variant"] == v for r in recs)]
        fig, axes = plt.subplots(1, len(variants), figsize=(6 * len(variants), 4), squeeze=False)
        for ax, variant in zip(axes[0], variants):
            for r in recs:
                if r["variant"] == variant and r["series"]:
                    t = [row[0] for row in r["series"]]
                    th = [row[2] for row in r["series"]]
                    ax.plot(
                        t, th, lw=0.8, color="tab:green" if r["success"] else "tab:red", alpha=0.7
                    )
                    goal = r["trial"]["goal_theta_deg"]
                    if goal is not None:
                        ax.axhline(goal, color="k", lw=0.5, ls="--")
            ax.set_xlabel("t [s]")
            ax.set_ylabel("true θ [°]")
            ax.set_title(f"{name}, {variant.replace('_', ' ')} (green: success)")
        fig.tight_layout()
        path = out_dir / f"{_slug(name)}_theta.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(str(path))
    return written


def _slug(name: str) -> str:
    return name.replace("+", "p").replace(" ", "_")
