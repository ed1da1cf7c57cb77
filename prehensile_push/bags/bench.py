"""``prehensile-push bench replay [--bag B]``: how fast ``replay`` runs the estimator on a recorded run.

Measures ``replay`` of the state estimator (messages fed per second of wall time, and bag time
per wall time = × real time; the output bag is written, as the command does) next to a bare
``rosbags`` read + deserialise of the same topics of the same file -- the floor any replay has
to stand on -- and the ratio.  Without ``--bag`` it first records a run of
config/scenarios/p1_to_minus45.yaml in-process (15-30 s of wall time).  Prints numbers; asserts
nothing.  Each figure is the median of ``REPEATS`` runs.
"""
from __future__ import annotations

import contextlib
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPEATS = 3
NODE = "state_estimator"


def _record_run(tmp: Path) -> Path:
    from prehensile_push.launching.run import RunOptions, run_inproc
    from prehensile_push.paths import scenario_file
    from prehensile_push.scenarios import load_scenario

    path = scenario_file("p1_to_minus45")
    bag = tmp / "p1_to_minus45"
    print(f"recording a run of {path.name} (in-process) …", file=sys.stderr, flush=True)
    started = time.monotonic()
    with _stdout_to_stderr():         # pybullet writes its warnings to fd 1: keep stdout numbers
        run_inproc(load_scenario(path), str(path), RunOptions(record=str(bag)))
    print(f"recorded in {time.monotonic() - started:.1f} s", file=sys.stderr, flush=True)
    return bag


@contextlib.contextmanager
def _stdout_to_stderr():
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _our_read(mcap: Path, topics: set[str]) -> tuple[int, float]:
    """(messages, wall s) of our reader alone, no node: read_messages of the same topics."""
    from .reader import read_messages

    started = time.perf_counter()
    n = sum(1 for _ in read_messages(mcap, topics=topics, on_truncated="ignore"))
    return n, time.perf_counter() - started


def _rosbags_read(bag_dir: Path, topics: set[str]) -> tuple[int, float, int, int]:
    """(messages, wall s, first and last log time ns) of a rosbags AnyReader read + deserialise."""
    from rosbags.highlevel import AnyReader

    from .schema import typestore

    started = time.perf_counter()
    n, first, last = 0, None, None
    with AnyReader([bag_dir], default_typestore=typestore()) as reader:
        connections = [c for c in reader.connections if c.topic in topics]
        deserialize = reader.deserialize
        for conn, ns, raw in reader.messages(connections=connections):
            deserialize(raw, conn.msgtype)
            n += 1
            first = ns if first is None else first
            last = ns
    return n, time.perf_counter() - started, first or 0, last or 0


def bench_replay(bag: str | None) -> int:
    from .reader import BagError, resolve_mcap
    from .replay import replay

    with tempfile.TemporaryDirectory(prefix="bench_replay_") as tmp:
        tmp = Path(tmp)
        try:
            mcap = resolve_mcap(_record_run(tmp) if bag is None else bag)
        except BagError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        bag_dir = mcap.parent              # rosbags opens bag directories
        runs = []
        try:
            for k in range(REPEATS):
                started = time.perf_counter()
                r = replay(mcap, NODE, out=tmp / f"out{k}", progress=False)
                runs.append((r, time.perf_counter() - started))
        except BagError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        r = runs[0][0]
        topics = set(r.fed_topics)
        loop_s = statistics.median(x.wall_s for x, _ in runs)
        total_s = statistics.median(t for _, t in runs)
        reads = [_rosbags_read(bag_dir, topics) for _ in range(REPEATS)]
        ours_read_s = statistics.median(_our_read(mcap, topics)[1] for _ in range(REPEATS))
        n_rb = reads[0][0]
        rb_s = statistics.median(x[1] for x in reads)
        span_s = r.bag_span_s
        ours_rate, rb_rate = r.fed / loop_s, n_rb / rb_s

    print(f"replay of {NODE} on {mcap.name}: {r.fed} messages on {len(topics)} topics "
          f"({', '.join(sorted(topics))}), {span_s:.2f} s of bag; median of {REPEATS}")
    print(f"{'':34}{'messages/s':>12}{'× real time':>13}{'wall [s]':>10}")
    print(f"{'replay (feed loop)':34}{ours_rate:12.0f}{span_s / loop_s:13.2f}{loop_s:10.3f}")
    print(f"{'replay (whole call, incl. setup)':34}{r.fed / total_s:12.0f}{span_s / total_s:13.2f}"
          f"{total_s:10.3f}")
    print(f"{'our reader alone (no node)':34}{r.fed / ours_read_s:12.0f}"
          f"{span_s / ours_read_s:13.2f}{ours_read_s:10.3f}")
    print(f"{'rosbags read + deserialise':34}{rb_rate:12.0f}{span_s / rb_s:13.2f}{rb_s:10.3f}")
    print(f"{'ratio replay / rosbags':34}{ours_rate / rb_rate:12.3f}")
    if n_rb != r.fed:
        print(f"note: rosbags read {n_rb} messages, replay fed {r.fed}")
    return 0
