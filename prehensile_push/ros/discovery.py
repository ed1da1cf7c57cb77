"""DDS discovery settings from ROS 2's environment, as rmw_cyclonedds_cpp (Jazzy) applies them.

ROS 2 Jazzy reads ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (rcl ``discovery_options.c``) and
``ROS_STATIC_PEERS`` (``;``-separated); rmw_cyclonedds_cpp (``rmw_node.cpp``,
``check_create_domain``) turns them into a Cyclone configuration fragment placed before the user's
``CYCLONEDDS_URI``. We build the same fragment, so a real Jazzy node with the same settings and
ours find each other:

=============== ===================================================================================
SUBNET          Cyclone's defaults (multicast discovery on the chosen interface) + static peers
LOCALHOST       no multicast; unicast discovery to a ``localhost`` peer (+ static peers);
                ParticipantIndex auto, at most 32 per host
OFF             no multicast, no peers, a per-process domain tag: nobody finds us
SYSTEM_DEFAULT  Cyclone's defaults untouched; static peers ignored
=============== ===================================================================================

Ours differs in one deliberate way: **unset means LOCALHOST, not ROS's SUBNET** (a simulator
should not announce itself to the lab network unasked). With LOCALHOST we also bind Cyclone to
the loopback interface, so the traffic stays on ``lo`` (rmw only stops multicast; its data may
leave by the default interface), unless static peers are given (they are other hosts); measured
to interoperate with real rmw_cyclonedds_cpp on LOCALHOST (test/jazzy).
``PREHENSILE_PUSH_DDS_NETWORK=1`` is the deprecated spelling of SUBNET.
"""
import logging
import os

RANGE_ENV = "ROS_AUTOMATIC_DISCOVERY_RANGE"
PEERS_ENV = "ROS_STATIC_PEERS"
LEGACY_NETWORK_ENV = "PREHENSILE_PUSH_DDS_NETWORK"
RANGES = ("SUBNET", "LOCALHOST", "OFF", "SYSTEM_DEFAULT")
#: rmw_cyclonedds_cpp's MaxAutoParticipantIndex: processes one host can hold on unicast discovery.
MAX_AUTO_PARTICIPANT_INDEX = 32
#: rmw's RMW_DISCOVERY_OPTIONS_STATIC_PEERS_MAX_LENGTH minus the terminator.
MAX_PEER_LENGTH = 255

_log = logging.getLogger("prehensile_push.discovery")


def discovery_range_in_use(environ=None) -> str:
    """Return the discovery range in use: the variable, its legacy aliases, else LOCALHOST."""
    env = os.environ if environ is None else environ
    value = env.get(RANGE_ENV, "")
    if value == "":
        if env.get(LEGACY_NETWORK_ENV) == "1":
            _log.warning("%s=1 is deprecated: use %s=SUBNET", LEGACY_NETWORK_ENV, RANGE_ENV)
            return "SUBNET"
        if env.get("ROS_LOCALHOST_ONLY") == "1":  # deprecated in Jazzy, still honoured by rcl
            return "LOCALHOST"
        return "LOCALHOST"
    if value not in RANGES:
        # rcl: "Invalid value '%s' specified for '%s', assuming localhost only"
        _log.warning("invalid value %r for %s, assuming localhost only", value, RANGE_ENV)
        return "LOCALHOST"
    return value


def static_peers(environ=None) -> list[str]:
    """Split ROS_STATIC_PEERS at ';' (empty entries dropped, over-long ones skipped, as rcl)."""
    env = os.environ if environ is None else environ
    peers = []
    for peer in env.get(PEERS_ENV, "").split(";"):
        peer = peer.strip()
        if not peer:
            continue
        if len(peer) > MAX_PEER_LENGTH:
            _log.warning("static peer %s is too long (maximum of %d); skipping", peer,
                         MAX_PEER_LENGTH)
            continue
        peers.append(peer)
    return peers


def cyclone_fragment(range_: str, peers: list[str], pid: int | None = None,
                     loopback_only: bool = True) -> str:
    """Build the fragment rmw_cyclonedds_cpp would generate (plus our loopback pin)."""
    if range_ not in RANGES:
        raise ValueError(f"discovery range must be one of {', '.join(RANGES)}, not {range_!r}")
    localhost = range_ == "LOCALHOST"
    add_peers = range_ in ("SUBNET", "LOCALHOST")
    no_multicast = range_ in ("LOCALHOST", "OFF")
    if range_ in ("OFF", "SYSTEM_DEFAULT") and peers:
        _log.warning("%d static peers were specified, but discovery is %s, so they are ignored",
                     len(peers), range_)
    if not (localhost or (add_peers and peers) or no_multicast):
        return ""
    general = ""
    # static peers on other hosts (ROS 2's recipe: LOCALHOST + ROS_STATIC_PEERS, unicast only)
    # cannot be reached from loopback; peers on this host still can (and real rmw_cyclonedds
    # pairs with us there only through lo: test/jazzy/test_discovery.py)
    remote = add_peers and any(not _is_loopback(p) for p in peers)
    if localhost and loopback_only and not remote:
        general += '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
    if no_multicast:
        general += "<AllowMulticast>false</AllowMulticast>"
    xml = "<CycloneDDS><Domain>" + (f"<General>{general}</General>" if general else "")
    if range_ == "OFF":
        xml += ("<Discovery><ParticipantIndex>none</ParticipantIndex>"
                f"<Tag>ros_discovery_off_{os.getpid() if pid is None else pid}</Tag>")
    else:
        xml += ("<Discovery><ParticipantIndex>auto</ParticipantIndex>"
                f"<MaxAutoParticipantIndex>{MAX_AUTO_PARTICIPANT_INDEX}</MaxAutoParticipantIndex>")
    listed = (["localhost"] if localhost else []) + (peers if add_peers else [])
    if listed:
        xml += "<Peers>" + "".join(f'<Peer address="{p}"/>' for p in listed) + "</Peers>"
    return xml + "</Discovery></Domain></CycloneDDS>"


def cyclone_uri(environ=None) -> str:
    """Return the configuration for this process: our fragment, then the user's own."""
    env = os.environ if environ is None else environ
    loopback = env.get("PREHENSILE_PUSH_DDS_LOOPBACK", "1") != "0"
    fragment = cyclone_fragment(discovery_range_in_use(env), static_peers(env),
                                loopback_only=loopback)
    user = env.get("CYCLONEDDS_URI", "")
    return ",".join(part for part in (fragment, user) if part)


def _is_loopback(peer: str) -> bool:
    host = peer.strip().strip("[]").lower()
    return host in ("localhost", "::1") or host.startswith("127.")


def interface_fragment(interface: str) -> str:
    """Return a ``CYCLONEDDS_URI`` fragment that puts Cyclone on one network interface.

    On a host with several interfaces Cyclone picks one by itself; two hosts must each use the
    interface of the link between them (``prehensile-push launch --netns``: each veth end).
    """
    return (f'<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="{interface}"/>'
            "</Interfaces></General></Domain></CycloneDDS>")


def crossing_problem(environ=None) -> str | None:
    """Return why these settings cannot reach another host, or None when they can."""
    env = os.environ if environ is None else environ
    range_, peers = discovery_range_in_use(env), static_peers(env)
    if range_ in ("SUBNET", "SYSTEM_DEFAULT") or (range_ == "LOCALHOST" and peers):
        return None
    return (f"{RANGE_ENV}={range_} without {PEERS_ENV} keeps discovery on this host: set "
            f"{RANGE_ENV}=SUBNET (multicast) or {PEERS_ENV}=<the other host's address> (unicast)")
