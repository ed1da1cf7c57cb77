"""``prehensile-push bag render``: a recorded run as a 2-D side view in the task plane.

The view is the surface task frame (4.4–4.6) of the true surface (``/sim/surface_pose_true``,
else the published ``/surface/pose``): x̂ along the table, ŷ its normal, the grasp axis ẑ out
of the picture; its origin is the gripping point's start projected onto the table.  Drawn per
frame, each topic at its latest sample at or before the frame time (log time, i.e. sim time for
the package's recorder): the table, the gripper (``/arm/pose``), the rod as simulated
(``/sim/object_state_true``, ``/sim/rod_axis_true``), the estimate (``/object/state``: l̂, θ̂
and a ±2σ wedge of θ̂), the measured contact force (``/object/contact_wrench``), the desired
normal force (``/planner/wrench_desired``), the grip force (``/gripper/force_command``, a bar),
the clock and the task phase (``/task/status``).
"""
from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

import numpy as np

from prehensile_push.core import TaskFrame, quat_to_matrix, state_from_contact_vector
from prehensile_push.interfaces import TaskStatus, decode_object_state, yaw_from_quat_about_z
from prehensile_push.nodes.task_geometry import APPROACH_AXIS_IN_TOOL, GRASP_AXIS_IN_TOOL

from . import contract
from .reader import BagError, bag_info, read_messages

SURFACE_TOPICS = ("/sim/surface_pose_true", "/surface/pose")
ROD_TOPICS = ("/sim/object_state_true", "/object/state")
OPTIONAL_TOPICS = ("/sim/rod_axis_true", "/object/contact_wrench", "/planner/wrench_desired",
                   "/gripper/force_command", "/task/status")


class RenderError(BagError):
    """The bag lacks what the view needs, or the output cannot be written (message says which)."""


def _decode(topic: str, type_name: str, cdr: bytes):
    """Return what the view keeps of one message of ``topic``: floats, or the status."""
    m = contract.message_class(type_name).deserialize(cdr)
    if topic in ("/arm/pose", *SURFACE_TOPICS):
        p, q = m.pose.position, m.pose.orientation
        return (p.x, p.y, p.z, q.x, q.y, q.z, q.w)
    if topic == "/sim/object_state_true":
        return (m.pose.position.x, m.pose.position.y)
    if topic == "/sim/rod_axis_true":
        return (yaw_from_quat_about_z(m.pose.orientation),)
    if topic == "/object/state":
        est, cov = decode_object_state(m), m.pose.covariance
        return (est.l_m, est.theta_rad, math.sqrt(max(cov[35], 0.0)))
    if topic in ("/object/contact_wrench", "/planner/wrench_desired"):
        return (m.wrench.force.x, m.wrench.force.y)
    if topic == "/gripper/force_command":
        return (m.data,)
    return TaskStatus.decode(m.data)  # /task/status


def load_series(bag: str | Path) -> tuple[float, dict[str, tuple[np.ndarray, list]]]:
    """Read the view's topics: (bag start [s], {topic: (log times [s] from the start, values)}).

    :raises RenderError: a topic the view cannot do without is missing (names them).
    """
    info = bag_info(bag)
    counts = {t.name: t.count for t in info.topics}
    missing = [need for need in ("/arm/pose", SURFACE_TOPICS, ROD_TOPICS)
               if not any(counts.get(t, 0) for t in ((need,) if isinstance(need, str) else need))]
    if missing:
        names = ", ".join(n if isinstance(n, str) else " or ".join(n) for n in missing)
        raise RenderError(f"{info.path}: cannot render, the bag has no messages on {names} "
                          "(record with `prehensile-push launch --record BAG` or "
                          "`prehensile-push bag record -a`)")
    wanted = [t for t in ("/arm/pose", *SURFACE_TOPICS, *ROD_TOPICS, *OPTIONAL_TOPICS)
              if counts.get(t, 0)]
    t0 = info.start_ns
    series: dict[str, tuple[list, list]] = {t: ([], []) for t in wanted}
    for msg in read_messages(bag, wanted, on_truncated="ignore"):
        times, values = series[msg.topic]
        times.append((msg.log_time_ns - t0) * 1e-9)
        values.append(_decode(msg.topic, msg.type_name, msg.cdr))
    out = {}
    for topic, (times, values) in series.items():
        order = np.argsort(times, kind="stable")  # a truncated bag comes in file order
        out[topic] = (np.asarray(times)[order], [values[i] for i in order])
    return t0 * 1e-9, out


def _latest(series, topic: str, t_s: np.ndarray) -> list:
    """Per frame time, the latest value of ``topic`` at or before it (None before the first)."""
    if topic not in series:
        return [None] * len(t_s)
    times, values = series[topic]
    index = np.searchsorted(times, t_s, side="right") - 1
    return [values[i] if i >= 0 else None for i in index]


def _scene(series, t_s: np.ndarray, rod_length_m: float) -> list[dict]:
    """Per frame, the view's geometry in the surface frame (x along, y up) [m, rad, N]."""
    surface = next(t for t in SURFACE_TOPICS if t in series)
    s = np.asarray(series[surface][1][-1])
    arm = _latest(series, "/arm/pose", t_s)
    first = series["/arm/pose"][1][0]
    origin = np.asarray(first[:3])
    poses = [np.asarray(a if a is not None else first) for a in arm]
    task_frames: list[TaskFrame | None] = []
    for pose in poses:
        try:  # per frame: the start-up calibration turns the wrist, the frame follows it
            task_frames.append(TaskFrame.from_surface(
                s[:3], s[3:], quat_to_matrix(pose[3:]) @ GRASP_AXIS_IN_TOOL, origin))
        except ValueError:  # grasp axis out of the table plane: the last (or next) good one
            task_frames.append(task_frames[-1] if task_frames else None)
    valid = next((f for f in task_frames if f is not None), None)
    if valid is None:
        raise RenderError("the gripper's grasp axis is never in the table plane: no side view")
    frames = []
    columns = {t: _latest(series, t, t_s) for t in (*ROD_TOPICS, *OPTIONAL_TOPICS)}
    for k, pose in enumerate(poses):
        frame = task_frames[k] or valid
        rotation = quat_to_matrix(pose[3:])
        g = frame.point_to_task(np.asarray(pose[:3]))[:2]
        approach = frame.vector_to_task(rotation @ APPROACH_AXIS_IN_TOOL)[:2]
        row = {key: columns[topic][k] for key, topic in (
            ("estimate", "/object/state"), ("contact", "/object/contact_wrench"),
            ("desired", "/planner/wrench_desired"), ("grip", "/gripper/force_command"),
            ("status", "/task/status"))}
        row.update(g=g, approach=approach / max(np.linalg.norm(approach), 1e-9), rod=None)
        truth, axis = columns["/sim/object_state_true"][k], columns["/sim/rod_axis_true"][k]
        if truth is not None:
            # θ of the contact vector is what θ̂ estimates; the rod is drawn along its axis
            # (they differ by the rod's radius, README "Topics").
            row["theta"] = state_from_contact_vector(*truth)[1]
            along = axis[0] if axis is not None else row["theta"]
            tip = g + np.array(truth)
            row["rod"] = (tip, tip + rod_length_m * np.array([-math.sin(along), math.cos(along)]))
        est = row["estimate"]
        row["estimate"] = est if est is not None and all(map(math.isfinite, est)) else None
        frames.append(row)
    return frames


def frame_times(duration_s: float, fps: float, speed: float) -> np.ndarray:
    """Bag times [s] of the frames: one every ``speed / fps`` s of the run, both ends included."""
    return np.arange(int(math.floor(duration_s * fps / speed + 1e-9)) + 1) * (speed / fps)


def render(bag: str | Path, out: str | Path, *, fps: float = 20.0, speed: float = 1.0,
           rod_length_m: float = 0.30, force_scale_m_per_n: float = 0.08,
           dpi: int = 80, progress: bool = True) -> int:
    """Render ``bag`` to ``out`` (.gif via Pillow, .mp4 via ffmpeg); return the frame count.

    :param fps: frames per second of the animation; ``speed``: run seconds per animation
        second; ``rod_length_m``: the drawn length of the true rod (the bag does not carry it);
        ``force_scale_m_per_n``: arrow length per newton.
    :raises RenderError: missing topics, an unknown suffix, or no ffmpeg for .mp4.
    """
    import matplotlib
    matplotlib.use("Agg")  # headless: files only
    import matplotlib.pyplot as plt
    from matplotlib import animation, patches

    out = Path(out)
    if not (fps > 0 and speed > 0):
        raise RenderError(f"fps and speed must be > 0 (got {fps}, {speed})")
    if out.suffix.lower() == ".gif":
        writer = animation.PillowWriter(fps=fps)
    elif out.suffix.lower() == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise RenderError("MP4 needs ffmpeg on PATH (e.g. apt-get install ffmpeg); "
                              "or render a .gif, which needs nothing more")
        writer = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt",
                                                                              "yuv420p"])
    else:
        raise RenderError(f"{out}: output must end in .gif or .mp4")
    _t0, series = load_series(bag)
    end_s = max(times[-1] for times, _ in series.values() if len(times))
    t_s = frame_times(end_s, fps, speed)
    scene = _scene(series, t_s, rod_length_m)

    # Fixed limits over the whole run, so the camera does not move.
    points = [r["g"] for r in scene] + [p for r in scene if r["rod"] for p in r["rod"]]
    lo, hi = np.min(points, axis=0) - 0.04, np.max(points, axis=0) + 0.04
    lo[1] = min(lo[1], -0.03)
    # Equal scales, the data widened (not the axes shrunk) to the axes' 5.33 × 3.94 in box.
    span = max(hi[0] - lo[0], (hi[1] - lo[1]) * 5.33 / 3.94)
    lo[0], hi[0] = (lo[0] + hi[0] - span) / 2, (lo[0] + hi[0] + span) / 2
    hi[1] = max(hi[1], lo[1] + span * 3.94 / 5.33)
    grips = [r["grip"][0] for r in scene if r["grip"] is not None]
    fig = plt.figure(figsize=(7.2, 4.8))
    ax = fig.add_axes([0.1, 0.1, 0.74, 0.82])
    bar_ax = fig.add_axes([0.9, 0.1, 0.035, 0.82])
    ax.set_aspect("equal")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("x along the table [m]")
    ax.set_ylabel("height above the table [m]")
    ax.axhspan(-1.0, 0.0, color="0.85", zorder=0)
    ax.axhline(0.0, color="0.3", lw=1.5)
    wedge = ax.add_patch(patches.Wedge((0, 0), 0.1, 0, 0, color="C0", alpha=0.25, lw=0,
                                       label=r"$\hat\theta \pm 2\sigma$"))
    rod_line, = ax.plot([], [], color="saddlebrown", lw=4, solid_capstyle="round",
                        label="rod (simulated)")
    est_line, = ax.plot([], [], "C0--", lw=2, label=r"rod (estimated $\hat l$, $\hat\theta$)")
    finger = ax.add_patch(patches.Polygon(np.zeros((4, 2)), color="0.35", zorder=3))
    palm = ax.add_patch(patches.Polygon(np.zeros((4, 2)), color="0.55", zorder=3))
    grip_dot, = ax.plot([], [], "o", color="gold", ms=5, zorder=4, label="gripping point")
    arrows = {"desired": dict(color="C2", width=0.014, alpha=0.5, zorder=5),  # under, wide
              "contact": dict(color="C3", width=0.006, zorder=6)}
    quivers = {k: ax.quiver([0], [0], [0], [0], angles="xy", scale_units="xy",
                            scale=1.0 / force_scale_m_per_n, **style)
               for k, style in arrows.items()}
    ax.plot([], [], color="C3", lw=2, label=f"contact force ({force_scale_m_per_n * 100:g} cm/N)")
    ax.plot([], [], color="C2", lw=2, label="desired normal force")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9,
                    family="monospace")
    n_max = max([120.0, *grips])
    bar = bar_ax.bar([0], [0], color="C1", width=0.8)[0]
    bar_ax.set_xlim(-0.5, 0.5)
    bar_ax.set_ylim(0, n_max)
    bar_ax.set_xticks([])

    def box(c, a, s0, s1, half_width):
        """Return the rectangle s0..s1 [m] along unit ``a`` from ``c``, ``half_width`` across."""
        n = np.array([-a[1], a[0]]) * half_width
        return np.array([c + s0 * a - n, c + s1 * a - n, c + s1 * a + n, c + s0 * a + n])

    def draw(row, t) -> None:
        g, a = row["g"], row["approach"]
        finger.set_xy(box(g, a, -0.05, 0.012, 0.008))     # PR2 finger ≈ 6 cm, tip past g
        palm.set_xy(box(g, a, -0.09, -0.05, 0.03))
        grip_dot.set_data([g[0]], [g[1]])
        rod_line.set_data(*(np.array(row["rod"]).T if row["rod"] else ([], [])))
        est, anchor = row["estimate"], row["rod"][0] if row["rod"] else g
        lines = [f"t = {t:6.2f} s"]
        if row["rod"]:
            lines.append(f"θ sim = {math.degrees(row['theta']):6.1f}°")
        if est is not None:
            l_hat, th_hat, sigma = est
            tip = g + l_hat * np.array([math.sin(th_hat), -math.cos(th_hat)])
            est_line.set_data([g[0], tip[0]], [g[1], tip[1]])
            spread = math.degrees(min(2.0 * sigma, math.pi / 2))
            centre = math.degrees(th_hat) - 90.0  # the rod points down from g at θ = 0
            wedge.set(center=tuple(g), radius=l_hat, theta1=centre - spread,
                      theta2=centre + spread, visible=True)
            anchor = tip
            lines.append(f"θ est = {math.degrees(th_hat):6.1f}° ± {math.degrees(2 * sigma):.1f}°")
        else:
            est_line.set_data([], [])
            wedge.set_visible(False)
        for key, quiver in quivers.items():
            force = row[key] if row[key] is not None and all(map(math.isfinite, row[key])) \
                else (0.0, 0.0)
            quiver.set_offsets([anchor])
            # Only f_d,y is commanded (f_d,x is not regulated): draw the desired force as normal.
            quiver.set_UVC([force[0] if key == "contact" else 0.0], [force[1]])
        grip = row["grip"][0] if row["grip"] is not None else 0.0
        bar.set_height(grip)
        bar_ax.set_title(f"grip\n{grip:.0f} N", fontsize=8)
        status = row["status"]
        phase = (status.phase or "—") if status is not None else "—"
        if status is not None and status.primitive and phase in ("estimating", "executing"):
            phase += f" ({status.primitive})"
        clock.set_text("\n".join([*lines, f"phase: {phase}"]))

    from tqdm import tqdm
    bar_iter = tqdm(total=len(scene), unit="frame", desc=f"render {out.name}", file=sys.stderr,
                    disable=not progress)
    try:
        with writer.saving(fig, str(out), dpi=dpi):
            for row, t in zip(scene, t_s):
                draw(row, t)
                writer.grab_frame()
                bar_iter.update(1)
    finally:
        bar_iter.close()
        plt.close(fig)
    return len(scene)
