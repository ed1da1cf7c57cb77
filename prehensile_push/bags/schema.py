r"""Message definitions and type hashes for MCAP schemas, generated from rosbags' typestore.

rosbag2 (``rosbag2_cpp/.../local_message_definition_source.cpp``, ``get_full_text``) stores a
``ros2msg`` schema as the root type's .msg text followed, depth first and in sorted order of
the dependency names, by ``"\n" + "=" * 80 + "\nMSG: pkg/Type\n" + <that type's text>`` for
each dependency not seen before.  We reproduce that layout; the per-type text is rosbags'
normalised rendering of the .msg (fully qualified field types, no comments), which every
ros2msg parser (rosbag2, mcap_ros2, Foxglove, rosbags) reads the same way.
"""
from __future__ import annotations

from functools import lru_cache

from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.base import Nodetype
from rosbags.typesys.msg import denormalize_msgtype

SEPARATOR = "=" * 80


@lru_cache(maxsize=1)
def typestore():
    """Return the ROS 2 Jazzy type store: shared, built once."""
    return get_typestore(Stores.ROS2_JAZZY)


def _check(type_name: str) -> None:
    if type_name not in typestore().fielddefs:
        raise KeyError(f"unknown message type {type_name!r} (expected e.g. 'std_msgs/msg/String'"
                       " and a type known to rosbags' ROS2_JAZZY typestore)")


def _own_text(type_name: str) -> str:
    text, _ = typestore().gendefhash(type_name, {}, 2)
    return text


def _dependencies(type_name: str) -> list[str]:
    """Names (``pkg/msg/Type``) of the message types used by the fields of ``type_name``."""
    deps: set[str] = set()
    for _name, desc in typestore().fielddefs[type_name][1]:
        if desc[0] == Nodetype.NAME:
            deps.add(desc[1])
        elif desc[0] in (Nodetype.ARRAY, Nodetype.SEQUENCE) and desc[1][0][0] == Nodetype.NAME:
            deps.add(desc[1][0][1])
    # rosbag2 keeps them in a std::set of 'pkg/Type' strings -> sort by that spelling.
    return sorted(deps, key=denormalize_msgtype)


@lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """Full ``ros2msg`` schema text for ``type_name`` ('pkg/msg/Type'), rosbag2 layout."""
    _check(type_name)
    seen: set[str] = set()

    def append(name: str) -> str:
        out = _own_text(name)
        for dep in _dependencies(name):
            if dep not in seen:
                seen.add(dep)
                out += f"\n{SEPARATOR}\nMSG: {denormalize_msgtype(dep)}\n" + append(dep)
        return out

    return append(type_name)


@lru_cache(maxsize=None)
def type_hash(type_name: str) -> str:
    """Return the type description hash, ``RIHS01_<sha256 hex>`` (REP 2011), of ``type_name``."""
    _check(type_name)
    return typestore().hash_rihs01(type_name)
