"""Environment of the vehicle: ocean currents in {G} and external wrenches (SPEC §2).

A current is a callable ``current(t) -> (V_c, V̇_c)`` returning its velocity in {G} (m/s, NED) and
its time derivative, which the plant needs for the relative-velocity formulation. A wrench is a
callable ``wrench(t, eta, nu) -> tau_ext`` (6,) in {B}.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError

__all__ = [
    "ConstantCurrent",
    "ConstantWrench",
    "Current",
    "Environment",
    "GaussMarkovCurrent",
    "TimeVaryingCurrent",
    "Wrench",
    "current_from_speed_direction",
]

Array = NDArray[np.float64]
Current = Callable[[float], tuple[Array, Array]]
Wrench = Callable[[float, Array, Array], ArrayLike]


def current_from_speed_direction(speed: float, beta: float, alpha: float = 0.0) -> Array:
    """Current velocity in {G} from speed, horizontal direction β_c and vertical angle α_c.

    Fossen (2021, eq. 8.38): V_c = V [cos α cos β, cos α sin β, sin α], z down.

    Parameters
    ----------
    speed : float
        Current speed V_c (m/s).
    beta : float
        Direction in the horizontal plane, from x_G towards y_G (rad).
    alpha : float
        Angle below the horizontal plane (rad), positive downwards (default 0: horizontal).

    Returns
    -------
    ndarray, shape (3,)
        The current velocity v_c in {G} (north, east, down; m/s), of norm ``abs(speed)``.
    """
    ca = math.cos(alpha)
    return speed * np.array([ca * math.cos(beta), ca * math.sin(beta), math.sin(alpha)])


@dataclass(frozen=True)
class ConstantCurrent:
    """Constant, irrotational current.

    Parameters
    ----------
    velocity : array_like, shape (3,)
        Current velocity in {G} (m/s).
    """

    velocity: Array
    #: How the plant's row holds it (:func:`vfoadr.core.rigid_body.pack`): its ``velocity``.
    packed_as: ClassVar[str] = "constant"

    def __post_init__(self) -> None:
        v = np.array(self.velocity, dtype=float)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ParameterError(
                "current.velocity", f"must be 3 finite numbers, got {self.velocity!r}"
            )
        v.setflags(write=False)
        object.__setattr__(self, "velocity", v)

    def __call__(self, t: float) -> tuple[Array, Array]:
        """Velocity and acceleration at time ``t``."""
        return self.velocity, np.zeros(3)


@dataclass(frozen=True)
class TimeVaryingCurrent:
    """A current given by a user function of time.

    Parameters
    ----------
    velocity : callable
        ``velocity(t) -> (3,)`` in {G} (m/s).
    acceleration : callable, optional
        ``acceleration(t) -> (3,)``, the exact time derivative; if omitted a central difference with
        step ``dt`` is used (the plant's, not the controller's, side of the loop).
    dt : float
        Difference step (s) when ``acceleration`` is omitted.
    """

    velocity: Callable[[float], ArrayLike]
    acceleration: Callable[[float], ArrayLike] | None = None
    dt: float = 1e-4

    def __call__(self, t: float) -> tuple[Array, Array]:
        """Velocity and acceleration at time ``t``."""
        v = np.asarray(self.velocity(t), dtype=float)
        if self.acceleration is not None:
            a = np.asarray(self.acceleration(t), dtype=float)
        else:
            a = (
                np.asarray(self.velocity(t + self.dt), dtype=float)
                - np.asarray(self.velocity(t - self.dt), dtype=float)
            ) / (2.0 * self.dt)
        return v, a


#: Most samples of a Gauss-Markov current (each drawn in Python: a few seconds at most).
MAX_CURRENT_SAMPLES = 2_000_000


@dataclass(frozen=True)
class GaussMarkovCurrent:
    """Current whose speed is a first-order Gauss-Markov process (Fossen 2021, §10.3.1).

    V̇_c + μ (V_c − V_mean) = w, w white noise of intensity σ²; the direction angles may follow
    random walks. The process is drawn once on a grid of step ``dt`` over ``duration`` from
    ``seed`` and linearly interpolated, so the plant integrator sees a deterministic, continuous
    function (and the run is reproducible). After ``duration`` the last value is held.

    Parameters
    ----------
    mean_speed : float
        Mean speed (m/s).
    mu : float
        Inverse time constant of the process (1/s), >= 0.
    sigma : float
        Noise intensity (m/s/√s), >= 0.
    beta : float
        Initial horizontal direction (rad).
    alpha : float
        Initial vertical angle (rad).
    direction_sigma : float
        Random-walk intensity of both direction angles (rad/√s).
    speed_range : tuple of float
        Speed is clipped to this interval (m/s).
    duration : float
        Time span drawn (s).
    dt : float
        Grid step (s).
    seed : int or None
        Seed of ``numpy.random.default_rng``.
    """

    mean_speed: float
    mu: float = 0.1
    sigma: float = 0.01
    beta: float = 0.0
    alpha: float = 0.0
    direction_sigma: float = 0.0
    speed_range: tuple[float, float] = (0.0, math.inf)
    duration: float = 100.0
    dt: float = 0.1
    seed: int | None = 0
    _grid: Array = field(init=False, repr=False, compare=False)
    #: How the plant's row holds it (:func:`vfoadr.core.rigid_body.pack`): ``samples`` every ``dt``.
    packed_as: ClassVar[str] = "grid"

    def __post_init__(self) -> None:
        for name in ("mu", "sigma", "direction_sigma"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"current.{name}", f"must be finite and >= 0, got {v!r}")
        for name in ("duration", "dt"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"current.{name}", f"must be finite and > 0, got {v!r}")
        lo, hi = self.speed_range
        if not lo <= hi or lo < 0:
            raise ParameterError(
                "current.speed_range", f"need 0 <= low <= high, got {self.speed_range}"
            )
        n = math.ceil(self.duration / self.dt) + 1
        if n > MAX_CURRENT_SAMPLES:
            raise ParameterError(
                "current.dt",
                f"{self.duration:g} s in steps of {self.dt:g} s is {n:.3g} samples, more than "
                f"{MAX_CURRENT_SAMPLES:.0e}; raise dt",
            )
        rng = np.random.default_rng(self.seed)
        speed = np.empty(n)
        beta = np.empty(n)
        alpha = np.empty(n)
        speed[0] = min(max(self.mean_speed, lo), hi)
        beta[0], alpha[0] = self.beta, self.alpha
        sq = math.sqrt(self.dt)
        noise = rng.standard_normal((n - 1, 3))
        for k in range(n - 1):
            # Euler-Maruyama of the Gauss-Markov model; clipping is Fossen's saturating integrator.
            s = (
                speed[k]
                + self.dt * (-self.mu * (speed[k] - self.mean_speed))
                + self.sigma * sq * noise[k, 0]
            )
            speed[k + 1] = min(max(s, lo), hi)
            beta[k + 1] = beta[k] + self.direction_sigma * sq * noise[k, 1]
            alpha[k + 1] = alpha[k] + self.direction_sigma * sq * noise[k, 2]
        ca = np.cos(alpha)
        grid = np.stack(
            [speed * ca * np.cos(beta), speed * ca * np.sin(beta), speed * np.sin(alpha)], 1
        )
        grid.setflags(write=False)
        object.__setattr__(self, "_grid", grid)

    @property
    def samples(self) -> Array:
        """The drawn velocity samples on the grid (n, 3), in {G}."""
        return self._grid

    def __call__(self, t: float) -> tuple[Array, Array]:
        """Velocity and acceleration (slope of the current grid segment) at time ``t``."""
        n = self._grid.shape[0]
        x = max(t, 0.0) / self.dt
        k = int(x)
        if k >= n - 1:
            return self._grid[-1], np.zeros(3)
        frac = x - k
        v0, v1 = self._grid[k], self._grid[k + 1]
        return v0 + frac * (v1 - v0), (v1 - v0) / self.dt


@dataclass(frozen=True)
class ConstantWrench:
    """A constant external force and moment in {B}.

    Parameters
    ----------
    wrench : array_like, shape (6,)
        [X, Y, Z, K, M, N] (N, N m).
    """

    wrench: Array
    #: How the plant's row holds it (:func:`vfoadr.core.rigid_body.pack`): its ``wrench``.
    packed_as: ClassVar[str] = "constant"

    def __post_init__(self) -> None:
        w = np.array(self.wrench, dtype=float)
        if w.shape != (6,) or not np.all(np.isfinite(w)):
            raise ParameterError("wrench", f"must be 6 finite numbers, got {self.wrench!r}")
        w.setflags(write=False)
        object.__setattr__(self, "wrench", w)

    def __call__(self, t: float, eta: Array, nu: Array) -> Array:
        """The wrench (independent of time and state)."""
        return self.wrench


@dataclass(frozen=True)
class Environment:
    """Disturbances acting on the vehicle.

    Parameters
    ----------
    current : callable, optional
        ``current(t) -> (V_c, V̇_c)`` in {G}; see :class:`ConstantCurrent`,
        :class:`TimeVaryingCurrent`, :class:`GaussMarkovCurrent`.
    wrench : callable, optional
        ``wrench(t, eta, nu) -> (6,)`` external force and moment in {B} (N, N m).
    waves : WaveLoads, optional
        A sea acting on the hull (:class:`vfoadr.waves.WaveLoads`; a vehicle with a
        ``spheroid``).
    """

    current: Current | None = None
    wrench: Wrench | None = None
    # a vfoadr.waves.WaveLoads (a sibling layer: named by what it declares, packed_as "waves")
    waves: Any = None
