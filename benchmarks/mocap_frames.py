"""A motion-capture-like sensor of the core's contract, for ``noise_remedies.py`` (not a suite).

Frames at ``rate`` Hz (a frame is taken at step k when ⌊k h rate⌋ changes, so 120 Hz at 1 ms
alternates 8- and 9-step gaps), each the true η of ``delay`` steps earlier plus white noise
(``std`` per axis, stream ``seed``), held between frames. Sets the contract's flags:
``eta[12] = 1`` on a new frame, ``eta[13]`` = its age (delay · h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vfoadr.core._jit import kernel
from vfoadr.core.declare import check_fields, pack_fields, param, row_fields
from vfoadr.core.layout import Layout
from vfoadr.core.sensor import normal_at

MAX_DELAY = 31


@dataclass(frozen=True)
class FrameParams:
    """Frame rate, latency (steps), white noise per axis, seed, controller step."""

    rate: float = param(120.0, gt=0, unit="Hz", doc="frame rate")
    delay: float = param(6.0, ge=0, doc="latency in controller steps (at most 31)")
    std: tuple[float, ...] = param(
        (1.5e-4,) * 3 + (5e-4,) * 3, size=6, ge=0, unit="m, rad", doc="white noise of a frame"
    )
    seed: float = param(1.0, ge=0, doc="noise stream")
    h: float = param(1e-3, gt=0, unit="s", doc="controller step")

    def __post_init__(self) -> None:
        check_fields(self)


ROW = Layout("Frames", row_fields(FrameParams))
STATE = Layout("FramesState", [("HELD", 6), ("BUF", 6 * (MAX_DELAY + 1))])
R = ROW.at
S = STATE.at


@kernel
def init(P, x, ss):  # type: ignore[no-untyped-def]
    for j in range(MAX_DELAY + 1):
        for i in range(6):
            ss[S.BUF + 6 * j + i] = x[i]
    for i in range(6):
        ss[S.HELD + i] = x[i]


@kernel
def measure(P, k, t, x, ss, eta):  # type: ignore[no-untyped-def]
    d = int(P[R.DELAY])
    n = d + 1
    for i in range(6):
        ss[S.BUF + 6 * (k % n) + i] = x[i]
    c = P[R.H] * P[R.RATE]
    new = k == 0 or math.floor(k * c) != math.floor((k - 1) * c)
    if new:
        old = (k + 1) % n
        for i in range(6):
            ss[S.HELD + i] = ss[S.BUF + 6 * old + i]
            if P[R.STD + i] > 0.0:
                ss[S.HELD + i] += P[R.STD + i] * normal_at(int(P[R.SEED]), k, i)
    for i in range(6):
        eta[i] = ss[S.HELD + i]
    eta[12] = 1.0 if new else 0.0
    eta[13] = min(d, k) * P[R.H]


def pack(params: FrameParams | None) -> np.ndarray:
    P = ROW.zeros()
    pack_fields(params or FrameParams(), ROW, P)
    return P
