"""Command-line entry points of the bag layer.

``prehensile-push bag info|record|play|render ...`` (:func:`bag_main`) and
``prehensile-push replay`` (:func:`replay_main`).  ``info`` needs no ROS transport; record, play
and replay import theirs (render: matplotlib) lazily, so ``prehensile_push.bags`` stays
importable without one.
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from .reader import BagError, info_or_report

BAG_USAGE = """usage: prehensile-push bag COMMAND ...

commands:
  info BAG                                        summary: duration, topics, types, counts, QoS
  record -o OUT [TOPIC ... | -a] [--use-sim-time] [--duration S]
                                                  record topics over DDS
  play BAG [--rate R] [--topics T ...] [--loop] [--clock [HZ]]
                                                  publish a bag over DDS with its timing and QoS
  render BAG -o OUT.gif|OUT.mp4 [--fps N] [--speed X]
                                                  animate the run's side view in the task plane

`prehensile-push bag COMMAND --help` for the options of one."""


def info_main(argv: list[str] | None = None) -> int:
    """``prehensile-push bag info BAG``: print the bag summary; 0 on success.

    On a bag that cannot be read prints ``error: <reason>`` (one line, no traceback) to
    stderr and returns 2; a truncated bag is summarised and returns 0 with a warning line.
    """
    parser = argparse.ArgumentParser(prog="prehensile-push bag info",
                                     description="Summarise a rosbag2 MCAP bag.")
    parser.add_argument("bag", help="bag directory or .mcap file")
    args = parser.parse_args(argv)
    info = info_or_report(args.bag)
    if info is None:
        return 2
    print(info)
    return 0


def render_main(argv: list[str] | None = None) -> int:
    """``prehensile-push bag render BAG -o OUT [--fps N] [--speed X]``; 0 if written, else 2."""
    parser = argparse.ArgumentParser(
        prog="prehensile-push bag render",
        description="Animate a recorded run: the side view in the task plane (table, gripper, "
                    "rod simulated and estimated, forces, grip, phase). GIF needs nothing more "
                    "(Pillow); MP4 needs ffmpeg on PATH.")
    parser.add_argument("bag", help="bag directory or .mcap file")
    parser.add_argument("-o", "--output", required=True, metavar="OUT",
                        help="output file, .gif or .mp4")
    parser.add_argument("--fps", type=float, default=20.0, help="frames per second (20)")
    parser.add_argument("--speed", type=float, default=1.0,
                        help="run seconds per animation second (1: real time)")
    parser.add_argument("--rod-length", type=float, default=0.30, metavar="M",
                        help="drawn length of the simulated rod [m] (0.30; not in the bag)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    from .render import render
    try:
        frames = render(args.bag, args.output, fps=args.fps, speed=args.speed,
                        rod_length_m=args.rod_length, progress=not args.quiet)
    except BagError as exc:  # RenderError included
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {args.output}: {frames} frames at {args.fps:g} fps")
    return 0


def bag_main(argv: list[str] | None = None) -> int:
    """``prehensile-push bag info|record|play|render ...``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(BAG_USAGE)
        return 0 if argv else 2
    command, rest = argv[0], argv[1:]
    if command == "info":
        return info_main(rest)
    if command == "record":
        from .record import record_main
        return record_main(rest)
    if command == "play":
        from .play import play_main
        return play_main(rest)
    if command == "render":
        return render_main(rest)
    print(f"error: unknown bag command '{command}'\n{BAG_USAGE}", file=sys.stderr)
    return 2


def _looks_like_bag_dir(path: Path) -> bool:
    """Only a directory holding nothing but bag files may be overwritten."""
    return path.is_dir() and all(
        p.is_file() and (p.suffix == ".mcap" or p.name in ("metadata.yaml", "metadata.yaml.tmp"))
        for p in path.iterdir())


def replay_main(argv: list[str] | None = None) -> int:
    """``prehensile-push replay BAG --node NODE [--params FILE] [-p NAME:=VALUE ...] [-o OUT]``.

    0 on success (also for a truncated bag, replayed up to the cut, with a warning); 2 with a
    one-line ``error: ...`` on stderr when the bag cannot be read or the arguments are wrong.
    """
    from .replay import REPLAYABLE, ReplayError, default_output, replay

    parser = argparse.ArgumentParser(
        prog="prehensile-push replay",
        description="Feed a bag's recorded inputs of a node into it offline (in-process, as fast "
                    "as possible), record its outputs into a new bag and, for the estimator on a "
                    "bag with /sim/object_state_true, print its errors against ground truth.")
    parser.add_argument("bag", help="bag directory or .mcap file")
    parser.add_argument("--node", required=True, choices=REPLAYABLE, help="the node to run")
    parser.add_argument("--params", metavar="FILE",
                        help="ROS 2 params file applied on top of config/<node>.yaml")
    parser.add_argument("-p", "--param", action="append", default=[], metavar="NAME:=VALUE",
                        help="a parameter override, applied last (repeatable), e.g. "
                             "-p initial_variance_m2:=0.02")
    parser.add_argument("-o", "--output", metavar="OUT",
                        help="output bag directory (default <BAG>_replay_<node>)")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the output bag if it exists")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    out = Path(args.output) if args.output else default_output(args.bag, args.node)
    info = info_or_report(args.bag)
    if info is None:
        return 2
    if args.overwrite and out.exists():
        if not _looks_like_bag_dir(out):
            print(f"error: {out} exists and is not a bag directory; not overwriting it",
                  file=sys.stderr)
            return 2
        shutil.rmtree(out)
    if info.truncated:
        print(f"warning: {info.path}: file is truncated ({info.truncation_note}); replaying the "
              f"{info.message_count} messages before the cut", file=sys.stderr, flush=True)
    try:
        result = replay(args.bag, args.node, params_file=args.params, parameters=args.param,
                        out=out, progress=not args.quiet)
    except (BagError, ReplayError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"replayed {result.fed} messages of {result.bag} into {result.node} in "
          f"{result.wall_s:.2f} s ({result.messages_per_s:,.0f} msg/s, "
          f"{result.real_time_factor:.1f}× real time over {result.bag_span_s:.2f} s of bag)"
          + (" with /clock synthesised from log times" if result.clock_synthesised else ""))
    print("node started with: " + " ".join(result.ros_arguments))
    if "seed" in result.parameters and not any(a.startswith("seed:=") for a in args.param):
        print(f"  (seed = {result.parameters['seed']}; a run launched from a scenario gives the "
              "node the scenario's seed: pass -p seed:=N to reproduce it)")
    for topic, why in result.skipped_topics.items():
        print(f"  input {topic} not fed: {why}")
    print(f"outputs: {result.outputs} messages -> {result.out}")
    if result.stats is not None:
        print(result.stats.report())
    if result.truncated:
        print(f"warning: {result.bag}: file is truncated ({info.truncation_note}); only the part "
              "before the cut was replayed", file=sys.stderr)
    return 0
