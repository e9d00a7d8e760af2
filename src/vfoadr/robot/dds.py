"""The DDS transport, wire-compatible with ROS 2: names, QoS, loopback config and the two loops.

ROS 2 over DDS (rmw_cyclonedds, rmw_fastrtps) maps a topic ``/a/b`` to the DDS topic ``rt/a/b``
and a message type ``pkg/msg/Name`` to the DDS type ``pkg::msg::dds_::Name_``, encoded as XCDR1
(little-endian on these machines). The types are in :mod:`vfoadr.robot.messages`; QoS is ROS 2's
default profile (reliable, keep-last 10, volatile), which every ROS 2 subscriber accepts, with
the input optionally best-effort to match a sensor-data publisher.

The domain is configured for the loopback interface by default (:data:`LOOPBACK_XML`: interface
127.0.0.1, multicast off, unicast discovery of peer 127.0.0.1), so two processes on one machine
find each other and nothing leaves it; ``dds="system"``, or a ``CYCLONEDDS_URI`` in the
environment, leaves the configuration to Cyclone DDS and the user (a real vehicle network).

The controller node is a ROS 2 node to the ROS 2 tools (``ros2 node list``, ``ros2 node info``),
as rmw_cyclonedds makes one (ros2/rmw_cyclonedds 854b89d, ``rmw_node.cpp``; SPEC §13.2): its
participant carries the user data ``enclave=/;`` and publishes on the DDS topic
``ros_discovery_info`` (no ``rt`` prefix; reliable, keep-last 1, transient-local) one
``rmw_dds_common/msg/ParticipantEntitiesInfo``: the participant's GID and the node's name,
namespace and the GIDs of its readers and writers (each the entity's 16-byte DDS GUID).

Everything here imports ``cyclonedds`` lazily: without it, :func:`require_cyclonedds` raises
the actionable :class:`RobotError`.
"""

from __future__ import annotations

import os
import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError, VfoadrError
from ..simulation.ros_frames import Frames
from .node import Command, ControllerNode, Sample
from .sim_node import SimVehicle

__all__ = [
    "LOOPBACK_XML",
    "DdsSettings",
    "RobotError",
    "dds_topic_name",
    "require_cyclonedds",
    "ros_namespace",
    "ros_node_name",
    "ros_topic_name",
    "run_controller",
    "run_sim",
]

Array = NDArray[np.float64]

#: Cyclone DDS configuration of the loopback-only domain.
LOOPBACK_XML = (
    '<CycloneDDS><Domain id="any"><General><Interfaces>'
    '<NetworkInterface address="127.0.0.1"/></Interfaces>'
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>"
    '<Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
)

_TOKEN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class RobotError(VfoadrError):
    """The robot face cannot run (a missing package, no peer on the topics)."""


def require_cyclonedds() -> None:
    """Raise an actionable error when the ``cyclonedds`` package is missing."""
    try:
        import cyclonedds  # noqa: F401
    except ImportError:
        raise RobotError(
            "the ROS 2 / DDS nodes need the cyclonedds package: "
            "install with pip install 'vfoadr[robot]'"
        ) from None


def ros_topic_name(name: str, what: str = "topic") -> str:
    """A ROS 2 topic name, fully qualified (a relative name is taken in the root namespace).

    Parameters
    ----------
    name : str
        The topic name, absolute (``/a/b``) or relative (``a/b``).
    what : str
        The option's name, for the message (default ``"topic"``).

    Returns
    -------
    str
        The fully qualified name, ``/a/b``.

    Raises
    ------
    ParameterError
        For a name ROS 2 refuses: empty, a character other than letters, digits, ``_`` and
        ``/``, an empty token (``//``, a trailing ``/``), a token starting with a digit, or a
        substitution (``~``, ``{}``).
    """
    allowed = "letters, digits, '_' and '/' between tokens that do not start with a digit"
    if not isinstance(name, str) or not name or name == "/":
        raise ParameterError(what, f"must be a ROS 2 topic name ({allowed}), got {name!r}")
    body = name[1:] if name.startswith("/") else name
    for tok in body.split("/"):
        if not _TOKEN.match(tok):
            raise ParameterError(
                what, f"{name!r} is not a ROS 2 topic name: token {tok!r} (allowed: {allowed})"
            )
    return "/" + body


def ros_node_name(name: str) -> str:
    """A ROS 2 node name: letters, digits and ``_``, not starting with a digit (rcl's rule).

    Parameters
    ----------
    name : str
        The node name, without a namespace.

    Returns
    -------
    str
        ``name`` unchanged, once checked.

    Raises
    ------
    ParameterError
        For an empty name, another character, a leading digit or more than 255 characters.
    """
    if not isinstance(name, str) or not _TOKEN.match(name) or len(name) > 255:
        raise ParameterError(
            "name",
            f"must be a ROS 2 node name (letters, digits and '_', not starting with a digit, "
            f"at most 255 characters), got {name!r}",
        )
    return name


def ros_namespace(name: str) -> str:
    """A ROS 2 node namespace, absolute: ``/`` or ``/a/b`` (a relative one is taken from ``/``).

    Parameters
    ----------
    name : str
        The namespace: ``/``, or tokens separated by ``/`` with or without a leading ``/``.

    Returns
    -------
    str
        The absolute namespace: ``/`` or ``/a/b``.

    Raises
    ------
    ParameterError
        As :func:`ros_topic_name` for its tokens (no trailing ``/``), or beyond 255 characters.
    """
    if name == "/":
        return name
    ns = ros_topic_name(name, "namespace")
    if len(ns) > 255:
        raise ParameterError("namespace", f"must be at most 255 characters, got {len(ns)}")
    return ns


def dds_topic_name(name: str) -> str:
    """The DDS topic of a ROS 2 topic: ``rt`` + the fully qualified name (``rt/a/b``).

    Parameters
    ----------
    name : str
        A ROS 2 topic name, absolute or relative (checked by :func:`ros_topic_name`).

    Returns
    -------
    str
        The DDS topic name ROS 2's rmw layers use for it.

    Raises
    ------
    ParameterError
        For a name ROS 2 refuses.
    """
    return "rt" + ros_topic_name(name)


@dataclass(frozen=True)
class DdsSettings:
    """Topics, frames, QoS and domain of the nodes (both sides use the same settings).

    Parameters
    ----------
    pose_topic : str
        Measurements: ``nav_msgs/Odometry`` (``input="odometry"``) or
        ``geometry_msgs/PoseStamped`` (``input="pose"``).
    wrench_topic : str
        Commands, ``geometry_msgs/WrenchStamped`` (Γτ in the body frame).
    status_topic : str
        The node's state changes, ``std_msgs/String``.
    actuator_topic : str
        Actuator set-points, ``std_msgs/Float64MultiArray`` (only with an allocator).
    path_topic : str
        The reference path, ``nav_msgs/Path`` (the sim-node publishes it, transient-local).
    clock_topic : str
        Simulated time, ``rosgraph_msgs/Clock`` (the sim-node publishes it, for
        ``use_sim_time`` nodes).
    input : {"odometry", "pose"}
        The message type on ``pose_topic`` (default ``odometry``).
    frames : Frames
        The frame convention of the messages and the frame ids written into them (default:
        ENU world ``map``, FLU body ``base_link``).
    best_effort_input : bool
        Subscribe to measurements best-effort (matches a sensor-data publisher).
    domain_id : int or None
        DDS domain (0-232); default ``ROS_DOMAIN_ID`` or 0.
    dds : {"loopback", "system"}
        ``loopback``: :data:`LOOPBACK_XML` (unless ``CYCLONEDDS_URI`` is set); ``system``:
        Cyclone's own configuration (``CYCLONEDDS_URI``).
    node_name, namespace : str
        The controller node's ROS 2 name and namespace (``ros_discovery_info``).
    """

    pose_topic: str = "/vfoadr/odom"
    wrench_topic: str = "/vfoadr/wrench"
    status_topic: str = "/vfoadr/status"
    actuator_topic: str = "/vfoadr/actuators"
    path_topic: str = "/vfoadr/path"
    clock_topic: str = "/clock"
    input: str = "odometry"
    frames: Frames = field(default_factory=Frames)
    best_effort_input: bool = False
    domain_id: int | None = None
    dds: str = "loopback"
    node_name: str = "vfoadr"
    namespace: str = "/"

    def __post_init__(self) -> None:
        ros_node_name(self.node_name)
        object.__setattr__(self, "namespace", ros_namespace(self.namespace))
        for name in (
            "pose_topic",
            "wrench_topic",
            "status_topic",
            "actuator_topic",
            "path_topic",
            "clock_topic",
        ):
            object.__setattr__(self, name, ros_topic_name(getattr(self, name), name))
        if self.input not in ("odometry", "pose"):
            raise ParameterError("input", f"must be odometry or pose, got {self.input!r}")
        if self.dds not in ("loopback", "system"):
            raise ParameterError("dds", f"must be loopback or system, got {self.dds!r}")
        dom = self.domain_id
        if dom is None:
            env = os.environ.get("ROS_DOMAIN_ID", "").strip()
            if env and not env.isdigit():
                raise ParameterError("ROS_DOMAIN_ID", f"must be an integer 0-232, got {env!r}")
            dom = int(env) if env else 0
        if not (isinstance(dom, int) and 0 <= dom <= 232):
            raise ParameterError("domain", f"must be an integer 0-232, got {dom!r}")
        object.__setattr__(self, "domain_id", dom)

    @property
    def domain(self) -> int:
        """The domain id in use."""
        return int(self.domain_id or 0)

    def describe(self) -> str:
        """One line: domain, configuration, topics.

        Returns
        -------
        str
            The domain id, the DDS configuration in use (``CYCLONEDDS_URI``, ``loopback`` or
            ``system``), the measurement and command topics and the frames.
        """
        cfg = "CYCLONEDDS_URI" if self._uses_env() else self.dds
        return (
            f"DDS domain {self.domain} ({cfg}); {self.pose_topic} ({self.input}) -> "
            f"{self.wrench_topic}; frames {self.frames.convention} "
            f"({self.frames.world_frame}, {self.frames.body_frame})"
        )

    def _uses_env(self) -> bool:
        return self.dds == "system" or bool(os.environ.get("CYCLONEDDS_URI"))


_DOMAINS: dict[int, Any] = {}


class _Bus:
    """The participant, topics, readers and writers of one node."""

    def __init__(self, settings: DdsSettings) -> None:
        require_cyclonedds()
        from cyclonedds.core import ReadCondition, SampleState, WaitSet
        from cyclonedds.domain import Domain, DomainParticipant
        from cyclonedds.qos import Policy, Qos
        from cyclonedds.util import duration

        from . import messages as m

        self.m = m
        self.s = settings
        if not settings._uses_env() and settings.domain not in _DOMAINS:
            # one configured domain per id and process (both nodes may share a process)
            _DOMAINS[settings.domain] = Domain(settings.domain, LOOPBACK_XML)
        # the enclave in the participant's user data, as every rmw sets it
        self.dp = DomainParticipant(settings.domain, qos=Qos(Policy.Userdata(b"enclave=/;")))
        self._duration = duration
        # XCDR1 (the "CDR v0" of the policy) only: the encoding ROS 2 sends and expects
        xcdr1 = Policy.DataRepresentation(use_cdrv0_representation=True)
        self._reliable = Qos(
            Policy.Reliability.Reliable(duration(milliseconds=100)),
            Policy.History.KeepLast(10),
            Policy.Durability.Volatile,
            xcdr1,
        )
        self._best_effort = Qos(
            Policy.Reliability.BestEffort,
            Policy.History.KeepLast(10),
            Policy.Durability.Volatile,
            xcdr1,
        )
        self._latched = Qos(
            Policy.Reliability.Reliable(duration(milliseconds=100)),
            Policy.History.KeepLast(1),
            Policy.Durability.TransientLocal,
            xcdr1,
        )
        self._topics: dict[str, Any] = {}
        self.waitset = WaitSet(self.dp)
        self._ReadCondition, self._SampleState = ReadCondition, SampleState

    def _topic(self, name: str, cls: type) -> Any:
        from cyclonedds.topic import Topic

        if name not in self._topics:
            self._topics[name] = Topic(self.dp, dds_topic_name(name), cls)
        return self._topics[name]

    def writer(self, name: str, cls: type, latched: bool = False) -> Any:
        from cyclonedds.pub import DataWriter

        qos = self._latched if latched else self._reliable
        return DataWriter(self.dp, self._topic(name, cls), qos=qos)

    def reader(self, name: str, cls: type, best_effort: bool = False, latched: bool = False) -> Any:
        from cyclonedds.sub import DataReader

        qos = self._latched if latched else (self._best_effort if best_effort else self._reliable)
        r = DataReader(self.dp, self._topic(name, cls), qos=qos)
        cond = self._ReadCondition(r, self._SampleState.Any)
        self.waitset.attach(cond)
        return r

    def wait(self, seconds: float) -> None:
        self.waitset.wait(max(0, int(seconds * 1e9)))

    def announce(self, readers: list[Any], writers: list[Any]) -> Any:
        """Publish the node on ``ros_discovery_info`` as rmw_cyclonedds does (module notes).

        Parameters
        ----------
        readers, writers : list
            The node's DDS readers and writers.

        Returns
        -------
        DataWriter
            The discovery writer (kept alive with the participant).
        """
        from cyclonedds.pub import DataWriter
        from cyclonedds.topic import Topic

        m = self.m

        def gid(entity: Any) -> Any:
            return m.Gid(entity.guid.bytes)

        topic = Topic(self.dp, "ros_discovery_info", m.ParticipantEntitiesInfo)
        w = DataWriter(self.dp, topic, qos=self._latched)
        node = m.NodeEntitiesInfo(
            self.s.namespace,
            self.s.node_name,
            [gid(r) for r in readers],
            [gid(x) for x in writers],
        )
        w.write(m.ParticipantEntitiesInfo(gid(self.dp), [node]))
        self.discovery = w  # alive with the bus
        return w

    def close(self) -> None:
        # entities are deleted with their participant
        self.waitset = self.dp = None  # type: ignore[assignment]


def _ns(t: Any) -> int:
    return int(t.sec) * 1_000_000_000 + int(t.nanosec)


def sample_from_message(msg: Any, frames: Frames) -> Sample:
    """A :class:`Sample` of an Odometry or PoseStamped message (a bad quaternion as NaN)."""
    pose = msg.pose.pose if hasattr(msg, "child_frame_id") else msg.pose
    p = (pose.position.x, pose.position.y, pose.position.z)
    o = pose.orientation
    q = (o.x, o.y, o.z, o.w)
    try:
        eta = frames.eta_from_pose(p, q)
    except ParameterError:
        eta = np.full(6, np.nan)
    nu = None
    if hasattr(msg, "child_frame_id"):
        tw = msg.twist.twist
        nu = frames.body_from_message(
            [tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.x, tw.angular.y, tw.angular.z]
        )
    return Sample(_ns(msg.header.stamp), eta, nu)


def odometry_message(bus_or_m: Any, sample: Sample, frames: Frames) -> Any:
    """An Odometry (or its ``m`` module's) message of a sample (NED η → message frames)."""
    m = getattr(bus_or_m, "m", bus_or_m)
    p, q = frames.pose_from_eta(sample.eta)
    nu = frames.body_to_message(sample.nu if sample.nu is not None else np.zeros(6))
    ns = sample.stamp_ns
    return m.Odometry(
        header=m.Header(
            m.Time(int(ns // 1_000_000_000), int(ns % 1_000_000_000)), frames.world_frame
        ),
        child_frame_id=frames.body_frame,
        pose=m.PoseWithCovariance(
            m.Pose(m.Point(*map(float, p)), m.Quaternion(*map(float, q))), [0.0] * 36
        ),
        twist=m.TwistWithCovariance(
            m.Twist(m.Vector3(*map(float, nu[:3])), m.Vector3(*map(float, nu[3:]))), [0.0] * 36
        ),
    )


def pose_message(m: Any, sample: Sample, frames: Frames) -> Any:
    """A PoseStamped message of a sample."""
    odo = odometry_message(m, sample, frames)
    return m.PoseStamped(odo.header, odo.pose.pose)


def wrench_message(m: Any, cmd: Command, frames: Frames) -> Any:
    """The WrenchStamped of a command (FRD τ → message body frame)."""
    w = frames.body_to_message(cmd.tau)
    ns = cmd.stamp_ns
    return m.WrenchStamped(
        m.Header(m.Time(int(ns // 1_000_000_000), int(ns % 1_000_000_000)), frames.body_frame),
        m.Wrench(m.Vector3(*map(float, w[:3])), m.Vector3(*map(float, w[3:]))),
    )


def tau_from_wrench(msg: Any, frames: Frames) -> Array:
    """Γτ (FRD) of a WrenchStamped."""
    f, t = msg.wrench.force, msg.wrench.torque
    return frames.body_from_message([f.x, f.y, f.z, t.x, t.y, t.z])


def run_controller(
    node: ControllerNode,
    settings: DdsSettings,
    stop: threading.Event,
    *,
    duration: float | None = None,
    on_command: Callable[[Sample | None, Command], None] | None = None,
    actuator_names: tuple[str, ...] = (),
) -> dict[str, Any]:
    """Run the controller node on DDS until ``stop`` is set (or ``duration`` s have passed).

    Parameters
    ----------
    node : ControllerNode
        The controller, fed every measurement that arrives and polled for its timeout.
    settings : DdsSettings
        Topics, frames, QoS and DDS domain.
    stop : threading.Event
        Set it (from a SIGINT handler) to stop; the loop checks it at least every 50 ms.
    duration : float, optional
        Stop by itself after this many seconds.
    on_command : callable, optional
        Called with (sample, command) for every published command (for logging).
    actuator_names : tuple of str
        Labels of the actuator set-points (with an allocator).

    Returns
    -------
    dict
        The node's counters (:class:`vfoadr.robot.node.NodeStats`) and ``published``.
    """
    bus = _Bus(settings)
    m, fr = bus.m, settings.frames
    cls = m.Odometry if settings.input == "odometry" else m.PoseStamped
    reader = bus.reader(settings.pose_topic, cls, best_effort=settings.best_effort_input)
    wrench_w = bus.writer(settings.wrench_topic, m.WrenchStamped)
    status_w = bus.writer(settings.status_topic, m.String, latched=True)
    act_w = bus.writer(settings.actuator_topic, m.Float64MultiArray) if node.actuators else None
    writers = [wrench_w, status_w] + ([act_w] if act_w is not None else [])
    bus.announce([reader], writers)
    period = min(0.05, node.timeout / 5.0)
    published = 0
    status = ""
    t_end = None if duration is None else time.monotonic() + duration

    def publish(sample: Sample | None, cmd: Command) -> None:
        nonlocal published
        wrench_w.write(wrench_message(m, cmd, fr))
        if act_w is not None and cmd.actuators is not None:
            dim = m.MultiArrayDimension(",".join(actuator_names), len(cmd.actuators), 1)
            act_w.write(
                m.Float64MultiArray(m.MultiArrayLayout([dim], 0), [float(a) for a in cmd.actuators])
            )
        published += 1
        if on_command is not None:
            on_command(sample, cmd)

    try:
        while not stop.is_set():
            if t_end is not None and time.monotonic() >= t_end:
                break
            bus.wait(period)
            for msg in reader.take(N=64):
                if not isinstance(msg, cls):  # an invalid sample (instance state change)
                    continue
                sample = sample_from_message(msg, fr)
                cmd = node.on_sample(sample)
                if cmd is not None:
                    publish(sample, cmd)
            cmd = node.poll()
            if cmd is not None:
                publish(None, cmd)
            if node.status != status:
                status = node.status
                status_w.write(m.String(status))
    finally:
        bus.close()
    return {**node.stats.as_dict(), "published": published}


def _wait_matched(writer: Any, reader: Any, seconds: float, stop: threading.Event) -> bool:
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end and not stop.is_set():
        if writer.get_matched_subscriptions() and reader.get_matched_publications():
            return True
        time.sleep(0.01)
    return False


def run_sim(
    sim: SimVehicle,
    settings: DdsSettings,
    *,
    mode: str = "lockstep",
    wait: float = 20.0,
    step_timeout: float = 5.0,
    stop: threading.Event | None = None,
    on_step: Callable[[Sample, Array], None] | None = None,
) -> dict[str, Any]:
    """Run the simulated vehicle on DDS to the scenario's horizon.

    Parameters
    ----------
    sim : SimVehicle
        The simulated vehicle: measured, driven and stepped until its horizon.
    settings : DdsSettings
        Topics, frames, QoS and DDS domain (the same as the controller node's).
    mode : {"lockstep", "realtime"}
        ``lockstep``: publish sample k, wait for the command stamped k (resending the sample
        every 0.2 s), integrate: deterministic, as fast as the loop goes. ``realtime``: one step
        every h of the wall clock with the latest command received (zero-order hold): the
        transport's timing enters the loop.
    wait : float
        Seconds to wait for the controller node to appear on the topics.
    step_timeout : float
        Lock-step: seconds without the answer to a sample before giving up.
    stop : threading.Event, optional
        Set it (from a SIGINT handler) to end the run early; default: a private event that
        is never set.
    on_step : callable, optional
        Called with (sample, applied τ) at every step (for logging).

    Returns
    -------
    dict
        ``steps``, ``latency_s`` (array: publication of a sample to the arrival of its
        command), ``resent`` (lock-step resends), ``late`` (real time: samples whose command
        did not arrive within the step), ``stale`` (commands for other samples),
        ``published`` (samples sent), ``received`` (commands taken), ``wall_s`` (wall time
        of the stepping, s) and ``mode``.

    Raises
    ------
    ParameterError
        For a ``mode`` other than ``lockstep`` or ``realtime``.
    RobotError
        When no controller node appears, or (lock-step) a sample stays unanswered.
    """
    if mode not in ("lockstep", "realtime"):
        raise ParameterError("mode", f"must be lockstep or realtime, got {mode!r}")
    stop = stop or threading.Event()
    bus = _Bus(settings)
    m, fr = bus.m, settings.frames
    s = settings
    pose_w = bus.writer(s.pose_topic, m.Odometry if s.input == "odometry" else m.PoseStamped)
    clock_w = bus.writer(s.clock_topic, m.Clock)
    path_w = bus.writer(s.path_topic, m.Path, latched=True)
    cmd_r = bus.reader(s.wrench_topic, m.WrenchStamped)
    make = odometry_message if s.input == "odometry" else pose_message
    latency: list[float] = []
    resent = late = stale = received = 0
    try:
        if not _wait_matched(pose_w, cmd_r, wait, stop) and not stop.is_set():
            raise RobotError(
                f"no controller node on {s.pose_topic} / {s.wrench_topic} (DDS domain "
                f"{s.domain}) within {wait:g} s: start vfoadr node first"
            )
        path_w.write(_path_message(m, sim, fr))
        t_start = time.perf_counter()
        tau = np.zeros(6)
        next_tick = time.perf_counter()
        while not sim.done and not stop.is_set():
            sample = sim.measure()
            msg = make(m, sample, fr)
            clock_w.write(m.Clock(msg.header.stamp))
            t_pub = time.perf_counter()
            pose_w.write(msg)
            if mode == "lockstep":
                got = None
                t_resend = t_pub + 0.2
                while got is None:
                    for c in cmd_r.take(N=16):
                        if not isinstance(c, m.WrenchStamped):
                            continue
                        received += 1
                        if _ns(c.header.stamp) == sample.stamp_ns:
                            got = c
                        else:
                            stale += 1
                    if got is not None or stop.is_set():
                        break
                    now = time.perf_counter()
                    if now - t_pub > step_timeout:
                        raise RobotError(
                            f"no command for the sample at t = {sample.stamp_ns / 1e9:g} s "
                            f"within {step_timeout:g} s (is vfoadr node still running?)"
                        )
                    if now >= t_resend:
                        pose_w.write(msg)
                        resent += 1
                        t_resend = now + 0.2
                    bus.wait(min(0.05, max(0.0, t_resend - now)))
                if got is None:
                    break
                latency.append(time.perf_counter() - t_pub)
                tau = tau_from_wrench(got, fr)
            else:
                next_tick += sim.h
                answered = False
                while True:
                    for c in cmd_r.take(N=16):
                        if not isinstance(c, m.WrenchStamped):
                            continue
                        received += 1
                        ns = _ns(c.header.stamp)
                        if ns == sample.stamp_ns:
                            answered = True
                            latency.append(time.perf_counter() - t_pub)
                            tau = tau_from_wrench(c, fr)
                        else:
                            stale += 1
                            if ns > sample.stamp_ns - 2 * round(sim.h * 1e9):
                                tau = tau_from_wrench(c, fr)  # late, still the newest
                    left = next_tick - time.perf_counter()
                    if answered or left <= 0:
                        break
                    bus.wait(left)
                if not answered:
                    late += 1
                left = next_tick - time.perf_counter()
                if left > 0:
                    time.sleep(left)
            if on_step is not None:
                on_step(sample, tau)
            sim.apply(tau)
        wall = time.perf_counter() - t_start
    finally:
        bus.close()
    return {
        "steps": len(latency) + late,
        "latency_s": np.array(latency),
        "resent": resent,
        "late": late,
        "stale": stale,
        "published": len(latency) + late + resent,
        "received": received,
        "wall_s": wall,
        "mode": mode,
    }


def _path_message(m: Any, sim: SimVehicle, frames: Frames) -> Any:
    from ..simulation.mcap import reference_points

    pts = reference_points(sim.built)
    poses = []
    for p in pts:
        pp, _ = frames.pose_from_eta(np.concatenate([p, np.zeros(3)]))
        poses.append(
            m.PoseStamped(m.Header(m.Time(0, 0), frames.world_frame), m.Pose(m.Point(*pp)))
        )
    return m.Path(m.Header(m.Time(0, 0), frames.world_frame), poses)
