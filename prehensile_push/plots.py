"""Thesis-style figures of a run (like figs. 5.7/5.9): l and θ, their errors, forces and grip."""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PHASE_COLOURS = {"estimating": "#dde8f5", "executing": "#e6f2dc", "done": "#f0f0f0",
                 "failed": "#f7d9d9"}


def _columns(rows: list, n: int) -> list[np.ndarray]:
    if not rows:
        return [np.array([]) for _ in range(n)]
    array = np.array(rows, dtype=float)
    return [array[:, i] for i in range(n)]


def _interp(t_from: np.ndarray, values: np.ndarray, t_to: np.ndarray) -> np.ndarray:
    if len(t_from) == 0 or len(t_to) == 0:
        return np.full(len(t_to), np.nan)
    return np.interp(t_to, t_from, values)


def plot_run(monitor, result: dict, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    t_true, l_true, th_true = _columns(monitor.series["true"], 3)
    t_axis, _, th_axis = _columns(monitor.series["axis"], 3)
    t_est, l_est, th_est, var = _columns(monitor.series["estimate"], 4)
    t_g, f_ref, f_y, grip = _columns(monitor.series["grasp"], 4)
    fig, axes = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    end = max([t[-1] for t in (t_true, t_est, t_g) if len(t)] or [1.0])
    phases = result.get("phases", [])
    for ax in axes:
        for i, ph in enumerate(phases):
            t1 = phases[i + 1]["t_s"] if i + 1 < len(phases) else end
            ax.axvspan(ph["t_s"], t1, color=PHASE_COLOURS.get(ph["phase"], "white"), lw=0)
        ax.grid(alpha=0.3)
    axes[0].plot(t_true, l_true * 100, "k-", label="l true")
    axes[0].plot(t_est, l_est * 100, "C0--", label="l̂ estimate")
    if result["goal"]["l_m"] is not None:
        axes[0].axhline(result["goal"]["l_m"] * 100, color="C3", ls=":", label="l_d")
    axes[0].set_ylabel("l [cm]")
    axes[0].legend(loc="best", fontsize=8)
    axes[1].plot(t_true, np.degrees(th_true), "k-", label="θ true (contact point)")
    axes[1].plot(t_axis, np.degrees(th_axis), color="0.6", lw=0.8, label="rod axis")
    axes[1].plot(t_est, np.degrees(th_est), "C0--", label="θ̂ estimate")
    if result["goal"]["theta_deg"] is not None:
        axes[1].axhline(result["goal"]["theta_deg"], color="C3", ls=":", label="θ_d")
    axes[1].set_ylabel("θ [deg]")
    axes[1].legend(loc="best", fontsize=8)
    axes[2].plot(t_est, np.abs(_interp(t_true, l_true, t_est) - l_est) * 1e3, "C0",
                 label="|l̂ − l| [mm]")
    axes[2].plot(t_est, np.degrees(np.abs(_interp(t_true, th_true, t_est) - th_est)), "C1",
                 label="|θ̂ − θ| [deg]")
    axes[2].set_yscale("log")
    axes[2].set_ylabel("estimate error")
    axes[2].legend(loc="best", fontsize=8)
    axes[3].plot(t_g, f_y, "C0", label="f_y (filtered)")
    axes[3].plot(t_g, f_ref, "C3--", label="f_r,y reference")
    axes[3].set_ylabel("force [N]")
    axes[3].set_xlabel("time [s]")
    grip_axis = axes[3].twinx()
    grip_axis.plot(t_g, grip, "C2", label="N grip")
    grip_axis.set_ylabel("grip N [N]", color="C2")
    axes[3].legend(loc="upper left", fontsize=8)
    grip_axis.legend(loc="upper right", fontsize=8)
    title = f"{result['scenario']}: {'success' if result['success'] else 'failed'}"
    if result.get("error"):
        title += "  (" + ", ".join(f"{k} {v:.2f}" for k, v in result["error"].items()) + ")"
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
