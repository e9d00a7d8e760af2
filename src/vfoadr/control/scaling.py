"""Command scaling of ν̄_c = [u_c, q_c, r_c] (SPEC §5.1; the paper's reference [22], reconstructed).

The whole command is divided by one factor s >= 1, like a time scaling, so its direction (and so
the VFO's orienting geometry) is kept while velocity and acceleration limits are met:

    s = max{1, maxᵢ |ν̄_c,i| / ν_max,i, maxᵢ √(|ν̄̇_f,i| / a_max,i)},

with ν̄̇_f a first-order low-pass (T_f) of the backward difference of the unscaled command. The
scaling itself is part of the compiled step, :func:`vfoadr.core.vfo_adr.step`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["CommandScaling"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CommandScaling:
    """Limits of the command scaling.

    Parameters
    ----------
    nu_max : tuple of 3 floats
        Velocity limits of [u_c, q_c, r_c] (m/s, rad/s, rad/s), > 0.
    a_max : tuple of 3 floats or None
        Acceleration limits (m/s², rad/s², rad/s²), > 0; ``None`` for velocity-only scaling.
    T_f : float
        Time constant of the derivative filter (s).
    """

    nu_max: tuple[float, float, float] = (0.3, 1.0, 1.0)
    a_max: tuple[float, float, float] | None = (0.2, 0.5, 0.5)
    T_f: float = 0.05
