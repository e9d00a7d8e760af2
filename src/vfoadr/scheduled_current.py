"""A current whose speed and direction change by first-order steps (MSS ``SIMremus100.m``).

V_c(t) = V₀ until t_V, then V_f + (V₀ − V_f) e^{−ω_V (t − t_V)}; likewise the direction β_c with
its own switch time and rate; a constant vertical speed w_c (positive down). In {G}:
V_c = [V cos β, V sin β, w_c], with the exact time derivative. MSS ``CRAFT/AUV/SIMremus100.m``
(commit 736a3d1) updates V ← e^{−hω}V + (1 − e^{−hω})V_f each step, the exact sampling of
this curve; its small random walks on V and β are left out (this current is deterministic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .errors import ParameterError

__all__ = ["FirstOrderStep", "ScheduledCurrent"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FirstOrderStep:
    """A first-order change of a value: held until ``t_switch``, then towards ``final``.

    Parameters
    ----------
    t_switch : float
        Switch time (s), >= 0.
    final : float
        Value approached after it.
    omega : float
        Rate of the approach (1/s), > 0.
    """

    t_switch: float
    final: float
    omega: float

    def __post_init__(self) -> None:
        for name in ("t_switch", "final", "omega"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v)):
                raise ParameterError(f"current.{name}", f"must be a finite number, got {v!r}")
        if self.t_switch < 0:
            raise ParameterError("current.t_switch", f"must be >= 0 s, got {self.t_switch!r}")
        if not self.omega > 0:
            raise ParameterError("current.omega", f"must be > 0 1/s, got {self.omega!r}")

    def at(self, t: float, start: float) -> tuple[float, float]:
        """Value and its time derivative at ``t``, starting from ``start``.

        Parameters
        ----------
        t : float
            Time (s).
        start : float
            The value held until ``t_switch`` (V₀ or β₀), in the value's unit.

        Returns
        -------
        tuple of float
            ``(value, d value / dt)``: ``(start, 0)`` up to ``t_switch``, then
            ``final + (start - final) exp(-omega (t - t_switch))`` and its exact derivative
            (unit of the value per s).
        """
        if t <= self.t_switch:
            return start, 0.0
        e = math.exp(-self.omega * (t - self.t_switch))
        return self.final + (start - self.final) * e, -self.omega * (start - self.final) * e


@dataclass(frozen=True)
class ScheduledCurrent:
    """Horizontal current of scheduled speed and direction, plus a vertical speed.

    Parameters
    ----------
    speed : float
        Initial horizontal speed V₀ (m/s).
    direction : float
        Initial direction β₀ (rad, from x_G towards y_G).
    vertical_speed : float
        w_c in {G} (m/s, positive down).
    speed_step, direction_step : FirstOrderStep, optional
        The scheduled changes (none: constant).
    """

    speed: float
    direction: float = 0.0
    vertical_speed: float = 0.0
    speed_step: FirstOrderStep | None = None
    direction_step: FirstOrderStep | None = None

    def __post_init__(self) -> None:
        for name in ("speed", "direction", "vertical_speed"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v)):
                raise ParameterError(f"current.{name}", f"must be a finite number, got {v!r}")

    def __call__(self, t: float) -> tuple[Array, Array]:
        """Velocity and acceleration in {G} at time ``t``."""
        V, dV = (self.speed, 0.0) if self.speed_step is None else self.speed_step.at(t, self.speed)
        b, db = (
            (self.direction, 0.0)
            if self.direction_step is None
            else self.direction_step.at(t, self.direction)
        )
        c, s = math.cos(b), math.sin(b)
        vel = np.array([V * c, V * s, self.vertical_speed])
        acc = np.array([dV * c - V * s * db, dV * s + V * c * db, 0.0])
        return vel, acc
