"""Exposure with the default settings (issue 15 item 4): what is bound, advertised and sent.

The parsers on their own (no root): a process's bound UDP sockets from /proc, and the locators
of an SPDP participant announcement. Then, as root (marker ``two_hosts``: `make
test-two-hosts`), ``prehensile-push exposure``'s measurement: two of the system's processes in
a namespace that has a non-loopback interface with a default route, so leaving loopback is
possible and observable.
"""
import os
import socket
import struct

import pytest

from prehensile_push.launching import netns
from prehensile_push.launching.exposure_wire import (LOCATOR_PIDS, bound_udp_sockets,
                                                     is_loopback, sent_flows, spdp_locators)


def test_bound_udp_sockets_lists_this_processs_sockets():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as a, \
            socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as b:
        a.bind(("127.0.0.1", 0))
        b.bind(("0.0.0.0", 0))
        found = bound_udp_sockets(os.getpid())
        assert ("127.0.0.1", a.getsockname()[1]) in found
        assert ("0.0.0.0", b.getsockname()[1]) in found


def _locator(port: int, address: str) -> bytes:
    return struct.pack("<iI", 1, port) + bytes(12) + socket.inet_aton(address)


def _frame(payload: bytes, source: str, destination: str) -> bytes:
    udp = struct.pack("!HHHH", 7410, 7412, 8 + len(payload), 0) + payload
    ip = struct.pack("!BBHHHBBH4s4s", 0x45, 0, 20 + len(udp), 1, 0, 64, 17, 0,
                     socket.inet_aton(source), socket.inet_aton(destination))
    return bytes(12) + b"\x08\x00" + ip + udp


def test_spdp_locators_decodes_a_participant_announcement():
    prefix = bytes(range(12))
    user = b"enclave=/;\x00"
    params = b"".join([
        struct.pack("<HH", 0x0032, 24) + _locator(7410, "127.0.0.1"),
        struct.pack("<HH", 0x0031, 24) + _locator(7411, "127.0.0.1"),
        struct.pack("<HH", 0x002C, 4 + 12) + struct.pack("<I", len(user)) + user + b"\x00",
        struct.pack("<HH", 0x0001, 0)])
    body = (struct.pack("<HH", 0, 16) + bytes.fromhex("000100c7") + bytes.fromhex("000100c2")
            + struct.pack("<iI", 0, 1) + b"\x00\x03\x00\x00" + params)
    message = (b"RTPS" + bytes([2, 3, 1, 16]) + prefix
               + struct.pack("<BBH", 0x15, 0x05, len(body)) + body)
    frame = _frame(message, "127.0.0.1", "127.0.0.1")
    (participant,) = spdp_locators([(True, frame)]).values()
    assert participant["metatraffic_unicast"] == [
        {"kind": "udpv4", "address": "127.0.0.1", "port": 7410}]
    assert participant["default_unicast"] == [
        {"kind": "udpv4", "address": "127.0.0.1", "port": 7411}]
    assert participant["metatraffic_multicast"] == [] and participant["user_data"].startswith(
        "enclave=/;")
    assert sent_flows([(True, frame), (False, frame)]) == {
        ("udp", "127.0.0.1", "127.0.0.1", 7410, 7412): 1}


@pytest.mark.two_hosts
@pytest.mark.slow
def test_default_settings_keep_the_system_on_loopback():
    reason = netns.unavailable()
    if reason:
        pytest.skip(reason)
    from prehensile_push.launching.exposure import measure, summary
    report = measure(quiet_s=4.0, asked_s=8.0)
    print(summary(report))
    assert all(p["running"] for p in report["processes"].values()), report["processes"]
    # advertised in SPDP: loopback unicast locators only, no multicast locator
    assert len(report["advertised"]) >= 2, report["advertised"]
    for part in report["advertised"].values():
        locators = [loc for key in LOCATOR_PIDS.values() for loc in part[key]]
        assert locators and all(is_loopback(loc["address"]) for loc in locators), part
        assert not part["metatraffic_multicast"] and not part["default_multicast"], part
    # sent while nothing else is on the network: no UDP out of the non-loopback interface
    assert report["quiet"]["udp_frames_out"] == 0, report["quiet"]
    assert report["multicast_groups"] == {}, report["multicast_groups"]
    # bound: what the report says is what the kernel says (every socket has an address)
    sockets = [s for p in report["processes"].values() for s in p["udp_sockets"]]
    assert sockets and all(s["address"] in ("127.0.0.1", "0.0.0.0") for s in sockets), sockets
    # a socket on 127.0.0.1 takes nothing from the network; one on 0.0.0.0 does
    for s in sockets:
        state = report["inbound"][s["port"]]
        if s["address"] == "127.0.0.1" and not any(
                o["port"] == s["port"] and o["address"] == "0.0.0.0" for o in sockets):
            assert state.startswith("closed"), (s, state)
        elif s["address"] == "0.0.0.0":
            assert state.startswith("open"), (s, state)
    # a participant on the network asks (unicast SPDP to the host's discovery ports): it
    # reaches the host's 0.0.0.0 sockets, and Cyclone, on loopback only, answers nothing
    asked = report["asked"]
    assert asked["udp_frames_in"] > 0, asked
    assert asked["udp_frames_out"] == 0 and asked["clock_samples_received"] == 0, asked
