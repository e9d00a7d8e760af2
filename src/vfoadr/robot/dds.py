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

One publisher per topic: two controllers on one wrench topic would fight over one vehicle. At
start, once its participant is up and before it creates its writers, each node reads Cyclone's
built-in ``DCPSPublication`` topic for :data:`DISCOVERY_WINDOW` seconds and refuses
(:class:`~vfoadr.errors.ParameterError`, exit 2) when another participant already writes on the
DDS topic of one of the topics it drives: the controller's commands (wrench, actuators), the
simulated vehicle's measurements (pose). Another publisher on the topics several nodes share
when several vehicles share a domain (status, path, clock: not options) is one warning line.
While it runs, each node looks again every :data:`DUPLICATE_POLL` seconds and logs one warning
line per publisher that joined later (:class:`_Duplicates`).

Everything here imports ``cyclonedds`` lazily: without it, :func:`require_cyclonedds` raises
the actionable :class:`RobotError`.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError, VfoadrError
from ..simulation.ros_frames import Frames
from .node import LOG, Command, ControllerNode, Sample
from .sim_node import SimVehicle

__all__ = [
    "DISCOVERY_WINDOW",
    "DUPLICATE_POLL",
    "LOOPBACK_XML",
    "DdsSettings",
    "Publisher",
    "RobotError",
    "dds_topic_name",
    "domain_from_environment",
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

#: Seconds a node reads DDS discovery at start for another publisher on its topics (loopback
#: discovery takes some 20 ms; the window leaves room for a loaded machine and stays short).
DISCOVERY_WINDOW = 0.5
#: Seconds between a running node's looks for a publisher on its topics that joined later.
DUPLICATE_POLL = 1.0

#: rmw's limits (rmw/validate_full_topic_name.h, validate_namespace.h, validate_node_name.h)
TOPIC_MAX = 255 - 8  # RMW_TOPIC_MAX_NAME_LENGTH: 8 reserved for the rmw's prefixes
NAMESPACE_MAX = TOPIC_MAX - 2  # RMW_NAMESPACE_MAX_LENGTH
NODE_NAME_MAX = 255  # RMW_NODE_NAME_MAX_NAME_LENGTH

_ALNUM = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789")  # ASCII
_DIGITS = frozenset("0123456789")
#: ROS_DOMAIN_ID as rcl reads it (strtoul, base 0): decimal, 0x hexadecimal or 0 octal
_DOMAIN_ENV = re.compile(r"(?:[1-9][0-9]*|0[0-7]*|0[xX][0-9a-fA-F]+)")
DOMAIN_MAX = 232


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


def _full_topic_problem(name: str) -> str | None:
    # rmw_validate_full_topic_name, check for check
    if not name:
        return "must not be empty"
    if name[0] != "/":
        return "must be absolute, it must lead with a '/'"
    if name[-1] == "/":
        return "must not end with a '/'"
    for i, c in enumerate(name):
        if c not in _ALNUM and c not in "_/":
            return (
                f"must not contain characters other than alphanumerics, '_', or '/' ({c!r} at {i})"
            )
    for i in range(len(name) - 1):
        if name[i] == "/" and name[i + 1] == "/":
            return f"must not contain repeated '/' (at {i + 1})"
        if name[i] == "/" and name[i + 1] in _DIGITS:
            return f"must not have a token that starts with a number (at {i + 1})"
    if len(name) > TOPIC_MAX:
        return f"must be at most {TOPIC_MAX} characters, got {len(name)}"
    return None


def _topic_problem(name: str) -> str | None:
    # rcl_validate_topic_name (the name as given: relative, '~' and '{}' allowed), in order
    if not name:
        return "must not be empty"
    if name[0] in _DIGITS:
        return "must not have a token that starts with a number (at 0)"
    if name[-1] == "/":
        return "must not end with a '/'"
    in_brace, opening = False, 0
    for i, c in enumerate(name):
        if c in _ALNUM:
            if c in _DIGITS and in_brace and i - 1 == opening:
                return f"substitution name must not start with a number (at {i})"
        elif c == "_":
            pass
        elif c == "/":
            if in_brace:
                return f"substitution name must hold alphanumerics or '_' only (at {i})"
        elif c == "~":
            if i != 0:
                return f"must not have a '~' unless it is the first character (at {i})"
        elif c == "{":
            if in_brace:
                return f"substitution name must hold alphanumerics or '_' only (at {i})"
            in_brace, opening = True, i
        elif c == "}":
            if not in_brace:
                return f"must not have unmatched curly braces '{{}}' (at {i})"
            in_brace = False
        else:
            where = "has a substitution name that " if in_brace else ""
            return (
                f"{where}must not contain characters other than alphanumerics, '_', '/', "
                f"'~', '{{' or '}}' ({c!r} at {i})"
            )
    if in_brace:
        return f"must not have unmatched curly braces '{{}}' (at {opening})"
    for i in range(len(name) - 1):
        if name[i] == "/":
            if name[i + 1] in _DIGITS:
                return f"must not have a token that starts with a number (at {i + 1})"
        elif i == 1 and name[0] == "~":
            return "must not have a '~' that is not followed by a '/' (at 1)"
    return None


def _expand(name: str, node: str, namespace: str) -> str:
    # rcl_expand_topic_name: '~' is the node's namespace and name, {node}, {ns}, {namespace}
    # substituted, a relative name taken in the node's namespace
    if name.startswith("~"):
        name = (namespace if namespace != "/" else "") + "/" + node + name[1:]
    out, i = [], 0
    while (j := name.find("{", i)) >= 0:
        k = name.index("}", j)
        sub = name[j : k + 1]
        if sub == "{node}":
            rep = node
        elif sub in ("{ns}", "{namespace}"):
            rep = namespace
        else:
            raise ValueError(sub)
        out += [name[i:j], rep]
        i = k + 1
    name = "".join([*out, name[i:]])
    if not name.startswith("/"):
        name = (namespace if namespace != "/" else "") + "/" + name
    return name


def ros_topic_name(
    name: str, what: str = "topic", node: str = "vfoadr", namespace: str = "/"
) -> str:
    """A ROS 2 topic name, checked and expanded as rcl does (``rcl_resolve_name``, no remapping).

    The name as given is checked by ``rcl_validate_topic_name``'s rules (letters, digits, ``_``
    and ``/``; no empty token, no trailing ``/``, no token starting with a digit; a ``~`` only
    first and followed by ``/``; ``{}`` substitutions), expanded as ``rcl_expand_topic_name``
    expands it (``~`` → the node's namespace and name; ``{node}``, ``{ns}``, ``{namespace}``;
    a relative name in the node's namespace), and the result checked by
    ``rmw_validate_full_topic_name`` (at most 247 characters).

    Parameters
    ----------
    name : str
        The topic name: absolute (``/a/b``), relative (``a/b``), private (``~/a``) or with
        substitutions (``/{node}/a``).
    what : str
        The option's name, for the message (default ``"topic"``).
    node : str
        The node name ``~`` and ``{node}`` stand for (default ``vfoadr``; checked).
    namespace : str
        The node's namespace: relative names are taken in it (default ``/``; checked).

    Returns
    -------
    str
        The fully qualified name, ``/a/b``.

    Raises
    ------
    ParameterError
        For a name rcl refuses (the message names ``what`` and the rule), an unknown
        substitution, or a node name or namespace rcl refuses.
    """
    if not isinstance(name, str):
        raise ParameterError(what, f"must be a ROS 2 topic name (a string), got {name!r}")
    node, namespace = ros_node_name(node), ros_namespace(namespace)
    problem = _topic_problem(name)
    if problem is None:
        try:
            full = _expand(name, node, namespace)
        except ValueError as exc:
            known = "{node}, {ns}, {namespace}"
            problem = f"has an unknown substitution {exc.args[0]} (known: {known})"
        else:
            problem = _full_topic_problem(full)
            if problem is not None:
                problem = f"expands to {full!r}, which {problem}"
    if problem is not None:
        raise ParameterError(what, f"{name!r} is not a ROS 2 topic name: it {problem}")
    return full


def ros_node_name(name: str) -> str:
    """A ROS 2 node name, checked as ``rmw_validate_node_name`` checks it.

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
        For an empty name, a character other than ASCII letters, digits and ``_``, a leading
        digit, or more than 255 characters.
    """
    if not isinstance(name, str):
        problem = f"must be a string, got {name!r}"
    elif not name:
        problem = "must not be empty"
    elif bad := [c for c in name if c not in _ALNUM and c != "_"]:
        problem = f"must hold only letters, digits and '_', got {name!r} (with {bad[0]!r})"
    elif name[0] in _DIGITS:
        problem = f"must not start with a digit, got {name!r}"
    elif len(name) > NODE_NAME_MAX:
        problem = f"must be at most {NODE_NAME_MAX} characters, got {len(name)}"
    else:
        return name
    raise ParameterError("name", f"not a ROS 2 node name: {problem}")


def ros_namespace(name: str) -> str:
    """A ROS 2 node namespace, taken as ``rcl_node_init`` and checked as rmw checks it.

    Parameters
    ----------
    name : str
        ``/`` (or empty: ``/``), or tokens separated by ``/``; without the leading ``/`` one is
        added (as rcl adds it).

    Returns
    -------
    str
        The absolute namespace: ``/`` or ``/a/b``.

    Raises
    ------
    ParameterError
        For a namespace rmw refuses: a character other than ASCII letters, digits, ``_`` and
        ``/``, an empty token, a trailing ``/``, a token starting with a digit, or more than
        245 characters.
    """
    if not isinstance(name, str):
        raise ParameterError("namespace", f"must be a string, got {name!r}")
    ns = "/" + name if not name.startswith("/") else name
    if ns == "/":
        return ns
    problem = _full_topic_problem(ns)
    if problem is None and len(ns) > NAMESPACE_MAX:
        problem = f"must be at most {NAMESPACE_MAX} characters, got {len(ns)}"
    if problem is not None:
        raise ParameterError("namespace", f"{name!r} is not a ROS 2 namespace: it {problem}")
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


#: The settings' topics, and how a user names each (the option, or the settings field).
_TOPICS = (
    "pose_topic",
    "wrench_topic",
    "status_topic",
    "actuator_topic",
    "path_topic",
    "clock_topic",
)
_OPTION = {
    "pose_topic": "pose_topic (--pose-topic)",
    "wrench_topic": "wrench_topic (--wrench-topic)",
    "status_topic": "status_topic",
    "actuator_topic": "actuator_topic",
    "path_topic": "path_topic",
    "clock_topic": "clock_topic",
}


def domain_from_environment() -> int:
    """The DDS domain of ``ROS_DOMAIN_ID`` (0 when unset or empty), read as rcl reads it.

    rcl reads the variable with ``strtoul`` in base 0: decimal, ``0x`` hexadecimal, or octal
    with a leading 0 (``017`` is domain 15 to every ROS 2 node). The same forms are taken here
    (surrounding blanks ignored); anything else, and a domain above 232, is refused.

    Returns
    -------
    int
        The domain id, 0-232.

    Raises
    ------
    ParameterError
        Named ``ROS_DOMAIN_ID``, for a value that is not such an integer or is out of range.
    """
    raw = os.environ.get("ROS_DOMAIN_ID", "")
    env = raw.strip(" \t\n\r\f\v")
    if not env:
        return 0
    if not _DOMAIN_ENV.fullmatch(env):
        raise ParameterError(
            "ROS_DOMAIN_ID",
            f"must be an integer 0-{DOMAIN_MAX} (decimal, 0x hexadecimal or 0 octal), got {raw!r}",
        )
    dom = int(env, 16) if env[:2] in ("0x", "0X") else int(env, 8) if env[0] == "0" else int(env)
    if dom > DOMAIN_MAX:
        raise ParameterError("ROS_DOMAIN_ID", f"must be an integer 0-{DOMAIN_MAX}, got {raw!r}")
    return dom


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
        DDS domain (0-232); default ``ROS_DOMAIN_ID`` (:func:`domain_from_environment`) or 0.
    dds : {"loopback", "system"}
        ``loopback``: :data:`LOOPBACK_XML` (unless ``CYCLONEDDS_URI`` is set); ``system``:
        Cyclone's own configuration (``CYCLONEDDS_URI``).
    node_name, namespace : str
        The controller node's ROS 2 name and namespace (``ros_discovery_info``); the topics
        are expanded against them as rcl expands a node's topics (:func:`ros_topic_name`:
        a relative name is taken in the namespace, ``~`` is the node's own).

    Raises
    ------
    ParameterError
        For a name rcl refuses, two of the topics that are the same topic (naming both), an
        ``input`` or ``dds`` not listed, or a domain id out of range or not an integer
        (named ``domain``, or ``ROS_DOMAIN_ID`` when it came from there).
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
        seen: dict[str, str] = {}
        for name in _TOPICS:
            full = ros_topic_name(getattr(self, name), name, self.node_name, self.namespace)
            if full in seen:
                raise ParameterError(
                    f"{_OPTION[seen[full]]} and {_OPTION[name]}",
                    f"both are the topic {full}: each of the node's topics must be its own",
                )
            seen[full] = name
            object.__setattr__(self, name, full)
        if self.input not in ("odometry", "pose"):
            raise ParameterError("input", f"must be odometry or pose, got {self.input!r}")
        if self.dds not in ("loopback", "system"):
            raise ParameterError("dds", f"must be loopback or system, got {self.dds!r}")
        dom = self.domain_id
        if dom is None:
            dom = domain_from_environment()
        elif isinstance(dom, bool) or not isinstance(dom, int | np.integer):
            raise ParameterError("domain", f"must be an integer 0-{DOMAIN_MAX}, got {dom!r}")
        elif not 0 <= dom <= DOMAIN_MAX:
            raise ParameterError("domain", f"must be an integer 0-{DOMAIN_MAX}, got {dom!r}")
        object.__setattr__(self, "domain_id", int(dom))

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


@contextlib.contextmanager
def _cyclone_errors(settings: DdsSettings) -> Iterator[list[str]]:
    """Catch Cyclone DDS's refusal to start in one line naming its configuration.

    Cyclone DDS writes why it refused (an unknown element, a file it cannot open) to the
    process's stderr (file descriptor 2) and raises ``DDSException``; both are caught here and
    become one :class:`~vfoadr.errors.ParameterError` naming ``CYCLONEDDS_URI`` when the
    configuration came from there, a :class:`RobotError` otherwise. The yielded list gets what
    Cyclone wrote when it did not refuse.
    """
    from cyclonedds.core import DDSException

    said: list[str] = []
    try:
        fd = sys.stderr.fileno()
        sys.stderr.flush()
    except (AttributeError, OSError, ValueError):  # no real stderr (a test's capture)
        fd = -1
    tmp = tempfile.TemporaryFile() if fd >= 0 else None
    saved = os.dup(fd) if tmp is not None else -1
    if tmp is not None:
        os.dup2(tmp.fileno(), fd)
    failed: Exception | None = None
    try:
        yield said
    except DDSException as exc:
        failed = exc
    finally:
        text = ""
        if tmp is not None:
            os.dup2(saved, fd)
            os.close(saved)
            tmp.seek(0)
            text = tmp.read().decode("utf-8", "replace")
            tmp.close()
    lines = [_cyclone_line(x) for x in text.splitlines() if x.strip()]
    if failed is None:
        said[:] = [text] if text else []
        return
    why = "; ".join(lines[-2:]) or str(failed)
    uri = os.environ.get("CYCLONEDDS_URI")
    if uri:
        raise ParameterError(
            "CYCLONEDDS_URI",
            f"Cyclone DDS refused this configuration ({why}); give a configuration XML or a "
            f"file:// path to one, or unset CYCLONEDDS_URI (got {uri[:200]!r})",
        ) from None
    raise RobotError(f"Cyclone DDS could not start on domain {settings.domain} ({why})") from None


def _cyclone_line(line: str) -> str:
    # "1798175715.186865 [91]     python: config: ..." -> "config: ..."
    m = re.match(r"\s*[0-9.]+\s+\[[0-9]+\]\s+[^:]*:\s*(.*)", line)
    return (m.group(1) if m else line).strip()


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
        with _cyclone_errors(settings) as said:
            if not settings._uses_env() and settings.domain not in _DOMAINS:
                # one configured domain per id and process (both nodes may share a process)
                _DOMAINS[settings.domain] = Domain(settings.domain, LOOPBACK_XML)
            # the enclave in the participant's user data, as every rmw sets it
            qos = Qos(Policy.Userdata(b"enclave=/;"))
            self.dp = DomainParticipant(settings.domain, qos=qos)
        if said:  # Cyclone's own complaints that did not stop it: passed on
            sys.stderr.write("".join(said))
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


@dataclass(frozen=True)
class Publisher:
    """Another participant's writer on one of a node's topics, as DDS discovery tells it.

    Parameters
    ----------
    topic : str
        The ROS 2 topic (``/vfoadr/wrench``); its DDS topic is ``rt`` + it.
    field : str
        The :class:`DdsSettings` field of the topic (``wrench_topic``, ...).
    type_name : str
        The writer's DDS type (``geometry_msgs::msg::dds_::WrenchStamped_``).
    participant : str
        The writer's participant GUID.
    process : str
        Its process as Cyclone DDS announces it (``python, pid 1234, host vm``), or empty when
        the participant's announcement has not arrived.
    """

    topic: str
    field: str
    type_name: str
    participant: str
    process: str = ""

    def describe(self) -> str:
        """The writer in words: its type, process and participant.

        Returns
        -------
        str
            ``a TYPE writer of process NAME, pid N, host H (participant GUID)``.
        """
        who = f" of process {self.process}" if self.process else ""
        return f"a {self.type_name} writer{who} (participant {self.participant})"


def _process(qos: Any) -> str:
    # Cyclone DDS puts the process into every participant's properties
    from cyclonedds.qos import Policy

    props = {p.key: p.value for p in qos if isinstance(p, Policy.Property)}
    name, pid, host = (props.get(k) for k in ("__ProcessName", "__Pid", "__Hostname"))
    parts = [name or "?", *([f"pid {pid}"] if pid else []), *([f"host {host}"] if host else [])]
    return ", ".join(parts) if (name or pid) else ""


#: What a refusal tells the user to change, per topic.
_MOVE = {
    "wrench_topic": "another topic (--wrench-topic) or DDS domain (--domain)",
    "pose_topic": "another topic (--pose-topic) or DDS domain (--domain)",
    "actuator_topic": "another DDS domain (--domain)",
}


class _Duplicates:
    """Other participants' writers on a node's topics, read from DDS's built-in topics.

    Parameters
    ----------
    bus : _Bus
        The node's participant; its own writers are never counted.
    refuse : tuple of str
        The :class:`DdsSettings` fields of the topics another publisher on which refuses the
        start (:meth:`check_start`).
    warn : tuple of str
        The fields of the topics another publisher on which is one warning line.
    log : logging.Logger
        Where the warnings go.
    """

    def __init__(
        self, bus: _Bus, refuse: tuple[str, ...], warn: tuple[str, ...], log: logging.Logger
    ) -> None:
        from cyclonedds.builtin import (
            BuiltinDataReader,
            BuiltinTopicDcpsParticipant,
            BuiltinTopicDcpsPublication,
        )

        self.s = bus.s
        self.fields = {"rt" + getattr(bus.s, f): f for f in (*refuse, *warn)}
        self.refuse = refuse
        self.log = log
        self._own = bus.dp.guid
        self._pubs = BuiltinDataReader(bus.dp, BuiltinTopicDcpsPublication)
        self._parts = BuiltinDataReader(bus.dp, BuiltinTopicDcpsParticipant)
        self._who: dict[Any, str] = {}
        self._told: set[Any] = set()

    def _take(self) -> list[Any]:
        # the writers of other participants on our topics, not seen before
        got = []
        while batch := self._pubs.take(N=256):
            for e in batch:
                if not e.sample_info.valid_data or e.participant_key == self._own:
                    continue  # a writer gone (no data), or one of ours
                if e.topic_name in self.fields and e.key not in self._told:
                    self._told.add(e.key)
                    got.append(e)
        return got

    def _resolve(self, found: list[Any]) -> list[Publisher]:
        while batch := self._parts.take(N=256):
            for p in batch:
                if p.sample_info.valid_data:
                    self._who[p.key] = _process(p.qos)
        return [
            Publisher(
                getattr(self.s, self.fields[e.topic_name]),
                self.fields[e.topic_name],
                str(e.type_name),
                str(e.participant_key),
                self._who.get(e.participant_key, ""),
            )
            for e in found
        ]

    def check_start(self, window: float = DISCOVERY_WINDOW) -> None:
        """Read discovery for ``window`` seconds; refuse a publisher on a refused topic.

        Parameters
        ----------
        window : float
            Seconds to listen (default :data:`DISCOVERY_WINDOW`).

        Raises
        ------
        ParameterError
            Named after the topic's option, when another participant writes on a topic of
            ``refuse``: the topic, the DDS domain and the writer found.
        """
        t_end = time.monotonic() + window
        found = self._take()
        while (left := t_end - time.monotonic()) > 0:
            time.sleep(min(0.02, left))
            found += self._take()
        pubs = self._resolve(found)
        for name in self.refuse:
            for p in pubs:
                if p.field == name:
                    raise ParameterError(
                        _OPTION[name],
                        f"{p.topic} (DDS topic rt{p.topic}) is published already on DDS domain "
                        f"{self.s.domain} by {p.describe()}: two nodes on one topic fight over "
                        f"the vehicle; stop that one, or give this one {_MOVE[name]}",
                    )
        self._say(pubs, "")

    def poll(self) -> None:
        """Log one warning line per publisher on the node's topics that joined since."""
        found = self._take()
        if found:
            self._say(self._resolve(found), " now")

    def _say(self, pubs: list[Publisher], when: str) -> None:
        for p in pubs:
            fight = (
                ": two nodes on one topic fight over the vehicle" if p.field in self.refuse else ""
            )
            self.log.warning(
                f"another participant publishes on {p.topic}{when}: {p.describe()}{fight}"
            )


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
    on_ready: Callable[[], None] | None = None,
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
    on_ready : callable, optional
        Called once the node is on DDS: checked alone on its topics, its readers and writers
        created.

    Returns
    -------
    dict
        The node's counters (:class:`vfoadr.robot.node.NodeStats`) and ``published``.

    Raises
    ------
    ParameterError
        When another participant publishes already on the wrench topic, or (with an allocator)
        the actuator topic (the module notes; another one on the status topic is a warning).
    """
    bus = _Bus(settings)
    try:
        return _controller_loop(
            bus, node, settings, stop, duration, on_command, actuator_names, on_ready
        )
    finally:
        bus.close()


def _controller_loop(
    bus: _Bus,
    node: ControllerNode,
    settings: DdsSettings,
    stop: threading.Event,
    duration: float | None,
    on_command: Callable[[Sample | None, Command], None] | None,
    actuator_names: tuple[str, ...],
    on_ready: Callable[[], None] | None,
) -> dict[str, Any]:
    refuse = ("wrench_topic", "actuator_topic") if node.actuators else ("wrench_topic",)
    dup = _Duplicates(bus, refuse, ("status_topic",), node.log)
    dup.check_start()  # before our writers exist: a refused node never shows on the topics
    m, fr = bus.m, settings.frames
    cls = m.Odometry if settings.input == "odometry" else m.PoseStamped
    reader = bus.reader(settings.pose_topic, cls, best_effort=settings.best_effort_input)
    wrench_w = bus.writer(settings.wrench_topic, m.WrenchStamped)
    status_w = bus.writer(settings.status_topic, m.String, latched=True)
    act_w = bus.writer(settings.actuator_topic, m.Float64MultiArray) if node.actuators else None
    writers = [wrench_w, status_w] + ([act_w] if act_w is not None else [])
    bus.announce([reader], writers)
    if on_ready is not None:
        on_ready()
    period = min(0.05, node.timeout / 5.0)
    published = 0
    status = ""
    t_end = None if duration is None else time.monotonic() + duration
    next_look = time.monotonic() + DUPLICATE_POLL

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

    while not stop.is_set():
        now = time.monotonic()
        if t_end is not None and now >= t_end:
            break
        if now >= next_look:
            next_look = now + DUPLICATE_POLL
            dup.poll()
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
    on_ready: Callable[[], None] | None = None,
    logger: logging.Logger | None = None,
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
    on_ready : callable, optional
        Called once the vehicle is on DDS (checked alone on its topics, its readers and writers
        created), before it waits for the controller node.
    logger : logging.Logger, optional
        Where warnings go (another publisher on the vehicle's topics); default the
        ``vfoadr.robot`` logger.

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
        For a ``mode`` other than ``lockstep`` or ``realtime``; when another participant
        publishes already on the pose topic (the module notes; another one on the path or
        clock topic is a warning).
    RobotError
        When no controller node appears, or (lock-step) a sample stays unanswered.
    """
    if mode not in ("lockstep", "realtime"):
        raise ParameterError("mode", f"must be lockstep or realtime, got {mode!r}")
    stop = stop or threading.Event()
    bus = _Bus(settings)
    try:
        dup = _Duplicates(bus, ("pose_topic",), ("path_topic", "clock_topic"), logger or LOG)
        dup.check_start()  # before our writers exist: a refused vehicle never shows on them
    except BaseException:
        bus.close()
        raise
    m, fr = bus.m, settings.frames
    s = settings
    pose_w = bus.writer(s.pose_topic, m.Odometry if s.input == "odometry" else m.PoseStamped)
    clock_w = bus.writer(s.clock_topic, m.Clock)
    path_w = bus.writer(s.path_topic, m.Path, latched=True)
    cmd_r = bus.reader(s.wrench_topic, m.WrenchStamped)
    make = odometry_message if s.input == "odometry" else pose_message
    latency: list[float] = []
    resent = late = stale = received = 0
    next_look = time.monotonic() + DUPLICATE_POLL
    try:
        if on_ready is not None:
            on_ready()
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
            if (now := time.monotonic()) >= next_look:
                next_look = now + DUPLICATE_POLL
                dup.poll()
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
