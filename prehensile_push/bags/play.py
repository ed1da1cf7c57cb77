"""``prehensile-push bag play``: publish a bag over DDS with its messages' recorded timing and QoS.

Like ``ros2 bag play``: each message goes out at ``start + (log_time − first log_time) / rate``
as the recorded CDR bytes (``publish_raw``, no re-serialisation), on a publisher with the
topic's recorded offered QoS (latched topics stay latched; a bag without QoS -- e.g. a bare
.mcap from rosbags' writer -- falls back to the package's topic contract, else ROS's default).
``--clock [HZ]`` publishes ``/clock`` from the bag's time, HZ ticks per second of bag time
(default 1000), so nodes with ``use_sim_time`` run on the recording's time; the recorded
``/clock`` messages are then not played.
"""
from __future__ import annotations

import argparse
import signal
import sys
import time
import warnings

from . import contract
from .reader import info_or_report, read_messages

DEFAULT_CLOCK_HZ = 1000.0


def play_main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="prehensile-push bag play",
        description="Publish a rosbag2 MCAP bag over DDS with its recorded timing and QoS.")
    parser.add_argument("bag", help="bag directory or .mcap file")
    parser.add_argument("-r", "--rate", type=float, default=1.0,
                        help="playback speed factor (default 1.0)")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help="play only these topics")
    parser.add_argument("-l", "--loop", action="store_true", help="play the bag again and again")
    parser.add_argument("--clock", nargs="?", type=float, const=DEFAULT_CLOCK_HZ, metavar="HZ",
                        help="publish /clock from the bag's time at HZ per second of bag time "
                             f"(default {DEFAULT_CLOCK_HZ:.0f}); recorded /clock is then skipped")
    parser.add_argument("--delay", type=float, default=0.5, metavar="S",
                        help="wall seconds to wait after creating the publishers, for DDS "
                             "discovery, before the first message (default 0.5)")
    args = parser.parse_args(argv)
    if not args.rate > 0:
        parser.error("--rate must be > 0")
    if args.clock is not None and not args.clock > 0:
        parser.error("--clock HZ must be > 0")
    if args.delay < 0:
        parser.error("--delay must be >= 0")
    info = info_or_report(args.bag)
    if info is None:
        return 2
    if info.truncated:
        print(f"warning: {info.path}: file is truncated ({info.truncation_note}); playing the "
              f"{info.message_count} messages before the cut", file=sys.stderr)
    by_name = {t.name: t for t in info.topics}
    if args.topics:
        missing = [t for t in args.topics if t not in by_name]
        if missing:
            print(f"error: not in the bag: {', '.join(missing)} (it has: {', '.join(by_name)})",
                  file=sys.stderr)
            return 2
        selected = list(dict.fromkeys(args.topics))
    else:
        selected = list(by_name)
    clock_topic = contract.CLOCK_TOPIC
    if args.clock is not None:
        selected = [t for t in selected if t != clock_topic]

    import prehensile_push.ros as ros

    stop = {"signal": None}

    def on_signal(signum, _frame) -> None:
        stop["signal"] = signum
    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    ctx = None
    try:
        try:
            ctx = ros.init([], backend="dds")
        except ValueError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        node = ros.Node("bag_player", context=ctx, use_global_arguments=False)
        publishers = {}
        for name in selected:
            t = by_name[name]
            try:
                cls = contract.message_class(t.type_name)
            except KeyError:
                print(f"warning: {name}: type {t.type_name} is not one our transport has; "
                      "not played", file=sys.stderr)
                continue
            qos = contract.from_bag_qos(t.qos[0]) if t.qos else contract.offered_qos(name)
            publishers[name] = node.create_publisher(cls, name, qos)
        clock_pub = None
        if args.clock is not None:
            clock_pub = node.create_publisher(ros.ClockMsg, clock_topic,
                                              contract.offered_qos(clock_topic))
        if not publishers and clock_pub is None:
            print("error: nothing to play", file=sys.stderr)
            return 2
        print(f"playing {info.path} ({len(publishers)} topic(s), rate {args.rate:g}"
              f"{', /clock at %g Hz' % args.clock if clock_pub else ''}"
              f"{', looping' if args.loop else ''}); Ctrl-C to stop", file=sys.stderr, flush=True)
        _sleep_until(time.monotonic() + args.delay, stop)
        played = 0
        while stop["signal"] is None:
            played += _play_once(args.bag, publishers, clock_pub, args.rate, args.clock, stop)
            if not args.loop or played == 0:
                break
        _sleep_until(time.monotonic() + 0.3, stop)   # let reliable writers deliver the tail
        print(f"played {played} message(s)", file=sys.stderr, flush=True)
        return 0
    finally:
        if ctx is not None:
            ros.try_shutdown(ctx)
        for s, handler in previous.items():
            signal.signal(s, handler)


def _sleep_until(deadline: float, stop: dict) -> bool:
    """Sleep until the monotonic ``deadline``; False if a stop signal came first."""
    while stop["signal"] is None:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return True
        time.sleep(min(remaining, 0.05))
    return False


def _play_once(bag, publishers: dict, clock_pub, rate: float, clock_hz: float | None,
               stop: dict) -> int:
    from prehensile_push.ros.messages import Clock

    played = 0
    start_wall = None
    t0 = None
    tick_ns = None if clock_hz is None else max(1, int(round(1e9 / clock_hz)))
    next_tick = None
    clock_msg = Clock()

    def wall_of(ns: int) -> float:
        return start_wall + (ns - t0) * 1e-9 / rate

    def tick(ns: int) -> None:
        clock_msg.clock.sec, clock_msg.clock.nanosec = divmod(ns, 1_000_000_000)
        clock_pub.publish(clock_msg)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # truncation was reported up front
        for m in read_messages(bag, topics=list(publishers), on_truncated="ignore"):
            if stop["signal"] is not None:
                break
            if t0 is None:
                t0, start_wall = m.log_time_ns, time.monotonic()
                next_tick = t0
            if tick_ns is not None:
                while next_tick <= m.log_time_ns:
                    if not _sleep_until(wall_of(next_tick), stop):
                        return played
                    tick(next_tick)
                    next_tick += tick_ns
            if not _sleep_until(wall_of(m.log_time_ns), stop):
                break
            publishers[m.topic].publish_raw(m.cdr)
            played += 1
    return played
