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
    A REMUS-class AUV: position from USBL acoustic fixes at 1 Hz, σ = 0.5 m per axis (a
    bearing error of 0.1° at a slant range of about 300 m: LinkQuest TrackLink tank test,
    bearing σ 0.10°, slant range σ 0.02 m; EvoLogics S2C R USBL < 0.1 % of slant range), a small
    constant bias (5 cm, −5 cm, 0: the residual alignment of a calibrated transceiver, about
    0.03° at 100 m), 0.2 s latency (acoustic travel at 300 m and processing), 10 % of fixes
    lost, no drift; depth from a pressure sensor at 10 Hz, σ = 2 cm; an AHRS at 100 Hz, σ = 0.5°
    roll and pitch, 1° heading (Xsens MTi static figures); a DVL at 5 Hz, σ = 1 cm/s (MSS
    aided-INS demo; HoloOcean and Gazebo DVL models give 2.6 cm/s and 2 mm/s), a bias of
    2 mm/s on u, v (0.1 % of 2 m/s: Nortek DVL1000 long-term accuracy ±0.1 % ±0.1 cm/s); rate
    gyros at 100 Hz, σ = 1 mrad/s (HoloOcean IMU 1.2 mrad/s at 200 Hz), a bias of 10 °/h
    (Xsens MTi-1 in-run bias stability) walking at 2 µrad/s/√s; a tactical IMU (``stim300``)
    at 250 Hz.
``mocap-imu``
    ``mocap`` and a consumer MEMS IMU (``bmi088``) at 1 kHz, for the airship.

IMUs (:data:`IMUS`, datasheet figures, turned into an :class:`ImuChannel` by
:func:`imu_from_datasheet`):

``stim300``
    Safran Sensonor STIM300 (datasheet TS1524 r9, 10 g accelerometers): gyro angular random
    walk 0.15 °/√h, bias instability 0.5 °/h, bias over static temperature 5 °/h (taken as the
    constant bias); accelerometer velocity random walk 0.06 m/s/√h, bias instability 0.05 mg,
    bias on/off repeatability 0.75 mg (the constant bias); sample rates 125-2000 Hz.
``bmi088``
    Bosch BMI088 (datasheet BST-BMI088-DS001, rev. 1.4): gyro noise density 0.014 °/s/√Hz,
    bias stability 2 °/h, zero-rate offset ±1 °/s (the constant bias); accelerometer noise
    density 175 µg/√Hz, zero-g offset ±20 mg (the constant bias); the datasheet gives no
    accelerometer bias instability: 0.1 mg, typical of consumer MEMS, is assumed.

Conversions (SPEC "Sensor models"): a density N (rad/√s from ARW in °/√h: N = ARW π/180/60;
m/s^1.5 from VRW in m/s/√h: N = VRW/60; a density per √Hz is the same number) gives the white
std per sample σ = N/√Δ at the sample period Δ = every · h; a bias instability B gives the
random-walk intensity q = B √(3/T_B), the walk whose Allan deviation K √(τ/3) equals B at the
averaging time T_B = 100 s (IEEE Std 952-1997, rate random walk; the datasheets' Allan minima lie
at 10²-10³ s, the shorter time the more pessimistic). Constant biases alternate in sign
(+, −, +) over the axes.

The numbers are representative of the sources (collected in the project's references), not a
calibration of a particular vehicle.
"""

from __future__ import annotations

import math
from typing import Any

from .core.sensor_suite_params import (
    CHANNELS,
    MAX_DELAY,
    ImuChannel,
    SensorChannel,
    SensorSuite,
)
from .errors import ParameterError

__all__ = [
    "CHANNELS",
    "IMUS",
    "MAX_DELAY",
    "SUITES",
    "ImuChannel",
    "SensorChannel",
    "SensorSuite",
    "builtin_suites",
    "channel_from_physical",
    "imu_from_datasheet",
    "suite",
]

_DEG = math.pi / 180.0
#: Standard gravity (m/s²), the unit of the datasheets' mg.
G0 = 9.80665
#: Averaging time (s) at which a bias instability is read off the Allan curve.
T_BIAS = 100.0
_SIGNS = (1.0, -1.0, 1.0)

#: Datasheet figures of the built-in IMUs (see the module docstring for the sources).
IMUS: dict[str, dict[str, float]] = {
    "stim300": {
        "rate": 250.0,
        "arw": 0.15,  # °/√h
        "gyro_bi": 0.5,  # °/h
        "gyro_bias": 5.0,  # °/h
        "vrw": 0.06,  # m/s/√h
        "accel_bi": 0.05,  # mg
        "accel_bias": 0.75,  # mg
    },
    "bmi088": {
        # the gyro's output data rate may be set to 100-2000 Hz, the accelerometer's to
        # 12.5-1600 Hz (datasheet §5): 1 kHz, the airship's control rate, so that the filter
        # integrates every sample over the step it covers (SPEC §18)
        "rate": 1000.0,
        "arw": 0.014 * 60.0,  # 0.014 °/s/√Hz = 0.84 °/√h
        "gyro_bi": 2.0,
        "gyro_bias": 3600.0,  # 1 °/s
        "vrw": 175e-6 * G0 * 60.0,  # 175 µg/√Hz = 0.103 m/s/√h
        "accel_bi": 0.1,
        "accel_bias": 20.0,
    },
}

#: Built-in suites: channel name → physical settings (rate Hz, latency s, std, bias, drift,
#: dropout; the IMU: the name of its datasheet in :data:`IMUS`). ``ideal`` has no channel.
_MOCAP: dict[str, dict[str, Any]] = {
    "position": {"rate": 120.0, "latency": 6e-3, "std": 1.5e-4},
    "attitude": {"rate": 120.0, "latency": 6e-3, "std": 5e-4},
}
SUITES: dict[str, dict[str, dict[str, Any]]] = {
    "ideal": {},
    "mocap": _MOCAP,
    "auv-nav": {
        "position": {
            "rate": 1.0,
            "latency": 0.2,
            "std": 0.5,
            "bias": (0.05, -0.05, 0.0),
            "dropout": 0.1,
        },
        "attitude": {"rate": 100.0, "std": (0.5 * _DEG, 0.5 * _DEG, 1.0 * _DEG)},
        "depth": {"rate": 10.0, "std": 0.02},
        "dvl": {"rate": 5.0, "std": 0.01, "bias": (0.002, -0.002, 0.0)},
        "gyro": {
            "rate": 100.0,
            "std": 1e-3,
            "bias": tuple(b * 10.0 * _DEG / 3600.0 for b in _SIGNS),
            "drift": 2e-6,
        },
        "imu": {"datasheet": "stim300"},
    },
    "mocap-imu": {**_MOCAP, "imu": {"datasheet": "bmi088"}},
}


def builtin_suites() -> tuple[str, ...]:
    """Names of the built-in sensor suites (``ideal`` first).

    Returns
    -------
    tuple of str
        The names :func:`suite` accepts, in catalogue order.
    """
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
        The channel with its period ``every`` and latency ``delay`` in steps of h.

    Raises
    ------
    ParameterError
        For h, rate or latency out of range, a latency of more than :data:`MAX_DELAY` steps,
        or a noise figure the channel refuses.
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


def imu_from_datasheet(
    h: float,
    *,
    rate: float,
    arw: float,
    vrw: float,
    gyro_bi: float = 0.0,
    accel_bi: float = 0.0,
    gyro_bias: float = 0.0,
    accel_bias: float = 0.0,
    latency: float = 0.0,
    dropout: float = 0.0,
    t_bias: float = T_BIAS,
    g: float = 9.81,
) -> ImuChannel:
    """An :class:`ImuChannel` from datasheet figures, counted in steps of h.

    Parameters
    ----------
    h : float
        Controller step (s).
    rate : float
        Sample rate (Hz): ``every = max(1, round(1 / (rate h)))``, Δ = every · h.
    arw : float
        Gyro angular random walk (°/√h); σ_g = (arw π/180/60) / √Δ (rad/s).
    vrw : float
        Accelerometer velocity random walk (m/s/√h); σ_a = (vrw/60) / √Δ (m/s²).
    gyro_bi, accel_bi : float
        Bias instabilities (°/h, mg); q = B √(3/t_bias) (rad/s/√s, m/s²/√s).
    gyro_bias, accel_bias : float
        Constant bias magnitudes (°/h, mg), signs (+, −, +) over the axes.
    latency, dropout : float
        As in :func:`channel_from_physical`.
    t_bias : float
        Averaging time (s) of the bias instability.
    g : float
        Gravity (m/s²).

    Returns
    -------
    ImuChannel
        Per-sample white-noise stds, constant biases and drift intensities per axis, in SI
        units (rad/s, m/s²), with the period and latency in steps of h.

    Raises
    ------
    ParameterError
        Naming the figure that is not finite or out of range.
    """
    for name, v in (("arw", arw), ("vrw", vrw), ("gyro_bi", gyro_bi), ("accel_bi", accel_bi)):
        if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
            raise ParameterError(name, f"must be a finite number >= 0, got {v!r}")
    if not (isinstance(t_bias, int | float) and math.isfinite(t_bias) and t_bias > 0):
        raise ParameterError("t_bias", f"must be > 0 s, got {t_bias!r}")
    timing = channel_from_physical(h, rate=rate, latency=latency, dropout=dropout)
    dt = timing.every * h
    walk = math.sqrt(3.0 / t_bias)

    def axes(v: float, signed: bool = False) -> tuple[float, ...]:
        return tuple(sg * v for sg in _SIGNS) if signed else (v, v, v)

    return ImuChannel(
        every=timing.every,
        delay=timing.delay,
        dropout=dropout,
        gyro_std=axes(arw * _DEG / 60.0 / math.sqrt(dt)),
        accel_std=axes(vrw / 60.0 / math.sqrt(dt)),
        gyro_bias=axes(gyro_bias * _DEG / 3600.0, signed=True),
        accel_bias=axes(accel_bias * 1e-3 * G0, signed=True),
        gyro_drift=axes(gyro_bi * _DEG / 3600.0 * walk),
        accel_drift=axes(accel_bi * 1e-3 * G0 * walk),
        g=g,
    )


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
        The suite's channels in steps of ``h`` (none for ``ideal``: exact measurement).

    Raises
    ------
    ParameterError
        For an unknown name or a setting that does not fit h.
    """
    if name not in SUITES:
        raise ParameterError(
            "sensors.suite", f"unknown suite {name!r}; choose from {', '.join(SUITES)}"
        )
    chans: dict[str, SensorChannel | ImuChannel] = {}
    for ch, phys in SUITES[name].items():
        try:
            if ch == "imu":
                chans[ch] = imu_from_datasheet(h, **IMUS[phys["datasheet"]])
            else:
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
