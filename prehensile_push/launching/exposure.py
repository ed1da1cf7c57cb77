"""`prehensile-push exposure` (root): what the default settings bind, advertise and send.

A host made of a network namespace with ``lo`` and one veth end (198.18.0.1/24, multicast on, a
default route through it, so that leaving loopback is possible and can be seen); the other
end, a second namespace at 198.18.0.2, stands for the network. ``sim_bridge`` and
``ft_compensator`` run on the host with the default environment (no
``ROS_AUTOMATIC_DISCOVERY_RANGE``, ``ROS_STATIC_PEERS`` or ``CYCLONEDDS_URI``: LOCALHOST,
discovery.py), and this measures:

1. ``processes``: each process's bound UDP sockets (address, port) and the multicast groups
   joined in the namespace (``/proc``, exposure_wire.py);
2. ``advertised``: the locators each participant announces in SPDP, decoded from a capture of
   ``lo`` (and of the veth, when something on the network made it announce there);
3. ``quiet``: every frame the host sends out of its veth while nothing else is on the network;
4. ``inbound``: which bound ports take a datagram from the network (a UDP datagram from the
   other namespace to 198.18.0.1:port; an ICMP port-unreachable means closed);
5. ``asked``: a participant on the network asks -- ``bag record /clock`` in the other
   namespace with ROS 2's unicast recipe aimed at the host (``ROS_STATIC_PEERS=198.18.0.1``):
   the frames the host then sends out, and how many ``/clock`` samples reach the asker.
"""
import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import netns
from .exposure_wire import (bound_udp_sockets, is_loopback, multicast_groups, sent_flows,
                            spdp_locators)
from .rtps_capture import LinkCapture

NODES = ("sim_bridge", "ft_compensator")
#: What makes an environment non-default for discovery (cleared for the host's processes).
DISCOVERY_ENV = ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS", "CYCLONEDDS_URI",
                 "ROS_LOCALHOST_ONLY", "PREHENSILE_PUSH_DDS_NETWORK",
                 "PREHENSILE_PUSH_DDS_LOOPBACK")


def default_environment() -> dict:
    """Return this process's environment without discovery settings: our layer's defaults."""
    env = {k: v for k, v in os.environ.items() if k not in DISCOVERY_ENV}
    env.update(PREHENSILE_PUSH_BACKEND="dds", PYTHONUNBUFFERED="1")
    return env


def _node_commands() -> dict[str, list[str]]:
    from prehensile_push.paths import scenario_file
    from prehensile_push.scenarios import load_scenario
    from prehensile_push.system import node_spec
    from .run import RunOptions, scenario_parameters
    path = scenario_file("p1_to_minus45")
    params = scenario_parameters(load_scenario(path), str(path), RunOptions())
    return {name: [sys.executable, "-m", "prehensile_push.cli", "run", name,
                   *node_spec(name).ros_arguments(params.get(name))] for name in NODES}


def probe_inbound(lan: "netns.Host", address: str, ports, timeout_s: float = 0.5) -> dict:
    """Send one non-RTPS datagram from ``lan`` to each port; return {port: what happened}."""
    with netns.entered(lan):  # the sockets live in the namespace they are made in
        probes = {port: socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for port in ports}
    out = {}
    for port, sock in probes.items():
        with sock:
            sock.settimeout(timeout_s)
            sock.connect((address, port))
            sock.send(b"exposure probe: not RTPS")
            try:
                sock.recv(1)
                out[port] = "answered"
            except ConnectionRefusedError:
                out[port] = "closed (ICMP port unreachable)"
            except socket.timeout:
                out[port] = "open (delivered to a socket)"
        time.sleep(0.05)  # the kernel rate-limits its ICMP errors
    return out


def _rows(flows) -> list[dict]:
    return [{"protocol": p, "source": s, "destination": d, "source_port": sp,
             "destination_port": dp, "frames": n} for (p, s, d, sp, dp), n in flows.most_common()]


def _flows(frames) -> dict:
    """Frames out of the link (all, UDP) and the UDP frames that came in."""
    rows = _rows(sent_flows(frames))
    incoming = _rows(sent_flows([(True, frame) for out, frame in frames if not out]))
    return {"frames_out": sum(r["frames"] for r in rows),
            "udp_frames_out": sum(r["frames"] for r in rows if r["protocol"] == "udp"),
            "flows": rows,
            "udp_frames_in": sum(r["frames"] for r in incoming if r["protocol"] == "udp"),
            "flows_in": [r for r in incoming if r["protocol"] == "udp"]}


def _wait_for_participants(capture, count: int, timeout_s: float) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        seen = spdp_locators(list(capture.frames))
        if len(seen) >= count:
            return seen
        time.sleep(0.5)
    return spdp_locators(list(capture.frames))


def measure(quiet_s: float = 5.0, asked_s: float = 10.0, start_timeout_s: float = 90.0) -> dict:
    """Run the host and the asker (see the module doc); return the report."""
    problem = netns.unavailable()
    if problem:
        raise RuntimeError(problem)
    load_before = os.getloadavg()
    with netns.two_hosts() as hosts, tempfile.TemporaryDirectory() as tmp:
        host, lan = hosts["robot"], hosts["pc"]
        netns._ip("-n", host.namespace, "route", "add", "default", "via", lan.address)
        children: dict[str, subprocess.Popen] = {}
        lo = netns.Host(host.side, host.namespace, "lo", "127.0.0.1")
        try:
            with LinkCapture(lo) as lo_capture, LinkCapture(host) as link:
                env = default_environment()
                for name, argv in _node_commands().items():
                    log = open(Path(tmp) / f"{name}.log", "w")
                    children[name] = subprocess.Popen(host.command(argv), env=env, stdout=log,
                                                      stderr=subprocess.STDOUT)
                advertised = _wait_for_participants(lo_capture, len(NODES), start_timeout_s)
                time.sleep(2.0)  # past start-up: the nodes run and talk on lo
                mark = len(link.frames)
                time.sleep(quiet_s)
                quiet = _flows(link.frames[mark:len(link.frames)])
                processes = {name: {"pid": child.pid, "running": child.poll() is None,
                                    "udp_sockets": [{"address": a, "port": p} for a, p in
                                                    bound_udp_sockets(child.pid)]}
                             for name, child in children.items()}
                groups = multicast_groups(children[NODES[0]].pid)
                ports = sorted({s["port"] for p in processes.values() for s in p["udp_sockets"]})
                inbound = probe_inbound(lan, host.address, ports)
                mark = len(link.frames)
                asked = _ask(lan, host, Path(tmp), asked_s)
                asked.update(_flows(link.frames[mark:len(link.frames)]))
                on_link = spdp_locators([f for f in link.frames[mark:] if f[0]])
                asked["advertised_on_link"] = on_link
                advertised = {**advertised, **spdp_locators(list(lo_capture.frames))}
                loopback = _rows(sent_flows(list(lo_capture.frames)))
                drops = (lo_capture.kernel_drops, link.kernel_drops)
        finally:
            for child in children.values():
                if child.poll() is None:
                    child.send_signal(signal.SIGINT)
            for child in children.values():
                try:
                    child.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait()
    return {"host": host.address, "processes": processes, "multicast_groups": groups,
            "advertised": advertised, "quiet": {"seconds": quiet_s, **quiet},
            "loopback_flows": loopback,
            "inbound": inbound, "asked": asked, "capture_kernel_drops": list(drops),
            "load_before": [round(v, 2) for v in load_before],
            "load_after": [round(v, 2) for v in os.getloadavg()]}


def _ask(lan: "netns.Host", host: "netns.Host", tmp: Path, seconds: float) -> dict:
    """Ask the host for /clock from the network (unicast discovery to it), as a participant."""
    from prehensile_push.bags import BagError, bag_info
    from prehensile_push.ros.discovery import interface_fragment
    bag = tmp / "asker"
    env = dict(default_environment(), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               ROS_STATIC_PEERS=host.address, CYCLONEDDS_URI=interface_fragment(lan.interface))
    argv = [sys.executable, "-m", "prehensile_push.cli", "bag", "record", "/clock", "-o",
            str(bag), "--duration", str(seconds)]
    done = subprocess.run(lan.command(argv), env=env, capture_output=True, text=True,
                          timeout=seconds + 60)
    try:
        received = bag_info(bag).message_count
    except BagError as exc:
        received = f"no bag: {exc}"
    return {"seconds": seconds, "asker": f"{lan.address}, ROS_STATIC_PEERS={host.address}",
            "asker_exit_code": done.returncode, "clock_samples_received": received}


def summary(report: dict) -> str:
    """Return the report as a few lines of text."""
    lines = [f"host {report['host']} (a namespace with lo and a veth; default settings)"]
    for name, p in report["processes"].items():
        bound = ", ".join(f"{s['address']}:{s['port']}" for s in p["udp_sockets"])
        lines.append(f"  {name} (pid {p['pid']}): UDP bound to {bound or 'nothing'}")
    lines.append(f"  multicast groups joined (besides 224.0.0.1): "
                 f"{report['multicast_groups'] or 'none'}")
    for prefix, part in report["advertised"].items():
        locs = sorted({f"{loc['address']}:{loc['port']}" for key, values in part.items()
                       if key != "user_data" for loc in values})
        lines.append(f"  participant {prefix[:8]}… advertises {', '.join(locs)} "
                     f"(USER_DATA {part['user_data']!r})")
    quiet = report["quiet"]
    lines.append(f"quiet network, {quiet['seconds']:g} s: {quiet['frames_out']} frame(s) out of "
                 f"the veth, {quiet['udp_frames_out']} of them UDP")
    lines += [f"    {f['protocol']} {f['source']}:{f['source_port']} -> "
              f"{f['destination']}:{f['destination_port']}: {f['frames']}" for f in quiet["flows"]]
    lines.append("inbound from the network: " + ", ".join(
        f"{port} {state}" for port, state in report["inbound"].items()))
    asked = report["asked"]
    lines.append(f"asked ({asked['asker']}), {asked['seconds']:g} s: "
                 f"{asked['udp_frames_in']} UDP frame(s) in, {asked['frames_out']} frame(s) out, "
                 f"{asked['udp_frames_out']} of them UDP; /clock samples the asker got: "
                 f"{asked['clock_samples_received']}")
    lines += [f"    in: udp {f['source']}:{f['source_port']} -> "
              f"{f['destination']}:{f['destination_port']}: {f['frames']}"
              for f in asked["flows_in"][:8]]
    lines += [f"    {f['protocol']} {f['source']}:{f['source_port']} -> "
              f"{f['destination']}:{f['destination_port']}: {f['frames']}"
              for f in asked["flows"][:8]]
    ports = {}
    for f in report["loopback_flows"]:
        if f["protocol"] == "udp":
            ports.setdefault(f["source_port"], set()).add(f["destination_port"])
    lines.append("sent on lo from ports: " + ", ".join(
        f"{src} -> {sorted(dst)}" for src, dst in sorted(ports.items())))
    off = [loc for part in report["advertised"].values() for key, values in part.items()
           if key != "user_data" for loc in values if not is_loopback(loc["address"])]
    lines.append(f"non-loopback locators advertised on lo: {len(off)}")
    return "\n".join(lines)


def exposure_main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="prehensile-push exposure",
        description="With the default settings, what is bound, advertised and sent off "
                    "loopback by two of the system's processes (root: network namespaces).")
    parser.add_argument("--quiet-s", type=float, default=5.0,
                        help="seconds of capture with nothing else on the network")
    parser.add_argument("--asked-s", type=float, default=10.0,
                        help="seconds a participant on the network asks for /clock")
    parser.add_argument("--json", help="write the whole report here")
    args = parser.parse_args(argv)
    problem = netns.unavailable()
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    report = measure(args.quiet_s, args.asked_s)
    print(summary(report))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(report, indent=1))
    return 0
