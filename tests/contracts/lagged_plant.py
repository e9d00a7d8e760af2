"""A toy plant of the core's contract: the Fossen rigid body behind first-order actuators.

The state is [η, ν, f] (18): f follows the held command with ḟ = (u − f) / T and drives the rigid
body in its place. It reuses :func:`vfoadr.core.rigid_body.rhs` unchanged; its row is the rigid
body's followed by T.
"""

from __future__ import annotations

import math

import numpy as np

from vfoadr.core import rigid_body
from vfoadr.core._jit import kernel
from vfoadr.core.layout import Layout

DEPENDS = ("vfoadr.core.rigid_body", "vfoadr.core.sea")

NX = 18
NU = 6
NA = 6
LOGGED = 6
DELIVERED = 0  # the lagged force f is what drives the hull
SIGNALS = (("f_lag", ("X", "Y", "Z", "K", "M", "N"), ("N",) * 3 + ("N m",) * 3, "lagged force f"),)
ROW = Layout("Lagged", [*rigid_body.ROW.fields, ("T_LAG", 1)])
R = ROW.at


@kernel
def init(P, grid, x):  # type: ignore[no-untyped-def]
    rigid_body.init(P, grid, x)
    for i in range(6):
        x[12 + i] = 0.0


# the hull's environment (a sea, if any) is the rigid body's
environment = rigid_body.environment


@kernel
def reach(P, m, box):  # type: ignore[no-untyped-def]
    # the lag delays the command but bounds nothing
    for i in range(6):
        box[i] = -math.inf
        box[6 + i] = math.inf


@kernel
def command(P, grid, t, x, u, ua, lg):  # type: ignore[no-untyped-def]
    for i in range(6):
        ua[i] = u[i]
        lg[i] = x[12 + i]


@kernel
def rhs(P, grid, t, X, xo, u, D, do, w):  # type: ignore[no-untyped-def]
    f = np.empty(6)
    for i in range(6):
        f[i] = X[xo + 12 + i]
    rigid_body.rhs(P, grid, t, X, xo, f, D, do, w)
    for i in range(6):
        D[do + 12 + i] = (u[i] - X[xo + 12 + i]) / P[R.T_LAG]


def pack(vehicle, env=None, h=1e-3, t_final=0.0, T=0.2):  # type: ignore[no-untyped-def]
    base, grid = rigid_body.pack(vehicle, env, h, t_final)
    P = ROW.zeros()
    P[: base.size] = base
    P[R.T_LAG] = T
    return P, grid
