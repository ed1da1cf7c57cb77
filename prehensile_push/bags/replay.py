"""Offline replay: feed a bag's recorded inputs of a node into it in-process, as fast as possible.

The node runs on an :class:`~prehensile_push.ros.inproc.InprocContext` with ``use_sim_time``; the
bag's ``/clock`` is its only time source (wall time never advances, so only sim-time timers
fire).  Its outputs are recorded into a new bag by a :class:`~.record.Recorder` in the same
context.

Order of events.  Messages are published (``publish_raw``, the recorded CDR bytes) in bag order;
``InprocContext.run_until_idle()`` -- deliver everything pending, fire the timers that are due --
is called at the points where the live executor let the node's timers run:

- before each ``/clock`` message: everything logged up to this instant is delivered and the
  timers due at the previous clock value fire, as the live lockstep executor does (it delivers
  all pending messages before it fires timers, and the simulator publishes ``/clock`` after the
  data of its step);
- at each recorded output of the node itself (e.g. ``/object/state`` when replaying the
  estimator), which is not re-published: in the recorded run the node's timer fired exactly
  there, after the messages before it and before those after it (e.g. the planner's
  ``/task/status`` of the same instant) -- so a bag recorded from an in-process run is replayed
  into the node in the very order it saw live, and the outputs come out the same (test:
  ``test_replay_reproduces_recorded_run``);
- before a message that would overflow the node's KEEP_LAST queue of that topic;
- at the end.

Without ``/clock`` in the bag, ``/clock`` is synthesised from the log times (one message per new
log time).  Input publishers offer RELIABLE (matches any subscription) with the recorded
durability, so latched topics (``/surface/pose``) stay latched.
"""
from __future__ import annotations

import importlib
import math
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from prehensile_push.core import state_from_contact_vector
from prehensile_push.interfaces import decode_object_state
from prehensile_push.ros.inproc import InprocContext
from prehensile_push.ros.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from . import contract
from .reader import BagInfo, bag_info, read_messages
from .record import Recorder

#: Nodes ``replay`` can run (the simulator bridge is a source, not a consumer of bags).
REPLAYABLE = ("ft_compensator", "state_estimator", "trajectory_planner", "grasp_controller",
              "admittance_controller")
ESTIMATE_TOPIC = "/object/state"


class ReplayError(Exception):
    """Replay cannot run (unknown node, bad parameters, output exists, ...); message says why."""


@dataclass
class ErrorStats:
    """The estimate (l̂, θ̂ from /object/state) against ground truth (/sim/object_state_true).

    Truth interpolated linearly to each estimate's stamp; errors in mm and degrees.
    """

    t_s: np.ndarray
    l_est_m: np.ndarray
    theta_est_rad: np.ndarray
    l_true_m: np.ndarray
    theta_true_rad: np.ndarray

    @property
    def l_err_mm(self) -> np.ndarray:
        return np.abs(self.l_est_m - self.l_true_m) * 1e3

    @property
    def theta_err_deg(self) -> np.ndarray:
        d = (self.theta_est_rad - self.theta_true_rad + math.pi) % (2 * math.pi) - math.pi
        return np.degrees(np.abs(d))

    def summary(self) -> dict:
        out = {"estimates": int(len(self.t_s)),
               "span_s": float(self.t_s[-1] - self.t_s[0]) if len(self.t_s) else 0.0}
        for key, err in (("l_err_mm", self.l_err_mm), ("theta_err_deg", self.theta_err_deg)):
            out[key] = {"mean": float(np.mean(err)), "p95": float(np.percentile(err, 95)),
                        "max": float(np.max(err)), "final": float(err[-1])}
        out["final"] = {"t_s": float(self.t_s[-1]), "l_est_mm": float(self.l_est_m[-1] * 1e3),
                        "l_true_mm": float(self.l_true_m[-1] * 1e3),
                        "theta_est_deg": float(np.degrees(self.theta_est_rad[-1])),
                        "theta_true_deg": float(np.degrees(self.theta_true_rad[-1]))}
        return out

    def report(self, windows: int = 8) -> str:
        s = self.summary()
        le, te = s["l_err_mm"], s["theta_err_deg"]
        f = s["final"]
        lines = [
            f"estimate vs ground truth ({ESTIMATE_TOPIC} vs {contract.GROUND_TRUTH_TOPIC}): "
            f"{s['estimates']} estimates over {s['span_s']:.2f} s",
            f"  {'':16}{'mean':>9}{'p95':>9}{'max':>9}{'final':>9}",
            f"  {'|l̂ − l| [mm]':16}{le['mean']:9.2f}{le['p95']:9.2f}"
            f"{le['max']:9.2f}{le['final']:9.2f}",
            f"  {'|θ̂ − θ| [deg]':16}{te['mean']:9.2f}{te['p95']:9.2f}"
            f"{te['max']:9.2f}{te['final']:9.2f}",
            f"  final (t = {f['t_s']:.2f} s): l̂ = {f['l_est_mm']:.1f} mm, "
            f"l = {f['l_true_mm']:.1f} mm;"
            f" θ̂ = {f['theta_est_deg']:.2f}°, θ = {f['theta_true_deg']:.2f}°",
            "  over time:",
            f"  {'t [s]':>15}{'|l̂−l| mean':>13}{'max [mm]':>10}"
            f"{'|θ̂−θ| mean':>13}{'max [deg]':>10}",
        ]
        edges = np.linspace(self.t_s[0], self.t_s[-1], windows + 1)
        l_err, t_err = self.l_err_mm, self.theta_err_deg
        for k in range(windows):
            last = k == windows - 1
            sel = (self.t_s >= edges[k]) & ((self.t_s <= edges[k + 1]) if last
                                            else (self.t_s < edges[k + 1]))
            if not sel.any():
                continue
            lines.append(f"  {edges[k]:6.2f} – {edges[k + 1]:6.2f}{l_err[sel].mean():13.2f}"
                         f"{l_err[sel].max():10.2f}{t_err[sel].mean():13.2f}"
                         f"{t_err[sel].max():10.2f}")
        return "\n".join(lines)


@dataclass
class ReplayResult:
    node: str
    bag: Path
    out: Path | None
    fed: int                     # messages published into the node (incl. /clock)
    outputs: int                 # messages the node published (recorded into ``out``)
    wall_s: float
    bag_span_s: float            # log-time span of the replayed messages
    info: BagInfo
    clock_synthesised: bool = False
    stats: ErrorStats | None = None
    skipped_topics: dict[str, str] = field(default_factory=dict)   # topic -> why
    fed_topics: list[str] = field(default_factory=list)            # bag topics fed to the node
    ros_arguments: list[str] = field(default_factory=list)         # what the node was started with
    parameters: dict = field(default_factory=dict)                  # notable values (seed)

    @property
    def truncated(self) -> bool:
        return self.info.truncated

    @property
    def messages_per_s(self) -> float:
        return self.fed / self.wall_s if self.wall_s > 0 else math.inf

    @property
    def real_time_factor(self) -> float:
        return self.bag_span_s / self.wall_s if self.wall_s > 0 else math.inf


def default_output(bag: str | Path, node: str) -> Path:
    """``<BAG>_replay_<node>`` beside the bag (a .mcap file's suffix dropped)."""
    p = Path(bag)
    p = p.with_suffix("") if p.suffix == ".mcap" else p
    return p.with_name(f"{p.name}_replay_{node}")


def _load_class(node_class: str) -> type:
    module, _, name = node_class.partition(":")
    return getattr(importlib.import_module(module), name)


def _stamp_s(message) -> float:
    return message.header.stamp.sec + message.header.stamp.nanosec * 1e-9


def _estimates_lt(cdr_list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stamps [s], l̂ and θ̂ [m, rad] of raw /object/state messages (interfaces.py's decode)."""
    msg_type = contract.message_class("geometry_msgs/msg/PoseWithCovarianceStamped")
    t, l_m, th = [], [], []
    for cdr in cdr_list:
        m = msg_type.deserialize(cdr)
        estimate = decode_object_state(m)
        t.append(_stamp_s(m))
        l_m.append(estimate.l_m)
        th.append(estimate.theta_rad)
    return np.array(t), np.array(l_m), np.array(th)


def _truth_lt(cdr_list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stamps [s], l and θ [m, rad] of raw /sim/object_state_true messages.

    The position is r = (x, y) in grasp_task, as on /object/state; l and θ from it by the core's
    geometry (4.38–4.39).
    """
    msg_type = contract.message_class("geometry_msgs/msg/PoseStamped")
    t, l_m, th = [], [], []
    for cdr in cdr_list:
        m = msg_type.deserialize(cdr)
        length, angle = state_from_contact_vector(m.pose.position.x, m.pose.position.y)
        t.append(_stamp_s(m))
        l_m.append(length)
        th.append(angle)
    return np.array(t), np.array(l_m), np.array(th)


def error_stats(estimates: list[bytes], truth: list[bytes]) -> ErrorStats | None:
    """Estimate-vs-truth statistics from raw /object/state and /sim/object_state_true CDR."""
    if not estimates or not truth:
        return None
    t_e, l_e, th_e = _estimates_lt(estimates)
    t_t, l_t, th_t = _truth_lt(truth)
    order = np.argsort(t_t, kind="stable")
    t_t, l_t, th_t = t_t[order], l_t[order], np.unwrap(th_t[order])
    return ErrorStats(t_e, l_e, th_e, np.interp(t_e, t_t, l_t), np.interp(t_e, t_t, th_t))


def replay(bag: str | Path, node: str = "state_estimator", *,
           params_file: str | Path | None = None,
           parameters: list[str] | None = None, out: str | Path | None = None,
           record: bool = True, progress: bool = False) -> ReplayResult:
    """Replay ``bag`` into ``node`` (see the module docstring); returns what happened.

    :param params_file: a ROS 2 params file applied on top of the node's config/<node>.yaml.
    :param parameters: ``name:=value`` overrides, applied last.
    :param out: output bag directory (default :func:`default_output`); ``record=False``: none.
    :raises BagError: the bag cannot be read at all (missing, empty, not MCAP).
    :raises ReplayError: unknown node, bad parameter, output already exists.
    """
    from prehensile_push.ros.parameters import ParameterError
    from prehensile_push.system import node_spec

    info = bag_info(bag)                           # BagError for missing / empty / not MCAP
    if node not in REPLAYABLE:
        raise ReplayError(f"cannot replay into node '{node}'; choose one of: "
                          + ", ".join(REPLAYABLE))
    spec = node_spec(node)
    cli_args = spec.ros_arguments({"use_sim_time": True})
    if params_file is not None:
        if not Path(params_file).is_file():
            raise ReplayError(f"params file {params_file}: no such file")
        cli_args += ["--params-file", str(params_file)]
    for p in parameters or []:
        if ":=" not in p:
            raise ReplayError(f"parameter {p!r}: expected name:=value")
        cli_args += ["-p", p]
    out_dir = None if not record else Path(out) if out is not None else default_output(bag, node)
    if out_dir is not None and out_dir.exists() and (not out_dir.is_dir()
                                                     or any(out_dir.iterdir())):
        raise ReplayError(f"output {out_dir} already exists (give another -o OUT, or --overwrite)")

    ctx = InprocContext()
    target = None
    try:
        try:
            target = _load_class(spec.node_class)(context=ctx, use_global_arguments=False,
                                                  cli_args=cli_args)
        except (ParameterError, ValueError, FileNotFoundError) as exc:
            raise ReplayError(f"{node}: {exc}" if node not in str(exc) else str(exc)) from None
        result = _run(ctx, target, info, bag, node, out_dir, progress)
        result.ros_arguments = cli_args
        if target.has_parameter("seed"):
            result.parameters["seed"] = target.get_parameter("seed").value
        return result
    finally:
        for n in list(ctx.nodes):
            if isinstance(n, Recorder):
                n.close()
            else:
                n.destroy_node()
        ctx.shutdown()


def _run(ctx: InprocContext, target, info: BagInfo, bag, node: str, out_dir: Path | None,
         progress: bool) -> ReplayResult:
    import prehensile_push.ros as ros

    bag_topics = {t.name: t for t in info.topics}
    clock_topic = contract.CLOCK_TOPIC
    inputs: dict[str, tuple[type, int]] = {}          # topic -> (class, smallest queue depth)
    for sub in target.subscriptions:
        cls, depth = inputs.get(sub.topic_name, (sub.msg_type, 1 << 30))
        q = sub.qos_profile
        inputs[sub.topic_name] = (cls, min(depth, 1 << 30 if q.history == HistoryPolicy.KEEP_ALL
                                           else q.depth))
    outputs = {p.topic_name: p for p in target.publishers}
    skipped: dict[str, str] = {}

    recorder = None
    if out_dir is not None:
        recorder = Recorder(out_dir, context=ctx, flush_period_s=None, node_name="replay_recorder",
                            topics={name: (contract.type_name_of(p.msg_type), p.qos_profile)
                                    for name, p in outputs.items()})
    feeder = ros.Node("bag_replay", context=ctx, use_global_arguments=False)
    publishers = {}
    for name, (cls, _depth) in inputs.items():
        t = bag_topics.get(name)
        if t is None:
            if name != clock_topic:
                skipped[name] = "not in the bag"
            continue
        if t.type_name != contract.type_name_of(cls):
            skipped[name] = f"bag has {t.type_name}, the node takes {contract.type_name_of(cls)}"
            continue
        recorded = contract.from_bag_qos(t.qos[0]) if t.qos else contract.offered_qos(name)
        qos = QoSProfile(depth=max(recorded.depth, 1), reliability=ReliabilityPolicy.RELIABLE,
                         durability=recorded.durability)
        publishers[name] = feeder.create_publisher(cls, name, qos)
    synthesise_clock = clock_topic in inputs and clock_topic not in publishers
    if synthesise_clock:
        publishers[clock_topic] = feeder.create_publisher(ros.ClockMsg, clock_topic, 10)
    clock_pub = publishers.get(clock_topic)
    depth = {name: inputs[name][1] for name in publishers}

    truth_topic = contract.GROUND_TRUTH_TOPIC
    want_truth = node == "state_estimator" and truth_topic in bag_topics \
        and ESTIMATE_TOPIC in outputs
    # The node's data outputs recorded in the live run mark where its steps happened; every node
    # publishes /rosout and /parameter_events, so those mark nothing of this node's.
    markers = {name for name in outputs if name in bag_topics
               and name not in contract.EVERY_NODE_TOPICS}
    wanted = set(publishers) | markers | ({truth_topic} if want_truth else set())
    total = sum(bag_topics[n].count for n in publishers if n in bag_topics)
    truth: list[bytes] = []
    estimates: list[bytes] = []
    if ESTIMATE_TOPIC in outputs and want_truth:
        est_cls = outputs[ESTIMATE_TOPIC].msg_type
        feeder.create_subscription(
            est_cls, ESTIMATE_TOPIC, estimates.append,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT), raw=True)

    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=total, unit="msg", desc=f"replay {node}", file=sys.stderr,
                   mininterval=0.25, dynamic_ncols=True)
    run = ctx.run_until_idle
    pending: dict[str, int] = {}
    fed = 0
    clock_ns = None
    first_ns = last_ns = None
    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for m in read_messages(bag, topics=wanted, on_truncated="ignore"):
            topic = m.topic
            if topic in markers:
                run()
                pending.clear()
                continue
            if topic == truth_topic and topic not in publishers:
                truth.append(m.cdr)
                continue
            pub = publishers.get(topic)
            if pub is None:
                continue
            if first_ns is None:
                first_ns = m.log_time_ns
            last_ns = m.log_time_ns
            if pub is clock_pub and not synthesise_clock:
                run()
                pending.clear()
            elif synthesise_clock and (clock_ns is None or m.log_time_ns > clock_ns):
                run()
                pending.clear()
                clock_ns = m.log_time_ns
                c = ros.ClockMsg()
                c.clock.sec, c.clock.nanosec = divmod(clock_ns, 1_000_000_000)
                clock_pub.publish(c)
            n = pending.get(topic, 0)
            if n >= depth[topic]:
                run()
                pending.clear()
                n = 0
            pending[topic] = n + 1
            pub.publish_raw(m.cdr)
            fed += 1
            if bar is not None and fed % 500 == 0:
                bar.update(500)
        run()
    wall = time.perf_counter() - started
    if bar is not None:
        bar.update(fed % 500)
        bar.close()
    outputs_count = recorder.message_count if recorder is not None else 0
    if recorder is not None:
        recorder.close()
    stats = error_stats(estimates, truth) if want_truth else None
    return ReplayResult(node=node, bag=info.path, out=out_dir, fed=fed, outputs=outputs_count,
                        wall_s=wall, bag_span_s=((last_ns - first_ns) * 1e-9) if fed else 0.0,
                        info=info, clock_synthesised=synthesise_clock, stats=stats,
                        skipped_topics=skipped,
                        fed_topics=[n for n in publishers if n in bag_topics])
