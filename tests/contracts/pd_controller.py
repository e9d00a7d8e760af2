"""A toy controller of the core's contract: a PD law holding the origin, ignoring the path.

u = Γ ⊙ (−k_p η − k_d (η − η_prev) / h), in generalised coordinates, a deliberately simple law
that a test can recompute from the logged η.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vfoadr.core._jit import kernel
from vfoadr.core.declare import check_fields, pack_fields, param, row_fields
from vfoadr.core.layout import Layout
from vfoadr.core.outputs import extend


@dataclass(frozen=True)
class PdParams:
    """Gains of the toy PD controller."""

    h: float = param(1e-3, gt=0, unit="s", doc="sample time")
    k_p: float = param(1.0, gt=0, doc="proportional gain")
    k_d: float = param(2.0, ge=0, doc="derivative gain")

    def __post_init__(self) -> None:
        check_fields(self)


ROW = Layout("Pd", [*row_fields(PdParams), ("GAMMA", 6)])
STATE = Layout("PdState", [("ETA_PREV", 6), ("STARTED", 1)])
OUT = extend("PdOut", [("RATE", 6)])
LOGGED = OUT.size
SIGNALS = (
    ("tau", ("X", "Y", "Z", "K", "M", "N"), ("N",) * 3 + ("N m",) * 3, "applied command"),
    ("nu_c", ("u", "v", "w", "p", "q", "r"), ("m/s",) * 3 + ("rad/s",) * 3, "zero"),
    ("e_p", ("s1", "s2"), ("-", "-"), "path surfaces at the measured position"),
    ("e_o", ("a", "b", "c"), ("rad",) * 3, "zero"),
    ("e_aux", ("a", "b"), ("rad",) * 2, "zero"),
    ("flags", ("frozen", "scale"), ("-", "-"), "zero, one"),
    ("rate", ("x", "y", "z", "phi", "theta", "psi"), ("m/s",) * 3 + ("rad/s",) * 3, "η̇ estimate"),
)
R = ROW.at
S = STATE.at
O = OUT.at


@kernel
def init(P, eta, cs):  # type: ignore[no-untyped-def]
    for i in range(6):
        cs[S.ETA_PREV + i] = eta[i]
    cs[S.STARTED] = 0.0


@kernel
def step(P, t, eta, pe, cs, out):  # type: ignore[no-untyped-def]
    for i in range(out.shape[0]):
        out[i] = 0.0
    for i in range(6):
        rate = (eta[i] - cs[S.ETA_PREV + i]) / P[R.H]
        out[O.RATE + i] = rate
        out[O.U + i] = P[R.GAMMA + i] * (-P[R.K_P] * eta[i] - P[R.K_D] * rate)
        cs[S.ETA_PREV + i] = eta[i]
    out[O.E_P] = pe[0]
    out[O.E_P + 1] = pe[1]
    out[O.FLAGS + 1] = 1.0
    cs[S.STARTED] = 1.0


def pack(params: PdParams, sigma: float, gamma: object) -> np.ndarray:
    P = ROW.zeros()
    pack_fields(params, ROW, P)
    ROW.put(P, "GAMMA", gamma)
    return P
