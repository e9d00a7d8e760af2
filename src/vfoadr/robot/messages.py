# mypy: disable-error-code="type-arg,assignment,valid-type"
# (cyclonedds' IDL annotations, sequence[T] and array[T, N], are run-time type markers)
"""ROS 2 message types as IDL structs for Cyclone DDS, and ROS 2's names and QoS.

The types are the ROS 2 interfaces vfoadr speaks (``builtin_interfaces/Time``,
``std_msgs/Header``, ``geometry_msgs/PoseStamped``, ``nav_msgs/Odometry``,
``geometry_msgs/WrenchStamped`` and a few more), declared as Cyclone DDS IDL structs under the
DDS type names ROS 2 uses (``pkg::msg::dds_::Name_``), so their XCDR1 encoding is the one a
ROS 2 node (rmw_cyclonedds or rmw_fastrtps) sends and expects. Importing this module needs the
``cyclonedds`` package (``pip install 'vfoadr[robot]'``); :mod:`vfoadr.robot.dds` imports it
lazily.
"""

# no "from __future__ import annotations": cyclonedds resolves the field types at run time

from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, bounded_str, float64, int32, sequence, uint8, uint32

__all__ = [
    "Clock",
    "Float64MultiArray",
    "Gid",
    "Header",
    "MultiArrayDimension",
    "MultiArrayLayout",
    "NodeEntitiesInfo",
    "Odometry",
    "ParticipantEntitiesInfo",
    "Path",
    "Point",
    "Pose",
    "PoseStamped",
    "PoseWithCovariance",
    "Quaternion",
    "String",
    "Time",
    "Twist",
    "TwistWithCovariance",
    "Vector3",
    "Wrench",
    "WrenchStamped",
]


def _zeros36() -> list[float]:
    return [0.0] * 36


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    """builtin_interfaces/Time.

    Attributes
    ----------
    sec : int
        Whole seconds (``int32``), since the Unix epoch or since the start of simulated time.
    nanosec : int
        Nanoseconds added to ``sec`` (``uint32``), in ``[0, 10**9)`` by ROS 2's convention.
    """

    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    """std_msgs/Header.

    Attributes
    ----------
    stamp : Time
        When the data were acquired (simulated time on ``/clock`` when the node uses it).
    frame_id : str
        Name of the coordinate frame the data are expressed in (empty by default).
    """

    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    """std_msgs/String.

    Attributes
    ----------
    data : str
        The text carried (empty by default).
    """

    data: str = ""


@dataclass
class MultiArrayDimension(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayDimension_"):
    """std_msgs/MultiArrayDimension.

    Attributes
    ----------
    label : str
        Name of the dimension.
    size : int
        Number of elements along this dimension (``uint32``).
    stride : int
        Number of elements spanned by one step of this dimension and all those after it
        (``uint32``), as std_msgs/MultiArrayLayout defines it.
    """

    label: str = ""
    size: uint32 = 0
    stride: uint32 = 0


@dataclass
class MultiArrayLayout(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayLayout_"):
    """std_msgs/MultiArrayLayout.

    Attributes
    ----------
    dim : list of MultiArrayDimension
        The dimensions, outermost first (empty by default: a flat array).
    data_offset : int
        Number of padding elements at the front of ``data`` (``uint32``, 0 by default).
    """

    dim: sequence[MultiArrayDimension] = field(default_factory=list)
    data_offset: uint32 = 0


@dataclass
class Float64MultiArray(IdlStruct, typename="std_msgs::msg::dds_::Float64MultiArray_"):
    """std_msgs/Float64MultiArray.

    Attributes
    ----------
    layout : MultiArrayLayout
        How ``data`` is laid out (default: one flat dimension, no offset).
    data : list of float
        The values (``float64``), in the order ``layout`` describes.
    """

    layout: MultiArrayLayout = field(default_factory=MultiArrayLayout)
    data: sequence[float64] = field(default_factory=list)


@dataclass
class Clock(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    """rosgraph_msgs/Clock.

    Attributes
    ----------
    clock : Time
        The current simulated time, as published on ``/clock``.
    """

    clock: Time = field(default_factory=Time)


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    """geometry_msgs/Point.

    Attributes
    ----------
    x, y, z : float
        Coordinates of the point in the header's frame, in m (0 by default).
    """

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    """geometry_msgs/Vector3.

    Attributes
    ----------
    x, y, z : float
        Components of the vector; the unit is the one of the quantity carried (m/s, rad/s, N,
        N m, ...). 0 by default.
    """

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    """geometry_msgs/Quaternion (ROS default: the identity).

    Attributes
    ----------
    x, y, z : float
        Vector part of the unit quaternion (0 by default).
    w : float
        Scalar part of the unit quaternion (1 by default, so the default is the identity).
    """

    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    """geometry_msgs/Pose.

    Attributes
    ----------
    position : Point
        Position of the body frame's origin, in m.
    orientation : Quaternion
        Attitude of the body frame, as a unit quaternion (identity by default).
    """

    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    """geometry_msgs/PoseStamped.

    Attributes
    ----------
    header : Header
        Time stamp and the frame the pose is expressed in.
    pose : Pose
        The pose.
    """

    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@dataclass
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    """geometry_msgs/PoseWithCovariance.

    Attributes
    ----------
    pose : Pose
        The pose.
    covariance : list of float
        Row-major 6x6 covariance of (x, y, z, rotation about x, y, z), 36 values (all 0 by
        default: unknown).
    """

    pose: Pose = field(default_factory=Pose)
    covariance: array[float64, 36] = field(default_factory=_zeros36)


@dataclass
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    """geometry_msgs/Twist.

    Attributes
    ----------
    linear : Vector3
        Linear velocity, in m/s.
    angular : Vector3
        Angular velocity, in rad/s.
    """

    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class TwistWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::TwistWithCovariance_"):
    """geometry_msgs/TwistWithCovariance.

    Attributes
    ----------
    twist : Twist
        The velocity.
    covariance : list of float
        Row-major 6x6 covariance of (linear x, y, z, angular x, y, z), 36 values (all 0 by
        default: unknown).
    """

    twist: Twist = field(default_factory=Twist)
    covariance: array[float64, 36] = field(default_factory=_zeros36)


@dataclass
class Odometry(IdlStruct, typename="nav_msgs::msg::dds_::Odometry_"):
    """nav_msgs/Odometry (pose in header.frame_id, twist in child_frame_id).

    Attributes
    ----------
    header : Header
        Time stamp and the frame the pose is expressed in.
    child_frame_id : str
        The frame the twist is expressed in (the body frame).
    pose : PoseWithCovariance
        Position and attitude of the body in ``header.frame_id``.
    twist : TwistWithCovariance
        Linear (m/s) and angular (rad/s) velocity in ``child_frame_id``.
    """

    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@dataclass
class Path(IdlStruct, typename="nav_msgs::msg::dds_::Path_"):
    """nav_msgs/Path.

    Attributes
    ----------
    header : Header
        Time stamp and the frame the poses are expressed in.
    poses : list of PoseStamped
        The poses of the path, in order along it.
    """

    header: Header = field(default_factory=Header)
    poses: sequence[PoseStamped] = field(default_factory=list)


@dataclass
class Wrench(IdlStruct, typename="geometry_msgs::msg::dds_::Wrench_"):
    """geometry_msgs/Wrench.

    Attributes
    ----------
    force : Vector3
        Force, in N.
    torque : Vector3
        Torque, in N m.
    """

    force: Vector3 = field(default_factory=Vector3)
    torque: Vector3 = field(default_factory=Vector3)


@dataclass
class WrenchStamped(IdlStruct, typename="geometry_msgs::msg::dds_::WrenchStamped_"):
    """geometry_msgs/WrenchStamped.

    Attributes
    ----------
    header : Header
        Time stamp and the frame the wrench is expressed in.
    wrench : Wrench
        The force and torque.
    """

    header: Header = field(default_factory=Header)
    wrench: Wrench = field(default_factory=Wrench)


# ROS 2's graph discovery (rmw_dds_common/msg, ros2/rmw_dds_common 0cf1ce4): what every rmw
# publishes on ``ros_discovery_info`` so that ``ros2 node list`` sees its nodes


@dataclass
class Gid(IdlStruct, typename="rmw_dds_common::msg::dds_::Gid_"):
    """rmw_dds_common/Gid: ``char[16] data`` (an entity's DDS GUID; ROS 2 Iron and later).

    Attributes
    ----------
    data : list of int
        The 16 bytes of the GUID (``uint8``; all 0 by default).
    """

    data: array[uint8, 16] = field(default_factory=lambda: [0] * 16)


@dataclass
class NodeEntitiesInfo(IdlStruct, typename="rmw_dds_common::msg::dds_::NodeEntitiesInfo_"):
    """rmw_dds_common/NodeEntitiesInfo.

    Attributes
    ----------
    node_namespace : str
        The node's namespace (at most 256 characters), e.g. ``"/"``.
    node_name : str
        The node's name (at most 256 characters).
    reader_gid_seq : list of Gid
        The GUIDs of the node's data readers (subscriptions).
    writer_gid_seq : list of Gid
        The GUIDs of the node's data writers (publishers).
    """

    node_namespace: bounded_str[256] = ""
    node_name: bounded_str[256] = ""
    reader_gid_seq: sequence[Gid] = field(default_factory=list)
    writer_gid_seq: sequence[Gid] = field(default_factory=list)


@dataclass
class ParticipantEntitiesInfo(
    IdlStruct, typename="rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"
):
    """rmw_dds_common/ParticipantEntitiesInfo.

    Attributes
    ----------
    gid : Gid
        The GUID of the DDS participant.
    node_entities_info_seq : list of NodeEntitiesInfo
        The ROS 2 nodes the participant hosts, with their readers and writers.
    """

    gid: Gid = field(default_factory=Gid)
    node_entities_info_seq: sequence[NodeEntitiesInfo] = field(default_factory=list)
