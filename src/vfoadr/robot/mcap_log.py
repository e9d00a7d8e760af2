"""MCAP logs of runs, in ROS 2 message encoding, for Foxglove and ``ros2 bag``.

Why ROS 2 encoding (``mcap-ros2-support``) and not Foxglove's own schemas: one file then opens in
both viewers: ``ros2 bag info/play`` reads only ROS 2 (CDR) messages of ROS 2 types, and
Foxglove decodes them from the schema text each file carries, with its 3-D panel drawing
``/tf``, ``nav_msgs/Odometry`` and ``nav_msgs/Path``. Every message type used is a standard ROS 2
type, so ``ros2 bag play`` needs no package of ours.

Channels (log time = the sample's time in ns; geometric messages in the frames of
:class:`vfoadr.robot.frames.Frames`, ENU/FLU by default):

==============================  =============================  ================================
topic                           type                           content
==============================  =============================  ================================
``/vfoadr/odom``                nav_msgs/Odometry              vehicle pose and body twist
``/tf``                         tf2_msgs/TFMessage             world → body transform
``/vfoadr/path``                nav_msgs/Path                  the reference path (once, t = 0)
``/vfoadr/wrench``              geometry_msgs/WrenchStamped    Γτ (commands) in the body frame
``/vfoadr/nu_c``                geometry_msgs/TwistStamped     commanded body velocity ν_c
``/vfoadr/signals/<signal>``    std_msgs/Float64MultiArray     every signal as logged, vfoadr's
                                                               frames (η NED, errors, ESO, ...);
                                                               ``layout.dim[0].label`` lists the
                                                               components
==============================  =============================  ================================

The ``Float64MultiArray`` channels carry the numbers of the :class:`SimulationResult` unchanged
(NetCDF stays the scientific record; this is the viewers' copy). A metadata record ``vfoadr``
holds the scenario, the step and each signal's components and units.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..simulation.results import Signal, SimulationResult, atomic_write
from .dds import RobotError
from .frames import Frames

__all__ = [
    "MSGDEFS",
    "McapLog",
    "read_mcap_signals",
    "reference_points",
    "write_result_mcap",
    "write_run_mcap",
]

Array = NDArray[np.float64]

_SEP = "=" * 80

#: ROS 2 message definitions (field lists) of the types written, by type name.
MSGDEFS: dict[str, str] = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "std_msgs/MultiArrayDimension": "string label\nuint32 size\nuint32 stride",
    "std_msgs/MultiArrayLayout": "std_msgs/MultiArrayDimension[] dim\nuint32 data_offset",
    "std_msgs/Float64MultiArray": "std_msgs/MultiArrayLayout layout\nfloat64[] data",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
    "geometry_msgs/Pose": "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
    "geometry_msgs/PoseStamped": "std_msgs/Header header\ngeometry_msgs/Pose pose",
    "geometry_msgs/PoseWithCovariance": "geometry_msgs/Pose pose\nfloat64[36] covariance",
    "geometry_msgs/Twist": "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular",
    "geometry_msgs/TwistStamped": "std_msgs/Header header\ngeometry_msgs/Twist twist",
    "geometry_msgs/TwistWithCovariance": "geometry_msgs/Twist twist\nfloat64[36] covariance",
    "geometry_msgs/Wrench": "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque",
    "geometry_msgs/WrenchStamped": "std_msgs/Header header\ngeometry_msgs/Wrench wrench",
    "geometry_msgs/Transform": (
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation"
    ),
    "geometry_msgs/TransformStamped": (
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform"
    ),
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms",
    "nav_msgs/Odometry": (
        "std_msgs/Header header\nstring child_frame_id\n"
        "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist"
    ),
    "nav_msgs/Path": "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses",
}


def _deps(name: str, seen: list[str]) -> None:
    for line in MSGDEFS[name].splitlines():
        t = line.split()[0].split("[")[0]
        if "/" in t and t not in seen:
            seen.append(t)
            _deps(t, seen)


def msgdef(name: str) -> str:
    """The full ROS 2 message definition of ``name`` (with its dependencies), as in bags."""
    deps: list[str] = []
    _deps(name, deps)
    parts = [MSGDEFS[name]] + [f"{_SEP}\nMSG: {d}\n{MSGDEFS[d]}" for d in deps]
    return "\n".join(parts) + "\n"


def require_mcap() -> None:
    """Raise an actionable error when ``mcap`` / ``mcap-ros2-support`` are missing."""
    try:
        import mcap  # noqa: F401
        import mcap_ros2  # noqa: F401
    except ImportError:
        raise RobotError(
            "MCAP logs need the mcap and mcap-ros2-support packages: "
            "install with pip install 'vfoadr[robot]'"
        ) from None


def _time(ns: int) -> dict[str, int]:
    return {"sec": int(ns // 1_000_000_000), "nanosec": int(ns % 1_000_000_000)}


def _vec(v: ArrayLike) -> dict[str, float]:
    x, y, z = (float(a) for a in np.asarray(v, dtype=float).reshape(3))
    return {"x": x, "y": y, "z": z}


def _quat(q: ArrayLike) -> dict[str, float]:
    x, y, z, w = (float(a) for a in np.asarray(q, dtype=float).reshape(4))
    return {"x": x, "y": y, "z": z, "w": w}


class McapLog:
    """A streaming MCAP writer of a run's samples (see the module notes for the channels).

    The file appears at ``path`` only when :meth:`close` finishes it (written beside it until
    then), so an interrupted log leaves no truncated file.

    Parameters
    ----------
    path : path-like
        The ``.mcap`` file.
    signals : sequence of Signal
        The signals :meth:`sample` will be given (their ``/vfoadr/signals/<name>`` channels).
    frames : Frames, optional
        Frames of the geometric messages (default ROS ENU/FLU, ``map``/``base_link``).
    metadata : dict, optional
        Extra metadata (JSON-serialisable values).
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        signals: Sequence[Signal],
        *,
        frames: Frames | None = None,
        metadata: Mapping[str, Any] | None = None,
    ) -> None:
        require_mcap()
        from mcap_ros2.writer import Writer

        self.path = Path(path)
        self.frames = frames or Frames()
        self.signals = {s.name: s for s in signals}
        self._atomic = atomic_write(self.path)
        self._tmp = self._atomic.__enter__()
        self._fh = open(self._tmp, "wb")
        self._w = Writer(self._fh)
        self._schemas = {n: self._w.register_msgdef(n, msgdef(n)) for n in MSGDEFS}
        meta = {
            "frames": f"{self.frames.convention} ({self.frames.world_frame}, "
            f"{self.frames.body_frame})",
            "signals": json.dumps(
                {s.name: {"components": s.components, "units": s.units} for s in signals}
            ),
        }
        meta.update(
            {k: v if isinstance(v, str) else json.dumps(v) for k, v in (metadata or {}).items()}
        )
        self._w.add_metadata("vfoadr", meta)
        self._closed = False

    def _write(self, topic: str, type_: str, msg: dict[str, Any], ns: int) -> None:
        self._w.write_message(topic, self._schemas[type_], msg, log_time=ns, publish_time=ns)

    def path_points(self, points: ArrayLike, ns: int = 0) -> None:
        """The reference path (NED points (N, 3)) on ``/vfoadr/path``."""
        fr = self.frames
        hdr = {"stamp": _time(ns), "frame_id": fr.world_frame}
        poses = []
        for p in np.asarray(points, dtype=float).reshape(-1, 3):
            pp, _ = fr.pose_from_eta(np.concatenate([p, np.zeros(3)]))
            poses.append(
                {"header": hdr, "pose": {"position": _vec(pp), "orientation": _quat([0, 0, 0, 1])}}
            )
        self._write("/vfoadr/path", "nav_msgs/Path", {"header": hdr, "poses": poses}, ns)

    def sample(
        self,
        ns: int,
        eta: ArrayLike,
        nu: ArrayLike | None = None,
        signals: Mapping[str, ArrayLike] | None = None,
    ) -> None:
        """One sample: the pose (and twist), and every signal given.

        Parameters
        ----------
        ns : int
            Time of the sample (ns).
        eta : array_like, shape (6,)
            Configuration (NED, ZYX Euler).
        nu : array_like, shape (6,), optional
            Body velocity (FRD).
        signals : mapping, optional
            Signal name to its values at this sample (``tau`` and ``nu_c`` also go out as
            WrenchStamped and TwistStamped).
        """
        fr = self.frames
        e = np.asarray(eta, dtype=float).reshape(6)
        p, q = fr.pose_from_eta(e)
        tw = fr.body_to_message(np.zeros(6) if nu is None else nu)
        hdr = {"stamp": _time(ns), "frame_id": fr.world_frame}
        bhdr = {"stamp": _time(ns), "frame_id": fr.body_frame}
        twist = {"linear": _vec(tw[:3]), "angular": _vec(tw[3:])}
        self._write(
            "/vfoadr/odom",
            "nav_msgs/Odometry",
            {
                "header": hdr,
                "child_frame_id": fr.body_frame,
                "pose": {
                    "pose": {"position": _vec(p), "orientation": _quat(q)},
                    "covariance": [0.0] * 36,
                },
                "twist": {"twist": twist, "covariance": [0.0] * 36},
            },
            ns,
        )
        self._write(
            "/tf",
            "tf2_msgs/TFMessage",
            {
                "transforms": [
                    {
                        "header": hdr,
                        "child_frame_id": fr.body_frame,
                        "transform": {"translation": _vec(p), "rotation": _quat(q)},
                    }
                ]
            },
            ns,
        )
        all_signals = {"eta": e, **({} if nu is None else {"nu": nu}), **(signals or {})}
        for name, value in all_signals.items():
            v = np.asarray(value, dtype=float).reshape(-1)
            spec = self.signals.get(name)
            label = ",".join(spec.components) if spec is not None else name
            dim = {"label": label, "size": int(v.size), "stride": int(v.size)}
            self._write(
                f"/vfoadr/signals/{name}",
                "std_msgs/Float64MultiArray",
                {"layout": {"dim": [dim], "data_offset": 0}, "data": [float(a) for a in v]},
                ns,
            )
            if name == "tau":
                w = fr.body_to_message(v)
                self._write(
                    "/vfoadr/wrench",
                    "geometry_msgs/WrenchStamped",
                    {"header": bhdr, "wrench": {"force": _vec(w[:3]), "torque": _vec(w[3:])}},
                    ns,
                )
            elif name == "nu_c":
                c = fr.body_to_message(v)
                self._write(
                    "/vfoadr/nu_c",
                    "geometry_msgs/TwistStamped",
                    {"header": bhdr, "twist": {"linear": _vec(c[:3]), "angular": _vec(c[3:])}},
                    ns,
                )

    def close(self, ok: bool = True) -> None:
        """Finish the file and move it into place (``ok=False``: discard it)."""
        if self._closed:
            return
        self._closed = True
        try:
            self._w.finish()
        finally:
            self._fh.close()
            if ok:
                self._atomic.__exit__(None, None, None)
            else:
                self._atomic.__exit__(RuntimeError, None, None)

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        self.close(ok=exc_type is None)


def reference_points(built: Any, travelled: float | None = None) -> Array:
    """Points of the reference path near the run (NED, (N, 3)) for the viewers.

    Parameters
    ----------
    built : BuiltScenario
    travelled : float, optional
        Distance the vehicle travelled (default: u_d × horizon).

    Returns
    -------
    ndarray
    """
    if travelled is None:
        travelled = abs(float(getattr(built.params, "u_d", 0.1))) * float(built.t_final)
    length = max(1.0, 1.2 * travelled + 0.5)
    step = max(0.01, length / 2000.0)
    try:
        return np.asarray(built.path.trace(built.eta0[:3], length, step=step), dtype=float)
    except Exception:  # a path that cannot be traced from there: no reference drawn
        return np.zeros((0, 3))


def write_result_mcap(
    result: SimulationResult,
    path: str | os.PathLike[str],
    *,
    reference: ArrayLike | None = None,
    frames: Frames | None = None,
) -> Path:
    """Write a run's result as an MCAP file (see the module notes).

    Parameters
    ----------
    result : SimulationResult
        Needs ``eta``; ``nu`` and every other signal go out too.
    path : path-like
    reference : array_like (N, 3), optional
        Reference path points (NED) for ``/vfoadr/path``.
    frames : Frames, optional

    Returns
    -------
    Path
    """
    specs = list(result.specs.values())
    meta: dict[str, Any] = {
        k: result.attrs[k]
        for k in ("scenario", "vehicle", "path", "h", "engine")
        if k in result.attrs
    }
    t_ns = np.round(np.asarray(result.t) * 1e9).astype(np.int64)
    others = [n for n in result.signals if n not in ("eta", "nu")]
    with McapLog(path, specs, frames=frames, metadata=meta) as log:
        if reference is not None and len(np.asarray(reference)):
            log.path_points(reference, int(t_ns[0]) if len(t_ns) else 0)
        nu = result.signals.get("nu")
        for i, ns in enumerate(t_ns):
            log.sample(
                int(ns),
                result["eta"][i],
                None if nu is None else nu[i],
                {n: result[n][i] for n in others},
            )
    return Path(path)


def read_mcap_signals(path: str | os.PathLike[str]) -> dict[str, tuple[Array, Array]]:
    """The ``Float64MultiArray`` signal channels of an MCAP file: name → (t (s), values).

    Parameters
    ----------
    path : path-like

    Returns
    -------
    dict
    """
    require_mcap()
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    rows: dict[str, tuple[list[float], list[list[float]]]] = {}
    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, message, msg in reader.iter_decoded_messages():
            if schema is None or schema.name != "std_msgs/Float64MultiArray":
                continue
            name = channel.topic.removeprefix("/vfoadr/signals/")
            ts, vs = rows.setdefault(name, ([], []))
            ts.append(message.log_time / 1e9)
            vs.append(list(msg.data))
    return {k: (np.array(t), np.array(v)) for k, (t, v) in rows.items()}


def write_run_mcap(run: Any, path: str | os.PathLike[str]) -> Path:
    """Write a scenario run (:class:`vfoadr.scenarios.ScenarioRun`) as MCAP, with its path.

    Parameters
    ----------
    run : ScenarioRun
    path : path-like

    Returns
    -------
    Path
    """
    p = np.asarray(run.result["eta"])[:, :3]
    travelled = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) if len(p) > 1 else 0.0
    ref = reference_points(run.built, travelled)
    return write_result_mcap(run.result, path, reference=ref)
