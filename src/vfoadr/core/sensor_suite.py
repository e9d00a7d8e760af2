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

Raw blocks (:mod:`vfoadr.core.measured`): every channel that is on writes its block at every
step: ``ON`` = 1, ``FRESH`` = 1 at a step where a sample arrived (not lost), ``AGE`` =
(k − k_s) h, ``Y`` = the held sample (ψ wrapped with ``wrap_yaw``; axes a channel lacks 0). A
measured vector of only the head (16 entries) gets no blocks.

IMU (:class:`~vfoadr.core.sensor_suite_params.ImuChannel`): bias walks b_g, b_a like the drift
above, advanced at the IMU's due steps by q √(N h) w(k) (the same law at the samples); a sample
that arrives at step k with delay D carries the true state of j = k − D:
the means over the step j − 1 → j (an IMU's integrated output), ω = (ν_{j−1}[3:6] +
ν_j[3:6])/2 + β_g + b_g(k) + σ_g n, f = (ν_j[0:3] − ν_{j−1}[0:3])/h + the mean at both ends of
ω × ν[0:3] − R(Θ)ᵀ (0, 0, g), + β_a + b_a(k) + σ_a n (the true state before t = 0 the initial one,
so the first ν̇ term is 0). It writes only its raw block, never the head.

Flags of the measured vector: ``eta[12]`` = 1 when an η channel that is on (position, attitude,
depth) delivered a sample at this step, else 0 (1 at every step when no η channel is on);
``eta[13]`` = the age (s) of the oldest η value given, over the η channels that are on:
(k − k_s) h, where k_s = k_a − D_c is the step whose true state the held sample of arrival step
k_a carries (latency plus the steps since it arrived); ``eta[14]`` = 1 when a ν channel that is
on (DVL, gyro) delivered a sample at this step (0 at every step for a suite with a channel on
but no ν channel). Where no channel is on (ideal sensing) η and ν are exact at every step; in a
suite with any channel on, η axes of a channel that is off are exact, but the ν entries of a ν
channel that is off are 0, never the true ν the loop handed in (SPEC §19.1): the DVL's
``eta[6:9]``, the gyro's ``eta[9:12]``.

Every random number is a pure function of (seed, k, stream): n_c and w_c from
:func:`vfoadr.core.streams.normal_at` (streams 16 c + axis and 16 c + 4 + axis), u_c from the
splitmix64 hash (stream 16 c + 8); the IMU's from :data:`IMU_STREAM` = 80 on, as pairs of
:func:`normal_pair_at` (gyro axis i the first, accelerometer axis i the second of a pair): white
noise streams 80 + i, bias walks 86 + i, dropouts 92 (a uniform), so compiled, plain-Python and
batch runs draw the same samples.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ._jit import kernel
from .layout import Layout
from .measured import ACCEL, AGE, FRESH, N_MEASURED, ON, RAW_CHANNELS, SEA, Y, raw_block
from .sensor_suite_params import CHANNELS, MAX_DELAY, SensorSuite
from .streams import normal_at, splitmix64

__all__ = ["DEPENDS", "IMU_STREAM", "ROW", "STATE", "init", "measure", "pack", "uniform_at"]

#: Modules whose compiled code or constants this one uses (their sources join the cache key).
DEPENDS = ("vfoadr.core.sensor", "vfoadr.core.measured", "vfoadr.core.sensor_suite_params")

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
#: Length of the ring buffer of true states (x[0:12] per step): the IMU's acceleration at its
#: longest delay needs the state of step k − MAX_DELAY − 1.
N_BUF = MAX_DELAY + 2
#: Entries per step in the ring buffer: x[0:12], then the depth a pressure sensor sees (z plus
#: the incident wave's pressure head where a sea is on: the measured vector's SEA block).
BUF_W = 13
#: Where each channel reads its true value in one step of the ring buffer.
BUF_OFFSET = (0, 3, 12, 6, 9)
#: Raw block of each channel in the measured vector (the channels keep the blocks' order).
RAW_AT = tuple(raw_block(c) for c in CHANNELS)
RAW_IMU = raw_block("imu")
assert RAW_CHANNELS == (*CHANNELS, "imu")
#: IMU section of the row: on, every, delay, dropout, std (6: gyro, accel), bias (6), drift (6), g,
#: lever arm (3).
I_ON, I_EVERY, I_DELAY, I_DROP, I_STD, I_BIAS, I_DRIFT, I_G, I_LEVER = 0, 1, 2, 3, 4, 10, 16, 22, 23
I_SIZE = 26
#: IMU section of the state: held sample (6: ω, f), step whose true state it carries, drift (6).
J_HELD, J_KS, J_DRIFT = 0, 6, 7
J_SIZE = 13
#: First random stream of the IMU: white noise IMU_STREAM + i, bias walks IMU_STREAM + 6 + i (a
#: pair each: gyro axis i, accelerometer axis i), dropouts IMU_STREAM + 12 (the channels use
#: streams 0 to 72).
IMU_STREAM = 16 * N_CH

ROW = Layout(
    "SensorSuite",
    [("SEED", 1), ("WRAP_YAW", 1), ("H", 1), ("CH", N_CH * C_SIZE), ("IMU", I_SIZE)],
)
STATE = Layout("SensorSuiteState", [("CH", N_CH * S_SIZE), ("IMU", J_SIZE), ("BUF", BUF_W * N_BUF)])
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
def normal_pair_at(seed, k, i):  # type: ignore[no-untyped-def]
    """Two independent standard normals of step k, stream i: both Box-Muller branches.

    The first is :func:`~vfoadr.core.streams.normal_at` of the same (seed, k, i) (the cosine
    branch), the second the sine branch of the same two uniforms.
    """
    s = np.uint64(seed) * _U_A + np.uint64(k) * _U_B + np.uint64(i) * _U_C
    a = splitmix64(s)
    b = splitmix64(a)
    u1 = (float(a >> _U_S11) + 0.5) * (1.0 / 9007199254740992.0)
    u2 = float(b >> _U_S11) * (1.0 / 9007199254740992.0)
    r = math.sqrt(-2.0 * math.log(u1))
    return r * math.cos(2.0 * math.pi * u2), r * math.sin(2.0 * math.pi * u2)


@kernel
def wrap_pi(a):  # type: ignore[no-untyped-def]
    """An angle wrapped to [−π, π)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@kernel
def _imu_point(ss, o, g, out):  # type: ignore[no-untyped-def]
    """(ω, ω × v − R(Θ)ᵀ (0, 0, g)) of the true state at ``ss[o:o+12]`` into ``out[0:6]``."""
    u, v, w = ss[o + 6], ss[o + 7], ss[o + 8]
    p, q, r = ss[o + 9], ss[o + 10], ss[o + 11]
    sphi, cphi = math.sin(ss[o + 3]), math.cos(ss[o + 3])
    sth, cth = math.sin(ss[o + 4]), math.cos(ss[o + 4])
    out[0] = p
    out[1] = q
    out[2] = r
    out[3] = (q * w - r * v) + g * sth
    out[4] = (r * u - p * w) - g * cth * sphi
    out[5] = (p * v - q * u) - g * cth * cphi


@kernel
def imu_truth(ss, cur, prev, h, g, out, P, pb):  # type: ignore[no-untyped-def]
    """Exact (ω, f) over the step from the true states at ``ss[prev]`` to ``ss[cur]``.

    The means over the step, as an IMU's integrated (delta-angle, delta-velocity) output gives
    them: ω = (ω_prev + ω)/2, f = (v − v_prev)/h + the mean of ω × v − R(Θ)ᵀ (0, 0, g) at
    both ends (v = ν[0:3]), written into ``ss[out:out+6]``. A rate read at the end of the step
    instead would lead the attitude by ω h/2 in a filter that integrates it over the step.
    """
    a = np.empty(6)
    b = np.empty(6)
    _imu_point(ss, cur, g, a)
    _imu_point(ss, prev, g, b)
    for i in range(3):
        ss[out + i] = 0.5 * (a[i] + b[i])
        ss[out + 3 + i] = (ss[cur + 6 + i] - ss[prev + 6 + i]) / h + 0.5 * (a[3 + i] + b[3 + i])
    rx, ry, rz = P[pb + I_LEVER], P[pb + I_LEVER + 1], P[pb + I_LEVER + 2]
    if rx != 0.0 or ry != 0.0 or rz != 0.0:
        # an IMU at r off the origin: + ω̇ × r + ω × (ω × r), ω the step's mean rate, ω̇ its change
        wx, wy, wz = ss[out], ss[out + 1], ss[out + 2]
        dx = (ss[cur + 9] - ss[prev + 9]) / h
        dy = (ss[cur + 10] - ss[prev + 10]) / h
        dz = (ss[cur + 11] - ss[prev + 11]) / h
        cx, cy, cz = wy * rz - wz * ry, wz * rx - wx * rz, wx * ry - wy * rx
        ss[out + 3] += (dy * rz - dz * ry) + (wy * cz - wz * cy)
        ss[out + 4] += (dz * rx - dx * rz) + (wz * cx - wx * cz)
        ss[out + 5] += (dx * ry - dy * rx) + (wx * cy - wy * cx)


@kernel
def init(P, x, ss):  # type: ignore[no-untyped-def]
    """Fill the ring buffer with the initial state; hold the exact initial state, no drift."""
    for j in range(N_BUF):
        for i in range(12):
            ss[S.BUF + BUF_W * j + i] = x[i]
        ss[S.BUF + BUF_W * j + 12] = x[2]
    for c in range(N_CH):
        sb = S.CH + c * S_SIZE
        off = CH_OFFSET[c]
        for a in range(3):
            ss[sb + S_HELD + a] = x[off + a] if a < CH_AXES[c] else 0.0
            ss[sb + S_DRIFT + a] = 0.0
        ss[sb + S_KS] = 0.0
    g = P[R.IMU + I_G]
    imu_truth(ss, S.BUF, S.BUF, P[R.H], g, S.IMU + J_HELD, P, R.IMU)
    ss[S.IMU + J_KS] = 0.0
    for a in range(6):
        ss[S.IMU + J_DRIFT + a] = 0.0


@kernel
def due(k, every, p_drop, seed, stream):  # type: ignore[no-untyped-def]
    """Whether a sample arrives at step k: due (k % every = 0) and not lost (never at k = 0)."""
    if k % int(every) != 0:
        return False
    return k == 0 or p_drop == 0.0 or uniform_at(seed, k, stream) >= p_drop


@kernel
def measure_imu(P, k, ss, eta, seed, h, sqh, full):  # type: ignore[no-untyped-def]
    """The IMU channel: drift, sample (ω, f) with latency, dropouts; its raw block."""
    pb = R.IMU
    sb = S.IMU
    every = int(P[pb + I_EVERY])
    if k > 0 and k % every == 0:
        # the walks advance at the due steps only (the samples are all that sees them), by their
        # exact increment over every · h: the same law at the samples, a draw per sample
        sq = sqh * math.sqrt(every)
        for a in range(3):
            qg = P[pb + I_DRIFT + a]
            qa = P[pb + I_DRIFT + 3 + a]
            if qg > 0.0 or qa > 0.0:
                zg, za = normal_pair_at(seed, k, IMU_STREAM + 6 + a)
                ss[sb + J_DRIFT + a] += qg * sq * zg
                ss[sb + J_DRIFT + 3 + a] += qa * sq * za
    new = due(k, P[pb + I_EVERY], P[pb + I_DROP], seed, IMU_STREAM + 12)
    if new:
        d = int(P[pb + I_DELAY])
        cur = S.BUF + BUF_W * ((k - d + N_BUF) % N_BUF)
        prev = S.BUF + BUF_W * ((k - d - 1 + N_BUF) % N_BUF)
        imu_truth(ss, cur, prev, h, P[pb + I_G], sb + J_HELD, P, pb)
        for a in range(6):
            ss[sb + J_HELD + a] += P[pb + I_BIAS + a] + ss[sb + J_DRIFT + a]
        for a in range(3):
            sg = P[pb + I_STD + a]
            sa = P[pb + I_STD + 3 + a]
            if sg > 0.0 or sa > 0.0:
                zg, za = normal_pair_at(seed, k, IMU_STREAM + a)
                ss[sb + J_HELD + a] += sg * zg
                ss[sb + J_HELD + 3 + a] += sa * za
        ss[sb + J_KS] = float(k - d)
    if full:
        eta[RAW_IMU + ON] = 1.0
        eta[RAW_IMU + FRESH] = 1.0 if new else 0.0
        eta[RAW_IMU + AGE] = (k - ss[sb + J_KS]) * h
        for a in range(6):
            eta[RAW_IMU + Y + a] = ss[sb + J_HELD + a]


@kernel
def measure(P, k, t, x, ss, eta):  # type: ignore[no-untyped-def]
    """The measured η (and ν, flags, raw blocks) of step k from the true state x (module doc)."""
    for i in range(6):
        eta[i] = x[i]  # exact where no channel is on (ν arrives exact from the loop)
    slot = k % N_BUF
    for i in range(12):
        ss[S.BUF + BUF_W * slot + i] = x[i]
    depth = x[2]
    if eta.shape[0] >= N_MEASURED and eta[SEA] != 0.0:
        depth += eta[SEA + 1]
    ss[S.BUF + BUF_W * slot + 12] = depth
    h = P[R.H]
    sqh = math.sqrt(h)
    seed = int(P[R.SEED])
    wrap = P[R.WRAP_YAW] != 0.0
    # a 16-entry vector (a face that passes only the head) gets no raw blocks
    full = eta.shape[0] >= N_MEASURED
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
        new = due(k, P[pb + C_EVERY], P[pb + C_DROP], seed, 16 * c + 8)
        if new:
            d = int(P[pb + C_DELAY])
            src = S.BUF + BUF_W * ((k - d + N_BUF) % N_BUF)
            for a in range(nax):
                y = ss[src + BUF_OFFSET[c] + a] + P[pb + C_BIAS + a] + ss[sb + S_DRIFT + a]
                sd = P[pb + C_STD + a]
                if sd > 0.0:
                    y += sd * normal_at(seed, k, 16 * c + a)
                ss[sb + S_HELD + a] = y
            ss[sb + S_KS] = float(k - d)
        for a in range(nax):
            eta[off + a] = ss[sb + S_HELD + a]
        c_age = (k - ss[sb + S_KS]) * h
        if full:
            rb = RAW_AT[c]
            eta[rb + ON] = 1.0
            eta[rb + FRESH] = 1.0 if new else 0.0
            eta[rb + AGE] = c_age
            for a in range(6):
                eta[rb + Y + a] = ss[sb + S_HELD + a] if a < nax else 0.0
            if c == 1 and wrap:
                eta[rb + Y + 2] = wrap_pi(eta[rb + Y + 2])
        if c < 3:
            eta_on = True
            eta_new = eta_new or new
            age = max(age, c_age)
        else:
            nu_on = True
            nu_new = nu_new or new
    if P[R.IMU + I_ON] != 0.0:
        measure_imu(P, k, ss, eta, seed, h, sqh, full)
    if eta_on:
        eta[12] = 1.0 if eta_new else 0.0
        eta[13] = age
    if nu_on:
        eta[14] = 1.0 if nu_new else 0.0
    if eta_on or nu_on or P[R.IMU + I_ON] != 0.0:
        # a real suite: the ν the loop handed in is the truth; what no channel measured is 0,
        # never the true ν (only a suite with no channel on, ideal sensing, passes it through)
        for c in range(3, N_CH):
            if P[R.CH + c * C_SIZE + C_ON] == 0.0:
                for a in range(3):
                    eta[CH_OFFSET[c] + a] = 0.0
        if not nu_on:
            eta[14] = 0.0
        if full:
            # nor the true acceleration the loop handed in (a navigation filter estimates it)
            for a in range(4):
                eta[ACCEL + a] = 0.0
    if wrap:
        eta[5] = wrap_pi(eta[5])


def pack(measurement: Any) -> NDArray[np.float64]:
    """The parameter row of a :class:`~vfoadr.core.sensor_suite_params.SensorSuite`.

    Parameters
    ----------
    measurement : SensorSuite or None
        None: every channel off (exact η and ν at every step).

    Returns
    -------
    ndarray, shape (ROW.size,)
        Every channel's settings in its sections of :data:`ROW`, with its on flag.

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
    imu = s.imu
    if imu is not None:
        pb = R.IMU
        P[pb + I_ON] = 1.0
        P[pb + I_EVERY] = imu.every
        P[pb + I_DELAY] = imu.delay
        P[pb + I_DROP] = imu.dropout
        P[pb + I_STD : pb + I_STD + 6] = np.concatenate([imu.gyro_std, imu.accel_std]) * s.scale
        P[pb + I_BIAS : pb + I_BIAS + 6] = np.concatenate([imu.gyro_bias, imu.accel_bias])
        drift = np.concatenate([imu.gyro_drift, imu.accel_drift])
        P[pb + I_DRIFT : pb + I_DRIFT + 6] = drift * s.scale
        P[pb + I_G] = imu.g
        P[pb + I_LEVER : pb + I_LEVER + 3] = imu.lever_arm
    return P
