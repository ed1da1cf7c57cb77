"""ROS 2 visualization_msgs (RViz and Foxglove draw these).

Wire-identical to rmw_cyclonedds_cpp: see the package's docstring (final structs, plain CDR).
No ``from __future__ import annotations``: cyclonedds reads the live annotations.
"""
from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import float32, int32, sequence, uint8

from ._idl import dds_name, default_field
from .std import Duration, Header, ColorRGBA
from .geometry import Vector3, Point, Pose
from .sensor import CompressedImage


@final
@dataclass
class UVCoordinate(IdlStruct, typename=dds_name("visualization_msgs/msg/UVCoordinate")):
    u: float32 = 0.0
    v: float32 = 0.0


@final
@dataclass
class MeshFile(IdlStruct, typename=dds_name("visualization_msgs/msg/MeshFile")):
    filename: str = ""
    data: sequence[uint8] = default_field(list)


@final
@dataclass
class Marker(IdlStruct, typename=dds_name("visualization_msgs/msg/Marker")):
    # Jazzy's Marker.msg, field by field (texture, uv_coordinates and mesh_file are Iron's).
    header: Header = default_field(Header)
    ns: str = ""
    id: int32 = 0
    type: int32 = 0
    action: int32 = 0
    pose: Pose = default_field(Pose)
    scale: Vector3 = default_field(Vector3)
    color: ColorRGBA = default_field(ColorRGBA)
    lifetime: Duration = default_field(Duration)
    frame_locked: bool = False
    points: sequence[Point] = default_field(list)
    colors: sequence[ColorRGBA] = default_field(list)
    texture_resource: str = ""
    texture: CompressedImage = default_field(CompressedImage)
    uv_coordinates: sequence[UVCoordinate] = default_field(list)
    text: str = ""
    mesh_resource: str = ""
    mesh_file: MeshFile = default_field(MeshFile)
    mesh_use_embedded_materials: bool = False

    ARROW = 0
    CUBE = 1
    SPHERE = 2
    CYLINDER = 3
    LINE_STRIP = 4
    LINE_LIST = 5
    CUBE_LIST = 6
    SPHERE_LIST = 7
    POINTS = 8
    TEXT_VIEW_FACING = 9
    MESH_RESOURCE = 10
    TRIANGLE_LIST = 11
    ARROW_STRIP = 12
    ADD = 0
    MODIFY = 0
    DELETE = 2
    DELETEALL = 3


@final
@dataclass
class MarkerArray(IdlStruct, typename=dds_name("visualization_msgs/msg/MarkerArray")):
    markers: sequence[Marker] = default_field(list)
