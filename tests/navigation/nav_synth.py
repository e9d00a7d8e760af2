"""Synthetic truth and raw sensor blocks for the navigation filter's tests.

The truth is closed-form motion: position p(t) in NED with its derivatives, ZYX Euler angles
Θ(t) with their rates; the rotation comes from scipy (independent of the filter's quaternion
code), the body rate from ω = T(Θ)⁻¹ Θ̇, the specific force from f = Rᵀ (p̈ − (0, 0, g)). The
measured vector of each step is built by hand as :mod:`vfoadr.core.measured` lays it out, the
raw blocks written as a sensor suite writes them (ON, FRESH at a sample's arrival, AGE =
(k − k_s) h, the held sample).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from vfoadr.core import nav_eskf as nav
from vfoadr.core._jit import JIT
from vfoadr.core.measured import AGE, FRESH, N_MEASURED, ON, Y, raw_block

G = 9.81


@dataclass
class Motion:
    """Closed-form motion: callables of t (arrays) giving p, ṗ, p̈ (n, 3) and Θ, Θ̇ (n, 3)."""

    pos: Callable[[np.ndarray], np.ndarray]
    vel: Callable[[np.ndarray], np.ndarray]
    acc: Callable[[np.ndarray], np.ndarray]
    ang: Callable[[np.ndarray], np.ndarray]
    angd: Callable[[np.ndarray], np.ndarray]

    def rot(self, t: np.ndarray) -> np.ndarray:
        """R (n, 3, 3), body → NED, R = Rz(ψ) Ry(θ) Rx(φ)."""
        a = self.ang(t)
        return Rotation.from_euler("ZYX", a[:, ::-1]).as_matrix()

    def omega(self, t: np.ndarray) -> np.ndarray:
        """Body rate ω = T(Θ)⁻¹ Θ̇ (n, 3)."""
        a, d = self.ang(t), self.angd(t)
        f, th = a[:, 0], a[:, 1]
        return np.stack(
            [
                d[:, 0] - np.sin(th) * d[:, 2],
                np.cos(f) * d[:, 1] + np.cos(th) * np.sin(f) * d[:, 2],
                -np.sin(f) * d[:, 1] + np.cos(th) * np.cos(f) * d[:, 2],
            ],
            axis=1,
        )

    def specific_force(self, t: np.ndarray) -> np.ndarray:
        """f = Rᵀ (p̈ − (0, 0, g)) in body axes (n, 3)."""
        a = self.acc(t) - np.array([0.0, 0.0, G])
        return np.einsum("nji,nj->ni", self.rot(t), a)

    def body_velocity(self, t: np.ndarray) -> np.ndarray:
        return np.einsum("nji,nj->ni", self.rot(t), self.vel(t))


def gentle(scale: float = 1.0) -> Motion:
    """A slow helix-like path with rolling, pitching and turning (accelerations ~0.1 m/s²)."""
    A, w, c = 8.0, 0.12 * scale, 0.1

    def pos(t: np.ndarray) -> np.ndarray:
        return np.stack([A * np.sin(w * t), A * (1.0 - np.cos(w * t)), c * t], axis=1)

    def vel(t: np.ndarray) -> np.ndarray:
        return np.stack([A * w * np.cos(w * t), A * w * np.sin(w * t), c + 0 * t], axis=1)

    def acc(t: np.ndarray) -> np.ndarray:
        return np.stack([-A * w * w * np.sin(w * t), A * w * w * np.cos(w * t), 0 * t], axis=1)

    def ang(t: np.ndarray) -> np.ndarray:
        return np.stack(
            [0.08 * np.sin(0.5 * t), 0.05 * np.sin(0.7 * t) + 0.02, 0.3 + w * t], axis=1
        )

    def angd(t: np.ndarray) -> np.ndarray:
        return np.stack([0.04 * np.cos(0.5 * t), 0.035 * np.cos(0.7 * t), w + 0 * t], axis=1)

    return Motion(pos, vel, acc, ang, angd)


def static(p0: tuple[float, float, float] = (1.0, -2.0, 3.0), att=(0.0, 0.0, 0.0)) -> Motion:
    """At rest at p0 with a constant attitude."""
    pv, av = np.array(p0, float), np.array(att, float)

    def const(v: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
        return lambda t: np.tile(v, (len(t), 1))

    z = np.zeros(3)
    return Motion(const(pv), const(z), const(z), const(av), const(z))


@dataclass
class Channel:
    """A synthetic raw channel: every N steps, D steps late, white std, dropout probability."""

    every: int = 1
    delay: int = 0
    std: np.ndarray | float = 0.0
    dropout: float = 0.0
    bias: np.ndarray | float = 0.0


@dataclass
class Imu:
    every: int = 1
    gyro_std: float = 0.0
    accel_std: float = 0.0
    gyro_bias: np.ndarray = field(default_factory=lambda: np.zeros(3))
    accel_bias: np.ndarray = field(default_factory=lambda: np.zeros(3))
    gyro_drift: float = 0.0
    accel_drift: float = 0.0


@dataclass
class Run:
    """What a run of the filter produced, per step."""

    t: np.ndarray
    head: np.ndarray  # (n, 16): what the controller reads
    pos: np.ndarray  # true p (n, 3)
    vel: np.ndarray  # true v, NED
    rot: np.ndarray  # true R (n, 3, 3)
    quat: np.ndarray  # filter's q̂ (n, 4)
    est_pos: np.ndarray
    est_vel: np.ndarray
    cov: np.ndarray  # (n, 15, 15) after the step: the estimated states' block
    cov_full: np.ndarray  # (n, NT, NT): with the consider states (SPEC §18.9)
    logged: np.ndarray  # (n, LOGGED)
    ns: np.ndarray  # final state


def quat_err(qhat: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """Body-axes attitude error δθ with R_true = R̂ exp([δθ]×) (n, 3), via scipy."""
    rh = Rotation.from_quat(np.column_stack([qhat[:, 1:], qhat[:, :1]]))
    return (rh.inv() * Rotation.from_matrix(rot)).as_rotvec()


def _drive(P, M, h, ns, head, cov, xs, logged):  # type: ignore[no-untyped-def]
    """init/step/log of the filter over the rows of M (in place: each row's head is rewritten)."""
    lg = np.zeros(nav.LOGGED)
    for k in range(M.shape[0]):
        eta = M[k]
        if k == 0:
            nav.init(P, eta, ns)
        nav.step(P, k, k * h, eta, ns)
        for i in range(16):
            head[k, i] = eta[i]
        for i in range(nav.NT * nav.NT):
            cov[k, i] = ns[nav.S.COV + i]
        for i in range(16):
            xs[k, i] = ns[nav.S.POS + i]
        nav.log(P, ns, lg)
        for i in range(nav.LOGGED):
            logged[k, i] = lg[i]


# not cached: numba's cache of a caller does not notice a change in the filter it calls
if JIT:
    from numba import njit

    drive = njit(_drive)
else:
    drive = _drive


def _held(due: np.ndarray) -> np.ndarray:
    """Index of the last due step at or before each step."""
    idx = np.where(due, np.arange(due.size), 0)
    return np.maximum.accumulate(idx)


def measured(
    motion: Motion,
    n: int,
    h: float,
    channels: dict[str, Channel],
    imu: Imu | None = None,
    seed: int = 0,
    init_err: np.ndarray | None = None,
    midpoint_imu: bool = True,
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The measured vectors of steps 0..n (n + 1, N_MEASURED) and the truth.

    ``channels`` names the aiding and rate channels on (position, depth, attitude, dvl, gyro);
    ``imu`` the IMU block (None: off). The IMU sample of step k holds the truth at
    t_k − h/2 (the step's mean to second order) unless ``midpoint_imu`` is False.
    ``init_err`` (9: δp, δv (NED), δΘ) is added to the samples of step 0.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(n + 1) * h
    ks = np.arange(n + 1)
    pos, vel, ang = motion.pos(t), motion.vel(t), motion.ang(t)
    rot = motion.rot(t)
    vb = motion.body_velocity(t)
    om = motion.omega(t)
    truth = {"position": pos, "attitude": ang, "depth": pos[:, 2:3], "dvl": vb, "gyro": om}
    M = np.zeros((n + 1, N_MEASURED))
    M[:, 0:3], M[:, 3:6], M[:, 6:9], M[:, 9:12] = pos, ang, vb, om
    M[:, 12], M[:, 14] = 1.0, 1.0
    for name in ("position", "attitude", "depth", "dvl", "gyro"):
        if name not in channels:
            continue
        ch = channels[name]
        b = raw_block(name)
        due = ks % ch.every == 0
        if ch.dropout > 0:
            due &= (rng.random(n + 1) >= ch.dropout) | (ks == 0)
        src = truth[name][np.maximum(ks - ch.delay, 0)]
        y = src + ch.bias + np.broadcast_to(ch.std, src.shape[1:]) * rng.standard_normal(src.shape)
        if init_err is not None:
            y[0] += {
                "position": init_err[0:3],
                "depth": init_err[2:3],
                "attitude": init_err[6:9],
                "dvl": rot[0].T @ init_err[3:6],
                "gyro": np.zeros(3),
            }[name]
        last = _held(due)
        M[:, b + ON] = 1.0
        M[:, b + FRESH] = due
        M[:, b + AGE] = (ks - (last - ch.delay)) * h
        M[:, b + Y : b + Y + y.shape[1]] = y[last]
    if imu is not None:
        tm = np.maximum(t - 0.5 * h, 0.0) if midpoint_imu else t
        om_m, f_m = motion.omega(tm), motion.specific_force(tm)
        inc = np.sqrt(h) * rng.standard_normal((n + 1, 6))
        inc[0] = 0.0
        gb = np.asarray(imu.gyro_bias, float) + imu.gyro_drift * np.cumsum(inc[:, :3], axis=0)
        ab = np.asarray(imu.accel_bias, float) + imu.accel_drift * np.cumsum(inc[:, 3:], axis=0)
        due = ks % imu.every == 0
        last = _held(due)
        w = om_m + gb + imu.gyro_std * rng.standard_normal((n + 1, 3))
        f = f_m + ab + imu.accel_std * rng.standard_normal((n + 1, 3))
        b = raw_block("imu")
        M[:, b + ON] = 1.0
        M[:, b + FRESH] = due
        M[:, b + AGE] = (ks - last) * h
        M[:, b + Y : b + Y + 3] = w[last]
        M[:, b + Y + 3 : b + Y + 6] = f[last]
        truth["gyro_bias"], truth["accel_bias"] = gb, ab
    truth.update(t=t, vel=vel, rot=rot)
    return M, truth


def run(params: np.ndarray, M: np.ndarray, truth: dict[str, np.ndarray], h: float) -> Run:
    """Drive the filter's init/step/log kernels over the measured vectors M."""
    n1 = M.shape[0]
    ns = np.zeros(nav.STATE.size)
    head = np.zeros((n1, 16))
    cov = np.zeros((n1, nav.NT * nav.NT))
    xs = np.zeros((n1, 16))
    logged = np.zeros((n1, nav.LOGGED))
    drive(params, M.copy(), h, ns, head, cov, xs, logged)
    return Run(
        truth["t"],
        head,
        truth["position"],
        truth["vel"],
        truth["rot"],
        xs[:, 6:10],
        xs[:, 0:3],
        xs[:, 3:6],
        cov.reshape(n1, nav.NT, nav.NT)[:, : nav.N, : nav.N],
        cov.reshape(n1, nav.NT, nav.NT),
        logged,
        ns,
    )


def set_cov(ns: np.ndarray, P: np.ndarray) -> None:
    """ns's covariance ← P (n × n, n ≤ NT), the rest 0 (the stored matrix has row stride NT)."""
    full = np.zeros((nav.NT, nav.NT))
    full[: P.shape[0], : P.shape[1]] = P
    ns[nav.S.COV : nav.S.COV + nav.NT * nav.NT] = full.ravel()


def get_cov(ns: np.ndarray, n: int = nav.N) -> np.ndarray:
    """The first n rows and columns of ns's covariance."""
    full = ns[nav.S.COV : nav.S.COV + nav.NT * nav.NT].reshape(nav.NT, nav.NT)
    return full[:n, :n].copy()


def errors(r: Run) -> np.ndarray:
    """Estimation errors (δp, δv, δθ) against the truth (n, 9), δθ in body axes."""
    return np.column_stack([r.pos - r.est_pos, r.vel - r.est_vel, quat_err(r.quat, r.rot)])


def mixed_case() -> np.ndarray:
    """A short noisy run with every aiding channel, one late: head, covariance, logged (rows)."""
    from vfoadr.core.nav_eskf_params import NavFilter

    ch = {
        "position": Channel(every=50, delay=7, std=0.1),
        "attitude": Channel(every=5, std=0.01),
        "depth": Channel(every=10, std=0.01),
        "dvl": Channel(every=20, std=0.01),
    }
    M, tr = measured(gentle(), 300, 0.01, ch, Imu(gyro_std=1e-3, accel_std=1e-2), seed=5)
    r = run(nav.pack(NavFilter(h=0.01, cov_every=3, imu_period=0.01)), M, tr, 0.01)
    return np.column_stack([r.head, r.cov.reshape(len(r.t), -1), r.logged])
