"""A toy sensor of the core's contract: η sampled every N steps, held, and delayed by D steps.

The kind of measurement a motion-capture system or an acoustic fix gives, in its simplest form:
sample-and-hold at a lower rate and a fixed latency, kept in the sensor's own state (a ring
buffer of the last D + 1 true configurations), optionally with white noise on each sample. It
sets the contract's flags: ``eta[12] = 1`` on the steps that take a new sample (0 while held)
and ``eta[13] = D h``, the age of the sample given.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vfoadr.core._jit import kernel
from vfoadr.core.declare import check_fields, pack_fields, param, row_fields
from vfoadr.core.layout import Layout
from vfoadr.core.sensor import normal_at

MAX_DELAY = 16


@dataclass(frozen=True)
class HeldParams:
    """Sampling every ``every`` controller steps, ``delay`` steps late, white noise ``std``."""

    every: float = param(1.0, ge=1, doc="controller steps between samples")
    delay: float = param(0.0, ge=0, doc="latency in controller steps (at most 16)")
    h: float = param(1e-3, gt=0, unit="s", doc="the controller step (for the age flag)")
    std: tuple[float, ...] = param((0.0,) * 6, size=6, ge=0, doc="white noise of a sample")
    seed: float = param(0.0, ge=0, doc="noise stream")

    def __post_init__(self) -> None:
        check_fields(self)


ROW = Layout("Held", row_fields(HeldParams))
STATE = Layout("HeldState", [("HELD", 6), ("BUF", 6 * (MAX_DELAY + 1))])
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
    slot = k % n
    for i in range(6):
        ss[S.BUF + 6 * slot + i] = x[i]
    new = k % int(P[R.EVERY]) == 0
    if new:
        old = (k + 1) % n  # written d steps ago (the initial state before that)
        for i in range(6):
            ss[S.HELD + i] = ss[S.BUF + 6 * old + i]
            if P[R.STD + i] > 0.0:
                ss[S.HELD + i] += P[R.STD + i] * normal_at(int(P[R.SEED]), k, i)
    for i in range(6):
        eta[i] = ss[S.HELD + i]
    eta[12] = 1.0 if new else 0.0
    # the age of a new sample (the first d samples are the initial state, younger than d h)
    eta[13] = min(d, k) * P[R.H]


def pack(params: HeldParams | None) -> np.ndarray:
    P = ROW.zeros()
    pack_fields(params or HeldParams(), ROW, P)
    return P
