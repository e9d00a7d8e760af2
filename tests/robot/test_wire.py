"""What goes on the wire: XCDR1 bytes decoded by a decoder written here, ROS 2 names and QoS."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest

pytest.importorskip("cyclonedds")

from vfoadr.errors import ParameterError
from vfoadr.robot import messages as m
from vfoadr.robot.dds import (
    DdsSettings,
    dds_topic_name,
    odometry_message,
    ros_topic_name,
    sample_from_message,
    wrench_message,
)
from vfoadr.robot.node import Command, Sample
from vfoadr.simulation.ros_frames import Frames


class Cdr:
    """A tiny XCDR1 little-endian reader (the encoding ROS 2 puts on the wire)."""

    def __init__(self, data: bytes) -> None:
        # encapsulation header: 0x0001 = CDR_LE, then two option bytes
        assert data[:2] == b"\x00\x01", data[:4].hex()
        self.b = data[4:]
        self.o = 0

    def _take(self, fmt: str, size: int):
        self.o += (-self.o) % size  # align to the primitive's size, from after the header
        (v,) = struct.unpack_from("<" + fmt, self.b, self.o)
        self.o += size
        return v

    def i32(self):
        return self._take("i", 4)

    def u32(self):
        return self._take("I", 4)

    def f64(self):
        return self._take("d", 8)

    def string(self):
        n = self.u32()  # length including the terminating NUL
        s = self.b[self.o : self.o + n - 1].decode()
        assert self.b[self.o + n - 1] == 0
        self.o += n
        return s

    def header(self):
        return (self.i32(), self.u32(), self.string())

    def vec(self, k=3):
        return [self.f64() for _ in range(k)]

    def done(self):
        # nothing left but the padding to 4 bytes a writer may add
        assert len(self.b) - self.o < 4


def test_wrench_stamped_bytes_decode_to_the_command():
    fr = Frames("enu", "map", "base_link")
    tau = np.array([1.5, -2.25, 3.0, 0.125, -4.5, 6.75])
    cmd = Command(12_345_678_901, tau, "ok", 12.3)
    data = wrench_message(m, cmd, fr).serialize(use_version_2=False)
    r = Cdr(data)
    assert r.header() == (12, 345_678_901, "base_link")
    force, torque = r.vec(), r.vec()
    r.done()
    # FRD → FLU: y and z components negated
    assert force == [1.5, 2.25, -3.0] and torque == [0.125, 4.5, -6.75]


def test_odometry_bytes_decode_to_the_pose_and_back():
    fr = Frames("enu", "odom", "base_link")
    eta = np.array([1.0, 2.0, 3.0, 0.1, -0.2, 0.7])
    nu = np.array([0.5, 0.1, -0.2, 0.01, 0.02, -0.03])
    msg = odometry_message(m, Sample(7_000_000_123, eta, nu), fr)
    r = Cdr(msg.serialize(use_version_2=False))
    assert r.header() == (7, 123, "odom")
    assert r.string() == "base_link"
    pos, quat = r.vec(), r.vec(4)
    cov = r.vec(36)
    lin, ang = r.vec(), r.vec()
    cov2 = r.vec(36)
    r.done()
    assert pos == [2.0, 1.0, -3.0] and cov == [0.0] * 36 == cov2
    assert math.isclose(sum(q * q for q in quat), 1.0)
    assert np.allclose(lin, [0.5, -0.1, 0.2]) and np.allclose(ang, [0.01, -0.02, 0.03])
    # what the node makes of those bytes is the sample it came from
    back = sample_from_message(m.Odometry.deserialize(msg.serialize()), fr)
    assert back.stamp_ns == 7_000_000_123
    assert np.allclose(back.eta, eta, atol=1e-12) and np.allclose(back.nu, nu)


def test_a_zero_quaternion_reads_as_non_finite():
    msg = m.PoseStamped(
        m.Header(m.Time(1, 0), "map"), m.Pose(m.Point(1, 2, 3), m.Quaternion(0, 0, 0, 0))
    )
    s = sample_from_message(msg, Frames())
    assert np.isnan(s.eta).all() and s.nu is None


def test_ros2_type_and_topic_names():
    assert m.WrenchStamped.__idl_typename__ == "geometry_msgs::msg::dds_::WrenchStamped_"
    assert m.Odometry.__idl_typename__ == "nav_msgs::msg::dds_::Odometry_"
    assert m.PoseStamped.__idl_typename__ == "geometry_msgs::msg::dds_::PoseStamped_"
    assert m.Time.__idl_typename__ == "builtin_interfaces::msg::dds_::Time_"
    assert dds_topic_name("/vfoadr/odom") == "rt/vfoadr/odom"
    assert dds_topic_name("cmd_wrench") == "rt/cmd_wrench"
    assert ros_topic_name("a/b_2/c") == "/a/b_2/c"
    # rcl expands '~' and the {ns} substitution (tests/robot/test_names.py has the rules)
    assert ros_topic_name("~/x") == "/vfoadr/x"
    assert ros_topic_name("{ns}/x", namespace="/auv1") == "/auv1/x"
    for bad in ("", "/", "a//b", "a/", "1abc", "a/2b", "a b", "~xy", "{xy}/x", "a-b"):
        with pytest.raises(ParameterError, match="topic"):
            ros_topic_name(bad, "pose_topic_name")


def test_settings_validate_and_follow_ros_domain_id(monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", "42")
    assert DdsSettings().domain == 42
    assert DdsSettings(domain_id=7).domain == 7
    monkeypatch.setenv("ROS_DOMAIN_ID", "x")
    with pytest.raises(ParameterError, match="ROS_DOMAIN_ID"):
        DdsSettings()
    monkeypatch.delenv("ROS_DOMAIN_ID")
    with pytest.raises(ParameterError, match="domain"):
        DdsSettings(domain_id=300)
    with pytest.raises(ParameterError, match="wrench_topic"):
        DdsSettings(wrench_topic="/a//b")
    with pytest.raises(ParameterError, match="input"):
        DdsSettings(input="imu")


def test_writers_send_xcdr1_with_ros2_default_qos():
    from cyclonedds.qos import Policy

    from vfoadr.robot.dds import _Bus

    bus = _Bus(DdsSettings(domain_id=231))
    w = bus.writer("/vfoadr/test_qos", m.WrenchStamped)
    q = w.get_qos()
    assert w._use_version_2 is False  # what DataWriter.write serialises with
    assert isinstance(q[Policy.Reliability], Policy.Reliability.Reliable)
    assert q[Policy.History] == Policy.History.KeepLast(10)
    assert q[Policy.Durability] == Policy.Durability.Volatile
    bus.close()
