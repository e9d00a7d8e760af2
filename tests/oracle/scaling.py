"""Command scaling of ν̄_c = [u_c, q_c, r_c] (SPEC §5.1; the paper's reference [22], reconstructed).

The whole command is divided by one factor s >= 1, like a time scaling, so its direction (and so
the VFO's orienting geometry) is kept while velocity and acceleration limits are met:

    s = max{1, maxᵢ |ν̄_c,i| / ν_max,i, maxᵢ √(|ν̄̇_f,i| / a_max,i)},

with ν̄̇_f a first-order low-pass (T_f) of the backward difference of the unscaled command.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["scale_command"]

Array = NDArray[np.float64]


def scale_command(
    nu_bar: Array,
    nu_bar_prev: Array,
    nu_bar_dot_f: Array,
    first: bool,
    h: float,
    cfg: object,
) -> tuple[Array, Array, float]:
    """Scale one command sample.

    Parameters
    ----------
    nu_bar : ndarray, shape (3,)
        Unscaled [u_c, q_c, r_c] of this step.
    nu_bar_prev : ndarray, shape (3,)
        Unscaled command of the previous step (ignored when ``first``).
    nu_bar_dot_f : ndarray, shape (3,)
        Filtered derivative of the previous step (ignored when ``first``).
    first : bool
        True on the first controller step: the filtered derivative starts at 0.
    h : float
        Step (s).
    cfg : CommandScaling
        Limits.

    Returns
    -------
    scaled : ndarray, shape (3,)
        ν̄_c / s.
    nu_bar_dot_f : ndarray, shape (3,)
        The updated filtered derivative (state for the next step).
    s : float
        The scaling factor.
    """
    if first:
        dot_f = np.zeros(3)
    else:
        # update the filter with the current unscaled command first, then use it (SPEC §5.2)
        dot_f = nu_bar_dot_f + (h / cfg.T_f) * ((nu_bar - nu_bar_prev) / h - nu_bar_dot_f)
    s = 1.0
    for i in range(3):
        s = max(s, abs(nu_bar[i]) / cfg.nu_max[i])
        if cfg.a_max is not None:
            s = max(s, math.sqrt(abs(dot_f[i]) / cfg.a_max[i]))
    return nu_bar / s, dot_f, s
