"""ROS 2 rmw_dds_common (graph discovery; `ros2 node list` reads these).

Wire-identical to rmw_cyclonedds_cpp: see the package's docstring (final structs, plain CDR).
No ``from __future__ import annotations``: cyclonedds reads the live annotations.
"""
from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import array, sequence, uint8

from ._idl import dds_name, default_field


@final
@dataclass
class Gid(IdlStruct, typename=dds_name("rmw_dds_common/msg/Gid")):
    # Jazzy's Gid is 16 bytes (the DDS GUID); it was 24 before Iron.
    data: array[uint8, 16] = default_field(lambda: [0] * 16)


@final
@dataclass
class NodeEntitiesInfo(IdlStruct, typename=dds_name("rmw_dds_common/msg/NodeEntitiesInfo")):
    node_namespace: str = ""
    node_name: str = ""
    reader_gid_seq: sequence[Gid] = default_field(list)
    writer_gid_seq: sequence[Gid] = default_field(list)


@final
@dataclass
class ParticipantEntitiesInfo(
    IdlStruct, typename=dds_name("rmw_dds_common/msg/ParticipantEntitiesInfo")
):
    gid: Gid = default_field(Gid)
    node_entities_info_seq: sequence[NodeEntitiesInfo] = default_field(list)
