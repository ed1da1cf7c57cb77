"""Two hosts on one machine: network namespaces ``robot`` and ``pc`` joined by a veth pair.

``prehensile-push launch --netns`` runs the robot side (the bridge, and the F/T compensator next
to its sensor) in one namespace and the controllers with the run monitor in the other, so every
message between them crosses a real network link, with its own interface, addresses and
multicast, as between two machines. Linux only, as root (``ip netns`` from iproute2).
"""
import ctypes
import os
import shutil
import subprocess
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import count

#: The nodes of the robot's computer: the bridge stands for the robot's drivers; the compensator
#: sits next to its sensor, so its two inputs (raw wrench, arm pose) stay on the robot and only
#: its compensated wrench crosses the link, as a sensor's own driver box would do.
ROBOT_NODES = ("sim_bridge", "ft_compensator")
#: 198.18.0.0/15 is reserved for benchmarking networks (RFC 2544): it never clashes with a real
#: network, and every run's pair is in its own namespaces, so runs in parallel reuse it.
ADDRESSES = {"robot": "198.18.0.1", "pc": "198.18.0.2"}
PREFIX_LENGTH = 24
CLONE_NEWNET = 0x40000000
_runs = count(1)
_setns_lock = threading.Lock()


@dataclass(frozen=True)
class Host:
    """One side: its namespace, its end of the veth pair and that end's address."""

    side: str
    namespace: str
    interface: str
    address: str

    def command(self, argv: list[str]) -> list[str]:
        """Return argv run inside this host's namespace (ip netns exec execs, same pid)."""
        return ["ip", "netns", "exec", self.namespace, *argv]


def side_of(executable: str) -> str:
    """Return which host a node runs on: robot or pc."""
    return "robot" if executable in ROBOT_NODES else "pc"


def unavailable() -> str | None:
    """Return why namespaces cannot be made here, or None when they can be tried."""
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        return "network namespaces need root"
    if shutil.which("ip") is None:
        return "no `ip` command (iproute2)"
    return None


def _ip(*args: str) -> None:
    result = subprocess.run(["ip", *args], capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"ip {' '.join(args)}: {result.stderr.strip()}")


@contextmanager
def two_hosts():
    """Make the two namespaces and their link; remove them on the way out, whatever happens.

    Names carry the pid and a per-process run number, so parallel runs (and runs one after the
    other in one test process) never meet. Removing a namespace removes its veth end and with
    it the peer.
    """
    tag = f"{os.getpid()}-{next(_runs)}"
    hosts = {side: Host(side, f"{side}-{tag}", f"v{side[0]}-{tag}", ADDRESSES[side])
             for side in ("robot", "pc")}
    made = []
    try:
        for host in hosts.values():
            _ip("netns", "add", host.namespace)
            made.append(host.namespace)
        robot, pc = hosts["robot"], hosts["pc"]
        _ip("link", "add", robot.interface, "netns", robot.namespace, "type", "veth",
            "peer", "name", pc.interface, "netns", pc.namespace)
        for host in hosts.values():
            ns = host.namespace
            _ip("-n", ns, "addr", "add", f"{host.address}/{PREFIX_LENGTH}", "dev", host.interface)
            _ip("-n", ns, "link", "set", "lo", "up")  # the localhost peer, and local traffic
            _ip("-n", ns, "link", "set", host.interface, "multicast", "on", "up")
            # SPDP multicast (239.255.0.1) needs a route: there is no default route in here
            _ip("-n", ns, "route", "add", "224.0.0.0/4", "dev", host.interface)
        yield hosts
    finally:
        for namespace in made:
            subprocess.run(["ip", "netns", "del", namespace], capture_output=True)


@contextmanager
def entered(host: Host):
    """Run the block's thread inside the host's namespace, then come back.

    Only sockets and threads made inside the block live there (Linux keeps a socket in the
    namespace it was made in, a thread starts in its creator's): the launcher makes its DDS
    domain here, so its monitor is on the pc host, while the rest of the launcher (starting
    processes, ``ip netns del``) stays where it was.
    """
    libc = ctypes.CDLL(None, use_errno=True)
    with _setns_lock, open("/proc/thread-self/ns/net") as home, \
            open(f"/run/netns/{host.namespace}") as there:
        if libc.setns(there.fileno(), CLONE_NEWNET) != 0:
            raise OSError(ctypes.get_errno(), f"setns into {host.namespace}")
        try:
            yield host
        finally:
            if libc.setns(home.fileno(), CLONE_NEWNET) != 0:
                raise OSError(ctypes.get_errno(), "setns back to the launcher's namespace")
