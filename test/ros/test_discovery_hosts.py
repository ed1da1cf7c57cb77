"""Discovery settings for two hosts: what may leave the host, and the NIC fragment."""
from prehensile_push.ros.discovery import (
    crossing_problem, cyclone_fragment, cyclone_uri, interface_fragment,
)


def test_localhost_stays_on_loopback_without_peers_only():
    assert 'address="127.0.0.1"' in cyclone_fragment("LOCALHOST", [])
    with_peer = cyclone_fragment("LOCALHOST", ["198.18.0.2"])
    # the peer is another host: no loopback pin, still no multicast, both peers listed
    assert "127.0.0.1" not in with_peer and "<AllowMulticast>false" in with_peer
    assert '<Peer address="localhost"/><Peer address="198.18.0.2"/>' in with_peer


def test_what_can_cross_to_another_host():
    assert crossing_problem({}) is not None  # unset = LOCALHOST
    assert crossing_problem({"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF",
                             "ROS_STATIC_PEERS": "10.0.0.2"}) is not None
    assert crossing_problem({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}) is None
    assert crossing_problem({"ROS_STATIC_PEERS": "10.0.0.2"}) is None


def test_interface_fragment_comes_after_ours():
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "ROS_STATIC_PEERS": "10.0.0.2",
           "CYCLONEDDS_URI": interface_fragment("veth0")}
    ours, nic = cyclone_uri(env).split(",")
    assert '<Peer address="10.0.0.2"/>' in ours
    assert '<NetworkInterface name="veth0"/>' in nic
