"""What a process exposes, read from the kernel and from the wire (pure parsing, no capture).

- :func:`bound_udp_sockets`: a process's UDP sockets, (address, port), from ``/proc/<pid>/fd``
  (socket inodes) and ``/proc/<pid>/net/udp`` / ``udp6`` (its network namespace's table);
- :func:`multicast_groups`: the groups joined per interface (``/proc/<pid>/net/igmp``);
- :func:`spdp_locators`: the locators each participant advertises in SPDP (the RTPS
  participant announcement: PID_DEFAULT_/METATRAFFIC_ UNICAST/MULTICAST_LOCATOR, DDSI-RTPS 2.5
  §9.6.2.2), decoded from captured datagrams with rtps_capture's reassembly;
- :func:`sent_flows`: the IPv4 flows of captured frames, (protocol, source, destination, ports).

Hand-written for the same reason as rtps_capture.py: no RTPS dissector is a dependency here.
"""
import os
import socket
import struct
from collections import Counter

from .rtps_capture import DATA, PID_SENTINEL, _datagrams, _skip_parameters, _submessages

SPDP_WRITER = bytes.fromhex("000100c2")  # ENTITYID_SPDP_BUILTIN_PARTICIPANT_WRITER
LOCATOR_PIDS = {0x0031: "default_unicast", 0x0032: "metatraffic_unicast",
                0x0033: "metatraffic_multicast", 0x0048: "default_multicast"}
PID_USER_DATA = 0x002C
LOCATOR_KINDS = {1: "udpv4", 2: "udpv6"}
IP_PROTOCOLS = {1: "icmp", 2: "igmp", 6: "tcp", 17: "udp"}


def _inodes(pid: int) -> set[int]:
    out = set()
    fd_dir = f"/proc/{pid}/fd"
    for fd in os.listdir(fd_dir):
        try:
            target = os.readlink(f"{fd_dir}/{fd}")
        except OSError:
            continue  # closed meanwhile
        if target.startswith("socket:["):
            out.add(int(target[8:-1]))
    return out


def _address(hex_address: str) -> str:
    raw = bytes.fromhex(hex_address)
    if len(raw) == 4:  # the kernel prints the 32-bit address in host (little-endian) order
        return socket.inet_ntop(socket.AF_INET, raw[::-1])
    words = b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
    return socket.inet_ntop(socket.AF_INET6, words)


def bound_udp_sockets(pid: int) -> list[tuple[str, int]]:
    """Return the (address, port) of every UDP socket process ``pid`` holds, sorted."""
    inodes = _inodes(pid)
    out = []
    for table in ("udp", "udp6"):
        try:
            lines = open(f"/proc/{pid}/net/{table}").read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            local, inode = fields[1], int(fields[9])
            if inode in inodes:
                address, port = local.rsplit(":", 1)
                out.append((_address(address), int(port, 16)))
    return sorted(out)


def multicast_groups(pid: int) -> dict[str, list[str]]:
    """Return {interface: [IPv4 groups joined]} in the namespace of ``pid``, but 224.0.0.1.

    (224.0.0.1, all hosts, is joined by the kernel on every multicast-capable interface.)
    """
    out: dict[str, list[str]] = {}
    device = None
    try:
        lines = open(f"/proc/{pid}/net/igmp").read().splitlines()[1:]
    except OSError:
        return out
    for line in lines:
        if not line.startswith((" ", "\t")):  # "1\tlo        :     1      V3"
            device = line.split()[1]
            continue
        group = socket.inet_ntoa(bytes.fromhex(line.split()[0])[::-1])
        if group != "224.0.0.1":
            out.setdefault(device, []).append(group)
    return out


def _locator(value: bytes, order: str) -> dict | None:
    if len(value) < 24:
        return None
    kind, port = struct.unpack_from(order + "iI", value, 0)
    address = value[8:24]
    if kind == 1:
        text = socket.inet_ntoa(address[12:])
    elif kind == 2:
        text = socket.inet_ntop(socket.AF_INET6, address)
    else:
        text = address.hex()
    return {"kind": LOCATOR_KINDS.get(kind, str(kind)), "address": text, "port": port}


def _participant(body: bytes, flags: int) -> dict | None:
    """Decode one SPDP DATA submessage body: {locators by PID, user_data}."""
    order = "<" if flags & 1 else ">"
    (to_inline_qos,) = struct.unpack_from(order + "H", body, 2)
    position = 4 + to_inline_qos
    if flags & 0x02:
        position = _skip_parameters(body, position, order)
    if not flags & 0x04 or position is None or position + 4 > len(body):
        return None  # a dispose (the participant left): no data
    order = "<" if body[position:position + 2] in (b"\x00\x03", b"\x00\x01") else ">"
    position += 4
    out: dict = {name: [] for name in LOCATOR_PIDS.values()}
    out["user_data"] = ""
    while position + 4 <= len(body):
        pid, length = struct.unpack_from(order + "HH", body, position)
        value = body[position + 4:position + 4 + length]
        position += 4 + length
        pid &= 0x3FFF
        if pid == PID_SENTINEL:
            break
        if pid in LOCATOR_PIDS:
            locator = _locator(value, order)
            if locator is not None and locator not in out[LOCATOR_PIDS[pid]]:
                out[LOCATOR_PIDS[pid]].append(locator)
        elif pid == PID_USER_DATA and len(value) >= 4:
            (n,) = struct.unpack_from(order + "I", value, 0)
            out["user_data"] = value[4:4 + n].decode("utf-8", "replace")
    return out


def spdp_locators(frames) -> dict[str, dict]:
    """Return {GUID prefix (hex): what it advertises} from captured frames (rtps_capture's)."""
    out: dict[str, dict] = {}
    for _outgoing, _wire, payload in _datagrams(frames):
        if payload[:4] != b"RTPS" or len(payload) < 20:
            continue
        prefix = payload[8:20].hex()
        for kind, flags, body in _submessages(payload):
            if kind == DATA and len(body) >= 12 and body[8:12] == SPDP_WRITER:
                participant = _participant(body, flags)
                if participant is not None:
                    out[prefix] = participant
    return out


def sent_flows(frames, outgoing_only: bool = True) -> Counter:
    """Count frames per (protocol, source, destination, source port, destination port).

    IPv6 frames count by next header (0: hop-by-hop, as MLD reports; 58: ICMPv6), others
    (ARP) by their EtherType. ``outgoing_only=False``: every frame, either way.
    """
    flows: Counter = Counter()
    for outgoing, frame in frames:
        if outgoing_only and not outgoing:
            continue
        if len(frame) >= 54 and frame[12:14] == b"\x86\xdd":  # the kernel's ND, MLD
            source, destination = (socket.inet_ntop(socket.AF_INET6, frame[i:i + 16])
                                   for i in (22, 38))
            flows[(f"ipv6 next header {frame[20]}", source, destination, 0, 0)] += 1
            continue
        if len(frame) < 34 or frame[12:14] != b"\x08\x00":
            flows[(f"ethertype 0x{frame[12:14].hex()}", "", "", 0, 0)] += 1
            continue
        ip = frame[14:]
        header = (ip[0] & 0x0F) * 4
        protocol = IP_PROTOCOLS.get(ip[9], str(ip[9]))
        first_fragment = struct.unpack_from("!H", ip, 6)[0] & 0x1FFF == 0
        ports = struct.unpack_from("!HH", ip, header) \
            if ip[9] in (6, 17) and first_fragment else (0, 0)
        flows[(protocol, socket.inet_ntoa(ip[12:16]), socket.inet_ntoa(ip[16:20]), *ports)] += 1
    return flows


def is_loopback(address: str) -> bool:
    return address.startswith("127.") or address == "::1"
