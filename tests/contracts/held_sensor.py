"""A toy sensor of the core's contract: η sampled every N steps, held, and delayed by D steps.

The kind of measurement a motion-capture system or an acoustic fix gives, in its simplest form:
sample-and-hold at a lower rate and a fixed latency, kept in the sensor's own state (a ring
buffer of the last D + 1 true configurations).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vfoadr.core._jit import kernel
from vfoadr.core.declare import check_fields, pack_fields, param, row_fields
from vfoadr.core.layout import Layout

MAX_DELAY = 16


@dataclass(frozen=True)
class HeldParams:
    """Sampling every ``every`` controller steps, ``delay`` steps late."""

    every: float = param(1.0, ge=1, doc="controller steps between samples")
    delay: float = param(0.0, ge=0, doc="latency in controller steps (at most 16)")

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
    if k % int(P[R.EVERY]) == 0:
        old = (k + 1) % n  # written d steps ago (the initial state before that)
        for i in range(6):
            ss[S.HELD + i] = ss[S.BUF + 6 * old + i]
    for i in range(6):
        eta[i] = ss[S.HELD + i]


def pack(params: HeldParams | None) -> np.ndarray:
    P = ROW.zeros()
    pack_fields(params or HeldParams(), ROW, P)
    return P
