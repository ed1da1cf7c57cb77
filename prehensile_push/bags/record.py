"""Recording: the ``bag_recorder`` node, and ``prehensile-push bag record`` over DDS.

:class:`Recorder` is a node like the others: raw subscriptions (CDR bytes as received, never
re-serialised) to every topic of the package's contract (:mod:`.contract`) -- and, on the
in-process backend, to every other topic some node of the process uses -- each message written
with log time = this node's clock at receipt (sim time with ``use_sim_time``, the default).
The bag stores each topic's offered QoS from the contract.  The launcher creates one after all
nodes (``--record OUT``, both transports); ``bag record`` runs one alone over DDS.

When the bag cannot be written any more (a full disk: writer.py), the recorder stops recording,
logs why once (what the bag keeps, what was lost) and the rest of the process goes on; ``bag
record`` then exits 1 with that message.
"""
from __future__ import annotations

import argparse
import datetime
import signal
import sys
import time
from pathlib import Path
from typing import Iterable, Mapping

import prehensile_push.ros as ros

from . import contract
from .writer import BagWriteError, BagWriter


class Recorder(ros.Node):
    """Record topics of ``context`` into a new rosbag2 MCAP bag directory ``bag_dir``.

    :param topics: ``None``: the whole contract, plus (in-process) ``context.topic_names()``;
        or an iterable of topic names (each in the contract), or a mapping topic -> ROS type
        name (any type our transport has), or -> (type name, offered QoSProfile), for topics
        outside it or to state the offered QoS (default: the contract's).
    :param use_sim_time: log times from ``/clock`` (default) or from the context's wall clock.
    :param flush_period_s: the writer's bound on data held in memory (wall seconds).
    :raises FileExistsError: ``bag_dir`` exists and is not empty.
    :raises KeyError: a topic outside the contract without a type, or a type we have no class for.
    """

    def __init__(self, bag_dir: str | Path, *, context=None,
                 topics: Iterable[str] | Mapping[str, str] | None = None,
                 use_sim_time: bool = True, flush_period_s: float | None = 1.0,
                 node_name: str = "bag_recorder") -> None:
        plan = _plan(topics, context)                  # validate before creating anything
        self.failure: BagWriteError | None = None
        self._closed = False
        self.writer = BagWriter(Path(bag_dir), flush_period_s=flush_period_s,
                                on_error=self._on_write_error)
        try:
            super().__init__(node_name, context=context, use_global_arguments=False,
                             cli_args=["--ros-args", "-p",
                                       f"use_sim_time:={'true' if use_sim_time else 'false'}"])
        except BaseException:
            self.writer.close()
            raise
        self.bag_dir = self.writer.bag_dir
        self.topics = [name for name, _cls, _qos in plan]
        clock = self.get_clock()
        now_ns = getattr(clock, "now_ns", None) or (lambda: clock.now().nanoseconds)
        write = self.writer.write
        for name, msg_type, offered in plan:
            self.writer.add_topic(name, contract.type_name_of(msg_type),
                                  contract.to_bag_qos(offered))

            def on_message(data, _topic=name) -> None:
                if not self._closed and self.failure is None:
                    try:
                        write(_topic, data, now_ns())
                    except BagWriteError:
                        pass  # _on_write_error has said why, once; the process goes on
            self.create_subscription(msg_type, name, on_message, contract.record_qos(offered),
                                     raw=True)

    def _on_write_error(self, error: BagWriteError) -> None:
        """Stop recording when the writer stopped (any thread), and say so, once."""
        self.failure = error
        try:
            self.get_logger().error(f"recording stopped: {error}")
        except Exception:  # the node is not made yet (an error in its first second)
            print(f"error: recording stopped: {error}", file=sys.stderr, flush=True)

    @property
    def message_count(self) -> int:
        return self.writer.message_count

    @property
    def path(self) -> Path:
        """The .mcap file."""
        return self.writer.path

    def close(self) -> None:
        """Stop recording and finish the bag (summary, metadata); idempotent."""
        if self._closed:
            return
        self._closed = True
        try:
            self.destroy_node()
        except Exception:  # the context may already be shut down; the bag still gets finished
            pass
        self.writer.close()


def _plan(topics, context) -> list[tuple[str, type, object]]:
    """[(topic, message class, offered QoS)] to record."""
    out: dict[str, tuple[type, object]] = {}
    if topics is None:
        for entry in contract.TOPICS.values():
            out[entry.name] = (entry.msg_type, entry.qos)
        names = getattr(context, "topic_names", None)
        if callable(names):                      # in-process: every topic of the process
            for name, msg_type in names().items():
                out[name] = (msg_type, contract.offered_qos(name))
    elif isinstance(topics, Mapping):
        for name, value in topics.items():
            type_name, qos = value if isinstance(value, tuple) else (value, None)
            out[name] = (contract.message_class(type_name), qos or contract.offered_qos(name))
    else:
        for name in topics:
            entry = contract.TOPICS.get(name)
            if entry is None:
                raise KeyError(f"topic {name} is not in the package's topic contract; give its "
                               f"type as {name}:pkg/msg/Type")
            out[name] = (entry.msg_type, entry.qos)
    return [(name, cls, qos) for name, (cls, qos) in out.items()]


# -- prehensile-push bag record ------------------------------------------------------------
#: ``ros2 bag record``'s output name without ``-o`` (ros2bag/verb/record.py, Jazzy).
DEFAULT_NAME = "rosbag2_%Y_%m_%d-%H_%M_%S"


def _parse_topics(specs: list[str]) -> dict[str, str]:
    """Map ``/a`` (contract topic) or ``/a:pkg/msg/Type`` to {topic: type name}."""
    out = {}
    for spec in specs:
        name, _, type_name = spec.partition(":")
        if not name.startswith("/"):
            name = "/" + name
        if not type_name:
            entry = contract.TOPICS.get(name)
            if entry is None:
                raise ValueError(
                    f"topic {name} is not in the package's topic contract (DDS discovery is not "
                    f"available); give its type as {name}:pkg/msg/Type, or pick from: "
                    + ", ".join(contract.TOPICS))
            type_name = entry.type_name
        try:
            contract.message_class(type_name)
        except KeyError as exc:
            raise ValueError(f"{name}: {exc.args[0]}") from None
        out[name] = type_name
    return out


def record_main(argv: list[str] | None = None) -> int:
    """``prehensile-push bag record -o OUT [TOPIC ... | -a] [--use-sim-time] [--duration S]``."""
    parser = argparse.ArgumentParser(
        prog="prehensile-push bag record",
        description="Record topics over DDS into a rosbag2 MCAP bag (like `ros2 bag record`). "
                    "Stops on Ctrl-C, SIGTERM or after --duration; the bag is flushed at least "
                    "every second, so even a killed recorder leaves a readable bag.")
    parser.add_argument("topics", nargs="*", metavar="TOPIC",
                        help="topics to record: names from the package's topic contract, or "
                             "/name:pkg/msg/Type for others")
    parser.add_argument("-a", "--all", action="store_true",
                        help="record every topic of the package's contract")
    parser.add_argument("-o", "--output",
                        help="bag directory to create (default, as rosbag2: "
                             "rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory, so a "
                             "respawned recorder starts a new bag)")
    parser.add_argument("--use-sim-time", action="store_true",
                        help="log times from /clock (else the wall clock)")
    parser.add_argument("--duration", type=float, metavar="S",
                        help="stop after S seconds of wall time")
    args = parser.parse_args(argv)
    if args.all == bool(args.topics):
        parser.error("give either topics or -a/--all")
    if args.duration is not None and not args.duration > 0:
        parser.error("--duration must be > 0")
    try:
        topics = None if args.all else _parse_topics(args.topics)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.output or datetime.datetime.now().strftime(DEFAULT_NAME))
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        print(f"error: bag output {out} already exists and is not empty", file=sys.stderr)
        return 2

    stop = {"signal": None}

    def on_signal(signum, _frame) -> None:
        stop["signal"] = signum
    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    context = recorder = None
    try:
        try:
            context = ros.init([], backend="dds")
        except ValueError as exc:            # e.g. a bad ROS_DOMAIN_ID
            print(f"error: {exc}", file=sys.stderr)
            return 2
        try:
            recorder = Recorder(out, context=context, topics=topics,
                                use_sim_time=args.use_sim_time)
        except (OSError, KeyError, ValueError) as exc:
            print(f"error: {exc.args[0] if isinstance(exc, KeyError) else exc}", file=sys.stderr)
            return 2
        names = recorder.topics
        print(f"recording {len(names)} topic(s) to {recorder.path} "
              f"({'sim' if args.use_sim_time else 'wall'} time); Ctrl-C to stop", file=sys.stderr,
              flush=True)
        started = time.monotonic()

        def done() -> bool:
            return stop["signal"] is not None or recorder.failure is not None or (
                args.duration is not None and time.monotonic() - started >= args.duration)
        context.spin(until=done)
    finally:
        if recorder is not None:
            recorder.close()
            print(f"recorded {recorder.message_count} message(s) into {recorder.bag_dir}",
                  file=sys.stderr, flush=True)
            if recorder.failure is not None:
                print(f"error: recording stopped: {recorder.failure}", file=sys.stderr,
                      flush=True)
        if context is not None:
            ros.try_shutdown(context)
        for s, handler in previous.items():
            signal.signal(s, handler)
    return 1 if recorder is not None and recorder.failure is not None else 0
