"""Metrics of the paper's Table 2 (SPEC §6), accumulated over every controller sample.

Window averages are means over the samples with t₁ < t_k <= t₂ of ‖e_p‖, ‖e_o‖, ``|e_φ|``,
``|e_θa|``, ``|e_ψa|``, ‖ν_c‖ and ‖u‖ (the applied Γτ), and of the speed along the path
v_path (:func:`path_speed`, :func:`add_speed`; not in the paper: it tells a path followed at
speed from a vehicle that has nearly stopped, whose path errors are small too); ultimate
bounds are the sup over
t ∈ [t₁, t₂] of ‖e_2π‖ = ‖[e_p; e_o]‖ and ‖e_p‖; Remark-8 freezes are counted, in all and after
t_off. The inputs are the common head of the controller's output (:mod:`vfoadr.core.outputs`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._jit import kernel
from .layout import Layout
from .outputs import COMMON

__all__ = [
    "ACC",
    "LABELS",
    "MAX_WINDOWS",
    "ROW",
    "add",
    "add_speed",
    "decode",
    "pack",
    "path_speed",
    "reset",
    "window_label",
]

#: Signal keys of the window averages, in accumulator order.
LABELS = ("e_p", "e_o", "e_phi", "e_theta_a", "e_psi_a", "nu_c", "tau")

#: Most averaging windows one run accumulates.
MAX_WINDOWS = 4

ROW = Layout(
    "Metrics",
    [("N_WIN", 1), ("WIN", 2 * MAX_WINDOWS), ("SUP", 2), ("T_OFF", 1), ("SIGMA", 1)],
)
#: Accumulator: 7 sums and a count per window, 2 sups, 2 freeze counts, the sums of v_path.
ACC = Layout(
    "MetricsAcc",
    [
        ("SUMS", 7 * MAX_WINDOWS),
        ("COUNTS", MAX_WINDOWS),
        ("SUP", 2),
        ("FREEZES", 2),
        ("SPEED", MAX_WINDOWS),
    ],
)
R = ROW.at
A = ACC.at
C = COMMON.at


@kernel
def reset(m):  # type: ignore[no-untyped-def]
    """Empty accumulator."""
    for i in range(m.shape[0]):
        m[i] = 0.0
    m[A.SUP] = -math.inf
    m[A.SUP + 1] = -math.inf


@kernel
def add(P, t, out, m):  # type: ignore[no-untyped-def]
    """Account for the sample at time t (``out``: a controller output, COMMON head)."""
    ep2 = out[C.E_P] * out[C.E_P] + out[C.E_P + 1] * out[C.E_P + 1]
    eo2 = (
        out[C.E_O] * out[C.E_O] + out[C.E_O + 1] * out[C.E_O + 1] + out[C.E_O + 2] * out[C.E_O + 2]
    )
    for wi in range(int(P[R.N_WIN])):
        if P[R.WIN + 2 * wi] < t <= P[R.WIN + 2 * wi + 1]:
            o = A.SUMS + 7 * wi
            m[o] += math.sqrt(ep2)
            m[o + 1] += math.sqrt(eo2)
            m[o + 2] += abs(out[C.E_O])
            m[o + 3] += abs(out[C.E_AUX])
            m[o + 4] += abs(out[C.E_AUX + 1])
            nn = 0.0
            tt = 0.0
            for i in range(6):
                nn += out[C.NU_C + i] * out[C.NU_C + i]
                tt += out[C.U + i] * out[C.U + i]
            m[o + 5] += math.sqrt(nn)
            m[o + 6] += math.sqrt(tt)
            m[A.COUNTS + wi] += 1.0
    if P[R.SUP] <= t <= P[R.SUP + 1]:
        m[A.SUP] = max(m[A.SUP], math.sqrt(ep2 + eo2))
        m[A.SUP + 1] = max(m[A.SUP + 1], math.sqrt(ep2))
    if out[C.FLAGS] != 0.0:
        m[A.FREEZES] += 1.0
        if t > P[R.T_OFF]:
            m[A.FREEZES + 1] += 1.0


@kernel
def path_speed(P, g, x):  # type: ignore[no-untyped-def]
    """The speed along the path of the state ``x`` = (η, ν), for :func:`add_speed`.

    v_path = σ t̂ᵀ R(Θ) v, t̂ = (∇s₁ × ∇s₂)/‖∇s₁ × ∇s₂‖ the unit tangent of the curve through the
    position (``g[2:5]``, ``g[5:8]``: the gradients there), σ the path's direction of motion,
    R(Θ) v the velocity over ground (NED). 0 where the gradients are parallel (no tangent).
    """
    w0 = g[3] * g[7] - g[4] * g[6]
    w1 = g[4] * g[5] - g[2] * g[7]
    w2 = g[2] * g[6] - g[3] * g[5]
    wn = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    if wn == 0.0:
        return 0.0
    cf, sf = math.cos(x[3]), math.sin(x[3])
    ct, st = math.cos(x[4]), math.sin(x[4])
    cp, sp = math.cos(x[5]), math.sin(x[5])
    u, vv, ww = x[6], x[7], x[8]
    # R(Θ) ν[0:3], ZYX (SPEC §1)
    n0 = cp * ct * u + (cp * st * sf - sp * cf) * vv + (cp * st * cf + sp * sf) * ww
    n1 = sp * ct * u + (sp * st * sf + cp * cf) * vv + (sp * st * cf - cp * sf) * ww
    n2 = -st * u + ct * sf * vv + ct * cf * ww
    return P[R.SIGMA] * (w0 * n0 + w1 * n1 + w2 * n2) / wn


@kernel
def add_speed(P, t, v, m):  # type: ignore[no-untyped-def]
    """Account for the speed along the path ``v`` (:func:`path_speed`) at time t.

    Call it with :func:`add`, which counts the samples of each window.
    """
    for wi in range(int(P[R.N_WIN])):
        if P[R.WIN + 2 * wi] < t <= P[R.WIN + 2 * wi + 1]:
            m[A.SPEED + wi] += v


def pack(windows: Any, t_off: float, sigma: float = 1.0) -> NDArray[np.float64]:
    """The metrics row of the averaging windows, the sup window and the freeze-count time.

    Parameters
    ----------
    windows : Windows
        1 to :data:`MAX_WINDOWS` averaging windows ``(t1, t2]`` and the sup window (s).
    t_off : float
        Freezes are counted separately after this time (s).
    sigma : float
        The path's direction of motion (±1): the sign of the speed along the path.

    Returns
    -------
    ndarray, shape (ROW.size,)
        The window count, the windows' bounds, the sup window, ``t_off`` and ``sigma``.

    Raises
    ------
    ParameterError
        For no averaging window or more than :data:`MAX_WINDOWS`.
    """
    P = ROW.zeros()
    avg = [(float(a), float(b)) for a, b in windows.averages]
    if not 0 < len(avg) <= MAX_WINDOWS:
        from ..errors import ParameterError

        raise ParameterError(
            "windows.averages", f"need 1 to {MAX_WINDOWS} averaging windows, got {len(avg)}"
        )
    P[R.N_WIN] = len(avg)
    for i, (a, b) in enumerate(avg):
        P[R.WIN + 2 * i] = a
        P[R.WIN + 2 * i + 1] = b
    ROW.put(P, "SUP", windows.sup)
    P[R.T_OFF] = t_off
    P[R.SIGMA] = sigma
    return P


def window_label(t1: float, t2: float) -> str:
    """Label ``"(t1, t2]"`` of an averaging window.

    Parameters
    ----------
    t1, t2 : float
        Start (excluded) and end (included) of the window (s).

    Returns
    -------
    str
        ``"(t1, t2]"`` with both times in ``%g`` format, e.g. ``"(40, 50]"``.
    """
    return f"({t1:g}, {t2:g}]"


def decode(m: NDArray[np.float64], windows: Any, speed: bool = True) -> dict[str, Any]:
    """The accumulator as the metrics dict of ``result.attrs["metrics"]`` (NaN where empty).

    Parameters
    ----------
    m : ndarray, shape (ACC.size,)
        The accumulator of a run: per window 7 sums and a count, 2 sups, 2 freeze counts.
    windows : Windows
        The windows the accumulator was packed with (:func:`pack`).
    speed : bool
        Whether the accumulator holds the speed along the path (:func:`add_speed`); False
        leaves ``v_path`` out of the window means (an accumulator fed without the path).

    Returns
    -------
    dict
        ``window_means`` (per window label, the mean of each of :data:`LABELS` and of
        ``v_path``, the speed along the path, m/s), ``sup``
        (``e_2pi``, ``e_p`` and its ``window`` label), ``freeze_count`` and
        ``freeze_after_t_off``.
    """
    means = {}
    for wi, (t1, t2) in enumerate(windows.averages):
        c = m[A.COUNTS + wi]
        o = A.SUMS + 7 * wi
        vals = m[o : o + 7] / c if c else np.full(7, math.nan)
        row = {k: float(v) for k, v in zip(LABELS, vals, strict=True)}
        if speed:
            row["v_path"] = float(m[A.SPEED + wi] / c) if c else math.nan
        means[window_label(t1, t2)] = row
    sup = [float(v) if v != -math.inf else math.nan for v in m[A.SUP : A.SUP + 2]]
    return {
        "window_means": means,
        "sup": {
            "e_2pi": sup[0],
            "e_p": sup[1],
            "window": window_label(*windows.sup).replace("(", "["),
        },
        "freeze_count": int(m[A.FREEZES]),
        "freeze_after_t_off": int(m[A.FREEZES + 1]),
    }
