"""Multi-channel sensor: rates, latency, noise, bias, drift, dropouts (SPEC "Sensor models").

A sensor module of the core's contract (:mod:`vfoadr.core.sensor`), selected with
``Components(sensor="vfoadr.core.sensor_suite")`` and parameterised by a
:class:`~vfoadr.core.sensor_suite_params.SensorSuite` (the case's ``measurement``). Built-in
suites (``mocap``, ``auv-nav``) are in :mod:`vfoadr.sensors`.

Per channel c (position, attitude, depth, DVL, gyro; see the parameter module) with every N_c,
delay D_c, white std σ_c, bias β_c, random-walk intensity q_c and dropout probability p_c, at
controller step k (t_k = k h):

- drift: b_c(0) = 0, b_c(k) = b_c(k−1) + q_c √h w_c(k) with w_c(k) standard normal (the exact
  discretisation of a Wiener process of intensity q_c: Var b_c(k) = q_c² k h);
- a sample is due when k % N_c = 0; it is lost when u_c(k) < p_c (never at k = 0), u_c(k)
  uniform on [0, 1); a sample that arrives is
  y_c = x_c(k − D_c) + β_c + b_c(k) + σ_c n_c(k), with the true state before t = 0 taken as
  the initial state;
- between arrivals (and on a lost sample) the last y_c is held.

Flags of the measured vector: ``eta[12]`` = 1 when an η channel that is on (position, attitude,
depth) delivered a sample at this step, else 0 (1 at every step when no η channel is on);
``eta[13]`` = the age (s) of the oldest η value given, over the η channels that are on:
(k − k_s) h, where k_s = k_a − D_c is the step whose true state the held sample of arrival step
k_a carries (latency plus the steps since it arrived); ``eta[14]`` = 1 when a ν channel that is
on (DVL, gyro) delivered a sample at this step. Channels that are off are exact at every step.

Every random number is a pure function of (seed, k, stream): n_c and w_c from
:func:`vfoadr.core.sensor.normal_at` (streams 16 c + axis and 16 c + 4 + axis), u_c from the
splitmix64 hash (stream 16 c + 8), so compiled, plain-Python and batch runs draw the same samples.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ._jit import kernel
from .layout import Layout
from .sensor import normal_at, splitmix64
from .sensor_suite_params import CHANNELS, MAX_DELAY, SensorSuite

__all__ = ["DEPENDS", "ROW", "STATE", "init", "measure", "pack", "uniform_at"]

#: Modules whose compiled code this one calls (their sources join the loop's cache key).
DEPENDS = ("vfoadr.core.sensor",)

N_CH = len(CHANNELS)
#: Per-channel section of the row: on, every, delay, std (3), bias (3), drift (3), dropout.
C_ON, C_EVERY, C_DELAY, C_STD, C_BIAS, C_DRIFT, C_DROP = 0, 1, 2, 3, 6, 9, 12
C_SIZE = 13
#: Per-channel section of the state: held sample (3), step whose true state it carries, drift (3).
S_HELD, S_KS, S_DRIFT = 0, 3, 4
S_SIZE = 7
#: Where each channel reads the true state and writes the measured vector, and its axes.
CH_OFFSET = (0, 3, 2, 6, 9)
CH_AXES = (3, 3, 1, 3, 3)
#: Length of the ring buffer of true states (x[0:12] per step).
N_BUF = MAX_DELAY + 1

ROW = Layout("SensorSuite", [("SEED", 1), ("WRAP_YAW", 1), ("H", 1), ("CH", N_CH * C_SIZE)])
STATE = Layout("SensorSuiteState", [("CH", N_CH * S_SIZE), ("BUF", 12 * N_BUF)])
R = ROW.at
S = STATE.at

# splitmix64 stream constants of the dropout draws (the same mixing as normal_at's)
_U_A = np.uint64(0x9E3779B97F4A7C15)
_U_B = np.uint64(0xBF58476D1CE4E5B9)
_U_C = np.uint64(0x94D049BB133111EB)
_U_S11 = np.uint64(11)


@kernel
def uniform_at(seed, k, i):  # type: ignore[no-untyped-def]
    """Uniform number on [0, 1) of step k, stream i, seed ``seed`` (splitmix64, 53 bits)."""
    s = np.uint64(seed) * _U_A + np.uint64(k) * _U_B + np.uint64(i) * _U_C
    return float(splitmix64(s) >> _U_S11) * (1.0 / 9007199254740992.0)


@kernel
def init(P, x, ss):  # type: ignore[no-untyped-def]
    """Fill the ring buffer with the initial state; hold the exact initial state, no drift."""
    for j in range(N_BUF):
        for i in range(12):
            ss[S.BUF + 12 * j + i] = x[i]
    for c in range(N_CH):
        sb = S.CH + c * S_SIZE
        off = CH_OFFSET[c]
        for a in range(3):
            ss[sb + S_HELD + a] = x[off + a] if a < CH_AXES[c] else 0.0
            ss[sb + S_DRIFT + a] = 0.0
        ss[sb + S_KS] = 0.0


@kernel
def measure(P, k, t, x, ss, eta):  # type: ignore[no-untyped-def]
    """The measured η (and ν, flags) of step k from the true state x (see the module docstring)."""
    for i in range(6):
        eta[i] = x[i]  # exact where no channel is on (ν arrives exact from the loop)
    slot = k % N_BUF
    for i in range(12):
        ss[S.BUF + 12 * slot + i] = x[i]
    h = P[R.H]
    sqh = math.sqrt(h)
    seed = int(P[R.SEED])
    eta_on = False
    eta_new = False
    age = 0.0
    nu_on = False
    nu_new = False
    for c in range(N_CH):
        pb = R.CH + c * C_SIZE
        if P[pb + C_ON] == 0.0:
            continue
        sb = S.CH + c * S_SIZE
        off = CH_OFFSET[c]
        nax = CH_AXES[c]
        if k > 0:
            for a in range(nax):
                q = P[pb + C_DRIFT + a]
                if q > 0.0:
                    ss[sb + S_DRIFT + a] += q * sqh * normal_at(seed, k, 16 * c + 4 + a)
        new = False
        if k % int(P[pb + C_EVERY]) == 0:
            p_drop = P[pb + C_DROP]
            if k == 0 or p_drop == 0.0 or uniform_at(seed, k, 16 * c + 8) >= p_drop:
                new = True
        if new:
            d = int(P[pb + C_DELAY])
            src = S.BUF + 12 * ((k - d + N_BUF) % N_BUF)
            for a in range(nax):
                y = ss[src + off + a] + P[pb + C_BIAS + a] + ss[sb + S_DRIFT + a]
                sd = P[pb + C_STD + a]
                if sd > 0.0:
                    y += sd * normal_at(seed, k, 16 * c + a)
                ss[sb + S_HELD + a] = y
            ss[sb + S_KS] = float(k - d)
        for a in range(nax):
            eta[off + a] = ss[sb + S_HELD + a]
        if c < 3:
            eta_on = True
            eta_new = eta_new or new
            age = max(age, (k - ss[sb + S_KS]) * h)
        else:
            nu_on = True
            nu_new = nu_new or new
    if eta_on:
        eta[12] = 1.0 if eta_new else 0.0
        eta[13] = age
    if nu_on:
        eta[14] = 1.0 if nu_new else 0.0
    if P[R.WRAP_YAW] != 0.0:
        eta[5] = (eta[5] + math.pi) % (2.0 * math.pi) - math.pi


def pack(measurement: Any) -> NDArray[np.float64]:
    """The parameter row of a :class:`~vfoadr.core.sensor_suite_params.SensorSuite`.

    Parameters
    ----------
    measurement : SensorSuite or None
        None: every channel off (exact η and ν at every step).

    Returns
    -------
    ndarray, shape (ROW.size,)

    Raises
    ------
    ParameterError
        For anything but a SensorSuite or None.
    """
    P = ROW.zeros()
    P[R.H] = 1e-3
    if measurement is None:
        return P
    if not isinstance(measurement, SensorSuite):
        raise ParameterError(
            "measurement",
            "the sensor suite takes a SensorSuite (vfoadr.sensors), "
            f"got {type(measurement).__name__}",
        )
    s = measurement
    P[R.SEED] = float(s.seed)
    P[R.WRAP_YAW] = 1.0 if s.wrap_yaw else 0.0
    P[R.H] = float(s.h)
    for c, name in enumerate(CHANNELS):
        ch = getattr(s, name)
        if ch is None:
            continue
        pb = R.CH + c * C_SIZE
        P[pb + C_ON] = 1.0
        P[pb + C_EVERY] = ch.every
        P[pb + C_DELAY] = ch.delay
        P[pb + C_STD : pb + C_STD + 3] = np.asarray(ch.std) * s.scale
        P[pb + C_BIAS : pb + C_BIAS + 3] = ch.bias
        P[pb + C_DRIFT : pb + C_DRIFT + 3] = np.asarray(ch.drift) * s.scale
        P[pb + C_DROP] = ch.dropout
    return P
