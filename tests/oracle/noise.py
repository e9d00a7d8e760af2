"""Oracle: measurement model of η: white noise, bias and wrapped yaw, reproducible per sample.

The noise of sample k on axis i is a pure function of (seed, k, i): a splitmix64 hash gives two
uniforms and Box-Muller a standard normal. The same arithmetic runs in the compiled engine
(:func:`vfoadr.engine._kernel.normal_at`), so a run draws the same noise whatever the engine,
the executor or the order in which runs are computed.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["measure", "normal_at", "splitmix64"]

Array = NDArray[np.float64]
_MASK = (1 << 64) - 1
_C_SEED = 0x9E3779B97F4A7C15
_C_K = 0xBF58476D1CE4E5B9
_C_I = 0x94D049BB133111EB


def splitmix64(x: int) -> int:
    """The splitmix64 finaliser of a 64-bit integer (Steele, Lea & Flood 2014).

    Parameters
    ----------
    x : int
        Input, taken modulo 2⁶⁴.

    Returns
    -------
    int
        A well-mixed 64-bit integer.
    """
    z = (x + 0x9E3779B97F4A7C15) & _MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return z ^ (z >> 31)


def normal_at(seed: int, k: int, i: int) -> float:
    """Standard normal number of sample k, axis i, stream ``seed`` (counter-based).

    Parameters
    ----------
    seed : int
        Stream, 0 <= seed < 2⁵³.
    k : int
        Sample index.
    i : int
        Axis index.

    Returns
    -------
    float
    """
    s = (seed * _C_SEED + k * _C_K + i * _C_I) & _MASK
    a = splitmix64(s)
    b = splitmix64(a)
    u1 = ((a >> 11) + 0.5) * (1.0 / 9007199254740992.0)
    u2 = (b >> 11) * (1.0 / 9007199254740992.0)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


def measure(std, bias, seed: int, wrap_yaw: bool, k: int, eta) -> np.ndarray:
    """η measured at sample k: bias, counter-based white noise, optionally wrapped yaw."""
    out = np.array(eta, dtype=float) + np.asarray(bias, dtype=float)
    for i in range(6):
        if std[i] > 0.0:
            out[i] += std[i] * normal_at(int(seed), k, i)
    if wrap_yaw:
        out[5] = (out[5] + math.pi) % (2.0 * math.pi) - math.pi
    return out
