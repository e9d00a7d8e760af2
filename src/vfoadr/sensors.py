"""Built-in sensor suites: what an indoor airship or a small AUV measures (SPEC "Sensor models").

A suite is a :class:`~vfoadr.core.sensor_suite_params.SensorSuite` for the multi-channel sensor
:mod:`vfoadr.core.sensor_suite`. Its channels are written here in physical units (rate in Hz,
latency in s) and turned into controller steps for a given step h: ``every = max(1, round(1 /
(rate h)))`` and ``delay = round(latency / h)``; at the paper's h = 1 ms a 120 Hz camera frame
arrives every 8 steps (125 Hz).

``ideal``
    Exact η at every step (today's default sensor; a scenario that selects it runs the default
    sensor module, bit for bit).
``mocap``
    Indoor motion capture (an airship in a Vicon / OptiTrack / Qualisys hall): position σ =
    0.15 mm (Vicon static error, Merriaux et al., Sensors 17(7):1591, 2017; the dynamic error,
    up to about 2 mm, is not modelled: raise it with ``scale`` or ``std``), attitude σ = 0.5 mrad,
    frames at 120 Hz, latency 6 ms (Qualisys real-time latency 6–7 ms at 200 Hz); ν exact.
``auv-nav``
    A REMUS-class AUV: position from acoustic fixes / DVL-aided dead reckoning at 1 Hz, σ =
    0.5 m, a random-walk drift of 0.05 m/√s (0.5 m after 100 s), 0.2 s latency (acoustic travel
    and processing), 10 % of fixes lost; depth from a pressure sensor at 10 Hz, σ = 2 cm; an
    AHRS at 100 Hz, σ = 0.5° roll and pitch, 1° heading (Xsens MTi static figures); a DVL at
    5 Hz, σ = 1 cm/s (MSS aided-INS demo; HoloOcean and Gazebo DVL models give 2.6 cm/s and
    2 mm/s); rate gyros at 100 Hz, σ = 1 mrad/s (HoloOcean IMU 1.2 mrad/s at 200 Hz), drift
    2 µrad/s/√s.

The numbers are representative of the sources (collected in the project's references), not a
calibration of a particular vehicle.
"""

from __future__ import annotations

import math
from typing import Any

from .core.sensor_suite_params import CHANNELS, MAX_DELAY, SensorChannel, SensorSuite
from .errors import ParameterError

__all__ = [
    "CHANNELS",
    "MAX_DELAY",
    "SUITES",
    "SensorChannel",
    "SensorSuite",
    "builtin_suites",
    "channel_from_physical",
    "suite",
]

_DEG = math.pi / 180.0

#: Built-in suites: channel name → physical settings (rate Hz, latency s, std, bias, drift,
#: dropout). ``ideal`` has no channel.
SUITES: dict[str, dict[str, dict[str, Any]]] = {
    "ideal": {},
    "mocap": {
        "position": {"rate": 120.0, "latency": 6e-3, "std": 1.5e-4},
        "attitude": {"rate": 120.0, "latency": 6e-3, "std": 5e-4},
    },
    "auv-nav": {
        "position": {"rate": 1.0, "latency": 0.2, "std": 0.5, "drift": 0.05, "dropout": 0.1},
        "attitude": {"rate": 100.0, "std": (0.5 * _DEG, 0.5 * _DEG, 1.0 * _DEG)},
        "depth": {"rate": 10.0, "std": 0.02},
        "dvl": {"rate": 5.0, "std": 0.01},
        "gyro": {"rate": 100.0, "std": 1e-3, "drift": 2e-6},
    },
}


def builtin_suites() -> tuple[str, ...]:
    """Names of the built-in sensor suites (``ideal`` first)."""
    return tuple(SUITES)


def channel_from_physical(
    h: float,
    *,
    rate: float | None = None,
    latency: float = 0.0,
    std: Any = 0.0,
    bias: Any = 0.0,
    drift: Any = 0.0,
    dropout: float = 0.0,
) -> SensorChannel:
    """A channel given in physical units, counted in steps of h.

    Parameters
    ----------
    h : float
        Controller step (s).
    rate : float, optional
        Sample rate (Hz); None: every step. ``every = max(1, round(1 / (rate h)))``.
    latency : float
        Latency (s); ``delay = round(latency / h)``, at most :data:`MAX_DELAY` steps.
    std, bias, drift, dropout
        As in :class:`SensorChannel` (one value for all axes, or three).

    Returns
    -------
    SensorChannel
    """
    if not (isinstance(h, int | float) and math.isfinite(h) and h > 0):
        raise ParameterError("h", f"must be > 0, got {h!r}")
    every = 1.0
    if rate is not None:
        if not (math.isfinite(rate) and rate > 0):
            raise ParameterError("rate", f"must be > 0 Hz, got {rate!r}")
        every = float(max(1, round(1.0 / (rate * h))))
    if not (math.isfinite(latency) and latency >= 0):
        raise ParameterError("latency", f"must be >= 0 s, got {latency!r}")
    delay = float(round(latency / h))
    if delay > MAX_DELAY:
        raise ParameterError(
            "latency",
            f"{latency:g} s is {delay:g} steps of h = {h:g} s; at most {MAX_DELAY} steps",
        )
    return SensorChannel(every, delay, std, bias, drift, dropout)


def suite(
    name: str,
    h: float = 1e-3,
    *,
    seed: int = 0,
    scale: float = 1.0,
    wrap_yaw: bool = False,
) -> SensorSuite:
    """A built-in suite for the controller step h.

    Parameters
    ----------
    name : str
        One of :func:`builtin_suites`.
    h : float
        Controller step (s).
    seed : int
        Noise stream.
    scale : float
        Factor on every noise std and drift intensity.
    wrap_yaw : bool
        Report ψ wrapped to [-π, π).

    Returns
    -------
    SensorSuite

    Raises
    ------
    ParameterError
        For an unknown name or a setting that does not fit h.
    """
    if name not in SUITES:
        raise ParameterError(
            "sensors.suite", f"unknown suite {name!r}; choose from {', '.join(SUITES)}"
        )
    chans: dict[str, SensorChannel] = {}
    for ch, phys in SUITES[name].items():
        try:
            chans[ch] = channel_from_physical(h, **phys)
        except ParameterError as exc:
            raise ParameterError(f"sensors.{ch}.{exc.name}", exc.problem) from None
    return SensorSuite(
        h=h,
        seed=seed,
        scale=scale,
        wrap_yaw=wrap_yaw,
        name=name,
        **chans,  # type: ignore[arg-type]
    )
