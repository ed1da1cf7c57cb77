"""A listener on one host of a netbench run: what crosses the link, seen from that side.

``python -m prehensile_push.launching.link_probe --side robot|pc --out F.json`` (started by
netbench inside the host's namespace, stopped with SIGINT) records, with the wall-clock time of
arrival:

- each ``/arm/pose_command`` and ``/gripper/force_command``: on the robot, the pc's loops as
  the robot receives them (their rates, and each command's age on arrival on the robot's own
  clock — the whole loop: the robot's sim clock and wrench out to the pc, the command back); on
  the pc, what its controllers send while the link is down;
- robot side: ``/arm/pose`` (the gripper's measured position, which stays on the robot: does
  it hold while the link is down?);
- both sides: every ``/diagnostics`` status (node, level, message) and the onset of a hold it
  carries (a watchdog's ``hold since [ns]``, the bridge's ``safe grip since`` / ``pose hold
  since``: the node's own time of the hold, on the system clock, which this probe turns into its
  monotonic time). The onset, not the status's arrival, is when a node held: a node cut off
  from the other host may hold at once and be heard only later, and a watchdog's hold does not
  change the status's level (the node's step, which sets it, has stopped).

It commands nothing.
"""
import argparse
import json
import signal
import time
from pathlib import Path

import prehensile_push.ros as ros
from prehensile_push.ros.convert import stamp_ns


#: The /diagnostics keys that carry a hold's onset [ns, system clock] (nodes/watchdog.py; the
#: bridge's are prefixed by the stream: sim_bridge/arm_channel.py).
HOLD_ONSET_SUFFIXES = ("hold since [ns]", "safe grip since [ns]")


def hold_onsets_ns(values) -> list[int]:
    """Return the hold onsets in a status's KeyValues (a bridge's may stay from an old hold)."""
    onsets = []
    for kv in values:
        if kv.key.endswith(HOLD_ONSET_SUFFIXES):
            try:
                onsets.append(int(kv.value))
            except ValueError:
                continue
    return onsets


class LinkProbe(ros.Node):
    def __init__(self, side: str, **kwargs) -> None:
        # Sim time on the robot only (the command's age on its clock): on the pc a /clock
        # reader of its own would add a copy of /clock to the link under unicast discovery.
        super().__init__(f"link_probe_{side}", cli_args=[
            "--ros-args", "-p", f"use_sim_time:={'true' if side == 'robot' else 'false'}"],
            **kwargs)
        self.side = side
        self.commands: list[tuple[float, float, float]] = []  # wall, robot sim now, stamp [s]
        self.grips: list[tuple[float, float]] = []  # wall, robot sim now [s]
        self.poses: list[tuple[float, float, float, float]] = []  # wall, x, y, z [m]
        # wall, name, level, message, hold onsets (monotonic s)
        self.diagnostics: list[tuple[float, str, int, str, list[float]]] = []
        sub = self.create_subscription
        sub(ros.DiagnosticArray, "/diagnostics", self.on_diagnostics, 50)
        sub(ros.PoseStamped, "arm/pose_command", self.on_command, 10)
        sub(ros.Float64, "gripper/force_command", self.on_grip, 10)
        if side == "robot":
            sub(ros.PoseStamped, "arm/pose", self.on_pose, 10)

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_command(self, message) -> None:
        self.commands.append((time.monotonic(), self._now_s(), stamp_ns(message.header) * 1e-9))

    def on_grip(self, _message) -> None:
        self.grips.append((time.monotonic(), self._now_s()))

    def on_pose(self, message) -> None:
        p = message.pose.position
        self.poses.append((time.monotonic(), p.x, p.y, p.z))

    def on_diagnostics(self, message) -> None:
        now = time.monotonic()
        system_minus_monotonic_ns = time.time_ns() - int(now * 1e9)
        for status in message.status:
            onsets_s = [(onset - system_minus_monotonic_ns) * 1e-9
                        for onset in hold_onsets_ns(status.values)]
            self.diagnostics.append((now, status.name, int(status.level), status.message,
                                     onsets_s))

    def record(self) -> dict:
        return {"side": self.side, "commands": self.commands, "grips": self.grips,
                "poses": self.poses, "diagnostics": self.diagnostics}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="link_probe")
    parser.add_argument("--side", choices=["robot", "pc"], required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args(argv)
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(True))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(True))
    context = ros.init([], backend="dds")
    probe = LinkProbe(args.side, context=context)
    try:
        context.spin(until=lambda: bool(stop))
    finally:
        Path(args.out).write_text(json.dumps(probe.record()))
        probe.destroy_node()
        ros.shutdown(context)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
