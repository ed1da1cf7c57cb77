"""What netbench makes of its runs: the robot side's view, the partition's effect, the tables."""
import math

import numpy as np

from .launching import netns

#: a node holds when its /diagnostics say so (diagnostics.py: WARN with the hold's reason)
WARN = 1
#: the gripper counts as still once it moves less than this after the cut [m]
STILL_M = 1e-4


def _stats(values) -> dict | None:
    if len(values) == 0:
        return None
    v = np.asarray(values, dtype=float)
    p50, p99 = np.percentile(v, [50, 99])
    return {"p50": round(float(p50), 2), "p99": round(float(p99), 2),
            "max": round(float(v.max()), 2)}


def _rate(sim_times: list[float]) -> float | None:
    if len(sim_times) < 3 or sim_times[-1] <= sim_times[0]:
        return None
    return round((len(sim_times) - 1) / (sim_times[-1] - sim_times[0]), 2)


def robot_side(probe: dict, from_sim_s: float) -> dict:
    """Return the pc's loops as the robot receives them, from ``from_sim_s`` (robot's clock).

    ``command_age_ms``: each /arm/pose_command's age on arrival on the robot's clock — the loop
    from the robot's side: its clock and wrench out to the pc, the command back.
    """
    commands = [c for c in probe["commands"] if c[1] >= from_sim_s]
    grips = [g for g in probe["grips"] if g[1] >= from_sim_s]
    return {"admittance_commands_hz": _rate([c[1] for c in commands]),
            "grip_commands_hz": _rate([g[1] for g in grips]),
            "command_age_ms": _stats([(now - stamp) * 1e3 for _, now, stamp in commands])}


def _first_hold_after(diagnostics: list, down_wall: float) -> dict:
    """Return per node its first hold after the cut: how long after, why, and when heard.

    A hold's time is the onset the node itself stamped (``hold since [ns]`` and the bridge's
    ``… since [ns]``, link_probe.py), else the arrival of its first WARN-or-worse status: a
    watchdog holding for a stopped step does not change the status's level, and a node cut off
    from the other host is heard by a probe on the far side only when the link returns.
    """
    holds: dict[str, dict] = {}
    for wall, name, level, message, *rest in diagnostics:
        node = name.split(":")[0]
        onsets = [t for t in (rest[0] if rest else []) if t >= down_wall]
        if node in holds or not (onsets or (level >= WARN and wall >= down_wall)):
            continue
        at = min(onsets) if onsets else wall
        holds[node] = {"after_ms": round((at - down_wall) * 1e3), "message": message,
                       "heard_after_ms": round((wall - down_wall) * 1e3),
                       "from": "onset" if onsets else "status level"}
    return holds


def _silence(walls: list[float], down_wall: float, cut_s: float) -> dict | None:
    """Return the longest silence between arrivals around the cut and when it began [ms].

    Arrivals just after the cut can be samples sent before it that waited in a socket or an
    executor's queue on a loaded machine, so the silence, not the first arrival, is the cut.
    """
    near = [w for w in walls if down_wall - 0.5 <= w <= down_wall + cut_s + 1.0]
    if len(near) < 2:
        return None
    gap, start = max((b - a, a) for a, b in zip(near, near[1:]))
    return {"longest_silence_ms": round(gap * 1e3, 1),
            "began_ms_after_cut": round((start - down_wall) * 1e3, 1)}


def partition_report(record: dict, probes: dict, monitor_arrivals: dict) -> dict:
    """Return what each side saw of the cut (wall clock: both hosts share this machine's)."""
    if not record:
        return {"happened": False}
    down = record["down_wall"]
    report = {"happened": True, "down_at_sim_s": record["down_at_sim_s"],
              "primitive": record.get("primitive"),
              "link_down_for_s": record.get("up_after_wall_s")}
    robot = probes.get("robot")
    cut_s = record.get("up_after_wall_s") or 0.0
    if robot:
        report["robot_commands"] = _silence([c[0] for c in robot["commands"]], down, cut_s)
        poses = [p for p in robot["poses"] if p[0] >= down]
        if poses:
            start = np.array(poses[0][1:])
            moved = [(p[0] - down, float(np.linalg.norm(np.array(p[1:]) - start)))
                     for p in poses if p[0] - down <= (record.get("up_after_wall_s") or 0)]
            report["gripper_moved_during_cut_mm"] = round(max((m for _, m in moved),
                                                              default=0.0) * 1e3, 2)
            moving = [t for t, m in moved if m > STILL_M]
            report["gripper_still_after_ms"] = round(moving[-1] * 1e3) if moving else 0
    pc = probes.get("pc")
    if pc:
        during = [c for c in pc["commands"] if down <= c[0] <= down + (
            record.get("up_after_wall_s") or 0)]
        report["pc_commands_during_cut"] = len(during)
    # each node's first hold as heard on its own side (the other side hears it only after)
    holds = {}
    for side, probe in probes.items():
        for node, hold in _first_hold_after(probe["diagnostics"], down).items():
            if (netns.side_of(node) == side) or node not in holds:
                holds[node] = dict(hold, heard_on=side)
    report["holds"] = holds
    report["pc_wrench"] = _silence(monitor_arrivals.get("ft_compensator", []), down, cut_s)
    return report


def partition_truth(series_true: list, down_sim_s: float) -> dict:
    """Return the rod's true θ either side of the robot's stream's gap, as the monitor saw it."""
    near = [s for s in series_true if s[0] >= down_sim_s - 0.5]
    if len(near) < 2:
        return {}
    gap, a, b = max((b[0] - a[0], a, b) for a, b in zip(near, near[1:]))
    return {"robot_stream_gap_sim_s": round(gap, 3),
            "theta_across_gap_deg": [round(math.degrees(a[2]), 2), round(math.degrees(b[2]), 2)]}


def _fmt(value, digits=1) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def table(rows: list[dict]) -> str:
    """Return the rows in Markdown, as in the README."""
    lines = ["| case | outcome | θ err [°] | dropped | robot: bridge / comp [Hz] "
             "| pc: est / plan / grasp / adm [Hz] | at robot: adm / grip cmds [Hz] "
             "| wrench→cmd p50 / p99 / max [ms] | cmd age at robot p50 / p99 / max [ms] | RTF "
             "| robot→pc / pc→robot [kB per sim s] |",
             "|" + "---|" * 11]
    for row in rows:
        if "skipped" in row:
            lines.append(f"| {row['case']} | skipped: {row['skipped']} |" + " |" * 9)
            continue
        err = row["error"] or {}
        lat = row["wrench_to_command_latency_ms"] or {}
        robot = " / ".join(_fmt(v) for v in row["rates_robot_hz"].values())
        pc = " / ".join(_fmt(v) for v in row["rates_pc_hz"].values())
        at_robot = row.get("at_robot") or {}
        age = at_robot.get("command_age_ms") or {}
        traffic = "—"
        if "bytes" in row:
            traffic = (f"{row['bytes']['robot_to_pc']['total_bytes_per_sim_s'] / 1e3:.0f} / "
                       f"{row['bytes']['pc_to_robot']['total_bytes_per_sim_s'] / 1e3:.0f}")
        lines.append(
            f"| {row['case']} | {row['outcome']} | {_fmt(err.get('theta_deg'), 2)} "
            f"| {'yes' if row['object_dropped'] else 'no'} | {robot} | {pc} "
            f"| {_fmt(at_robot.get('admittance_commands_hz'))} / "
            f"{_fmt(at_robot.get('grip_commands_hz'))} "
            f"| {_fmt(lat.get('p50'))} / {_fmt(lat.get('p99'))} / {_fmt(lat.get('max'))} "
            f"| {_fmt(age.get('p50'))} / {_fmt(age.get('p99'))} / {_fmt(age.get('max'))} "
            f"| {_fmt(row['real_time_factor'], 2)} | {traffic} |")
    return "\n".join(lines)


def topic_table(row: dict) -> str:
    """Return one run's bytes/s per topic each way (Markdown)."""
    incoming, outgoing = row["bytes"]["robot_to_pc"], row["bytes"]["pc_to_robot"]
    topics = sorted(set(incoming["bytes_per_s"]) | set(outgoing["bytes_per_s"]),
                    key=lambda t: -(incoming["bytes_per_s"].get(t, 0)
                                    + outgoing["bytes_per_s"].get(t, 0)))
    lines = ["| topic | robot→pc [B per sim s] | pc→robot [B per sim s] |", "|---|---|---|"]
    for topic in topics:
        lines.append(f"| `{topic}` | {incoming['bytes_per_sim_s'].get(topic, 0):,} "
                     f"| {outgoing['bytes_per_sim_s'].get(topic, 0):,} |")
    lines.append(f"| **total** | {incoming['total_bytes_per_sim_s']:,} "
                 f"| {outgoing['total_bytes_per_sim_s']:,} |")
    return "\n".join(lines)
