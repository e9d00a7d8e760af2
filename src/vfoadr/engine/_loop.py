"""The closed loop of one batch of runs; compiled per path inside a generated module.

This file is a template: :mod:`vfoadr.engine._codegen` writes a module holding the generated
``path_eval`` of one path followed by the source below the marker line, so that numba can cache
the compiled loop on disk per path. Imported as is, it runs the paper's helix (the default
``path_eval`` below), which keeps the file a valid, lint-checked module.
"""

import math

import numpy as np
from numba import njit, prange

from vfoadr.engine import _layout as L
from vfoadr.engine._kernel import (
    controller_core,
    init_controller_state,
    measure,
    metrics_add,
    rk4_step,
    state_status,
)


@njit(cache=True, error_model="numpy")
def path_eval(x, y, z, out):
    """Helix s1 = -x + sin(4z), s2 = -y + cos(4z): values, gradients, Hessians (row-major)."""
    for i in range(26):
        out[i] = 0.0
    s, c = math.sin(4.0 * z), math.cos(4.0 * z)
    out[0] = -x + s
    out[1] = -y + c
    out[2] = -1.0
    out[4] = 4.0 * c
    out[6] = -1.0
    out[7] = -4.0 * s
    out[16] = -16.0 * s
    out[25] = -16.0 * c


# --- loop (everything below is copied into generated modules) ---


@njit(cache=True, error_model="numpy")
def run_one(P, grid, decimation, log, metrics):
    """Simulate one run; fill ``metrics`` and (if ``log`` has rows) the decimated log.

    Returns (status, stop time, number of logged rows).
    """
    n = int(P[L.N_STEPS])
    h = P[L.H]
    x = np.empty(12)
    for i in range(6):
        x[i] = P[L.ETA0 + i]
        x[6 + i] = P[L.NU0 + i]
    cs = np.zeros(36)
    eta = np.empty(6)
    measure(P, 0, x, eta)
    init_controller_state(eta, cs)
    pe = np.empty(26)
    tau_app = np.zeros(6)
    nu_c = np.zeros(6)
    diag = np.zeros(29)
    xd = np.empty(18)
    k1 = np.empty(12)
    k2 = np.empty(12)
    k3 = np.empty(12)
    k4 = np.empty(12)
    xs = np.empty(12)
    w = np.empty(40)
    for i in range(metrics.shape[0]):
        metrics[i] = 0.0
    metrics[16] = -math.inf
    metrics[17] = -math.inf
    want_log = log.shape[0] > 0
    rows = 0
    status = L.STATUS_OK
    t_stop = n * h
    for k in range(n + 1):
        t = k * h
        measure(P, k, x, eta)
        path_eval(eta[0], eta[1], eta[2], pe)
        controller_core(P, t, eta, pe, cs, tau_app, nu_c, diag, xd)
        metrics_add(P, t, diag, nu_c, tau_app, metrics)
        if want_log and (k % decimation == 0 or k == n):
            if rows < log.shape[0]:
                r = log[rows]
                for i in range(12):
                    r[i] = x[i]
                for i in range(6):
                    r[12 + i] = tau_app[i]
                    r[18 + i] = nu_c[i]
                for i in range(7):
                    r[24 + i] = diag[i]
                for i in range(12):
                    r[31 + i] = diag[7 + i]
                r[43] = diag[19]
                r[44] = diag[20]
                r[45] = diag[27]
                r[46] = diag[28]
                r[47] = t
                rows += 1
        if k == n:
            break
        rk4_step(t, x, tau_app, h, P, grid, k1, k2, k3, k4, xs, w)
        status = state_status(x)
        if status != L.STATUS_OK:
            t_stop = t + h
            break
    return status, t_stop, rows


@njit(cache=True, parallel=True, error_model="numpy")
def run_batch(P, grids, decimation, logs, metrics, status, t_stop, rows):
    """Run every row of ``P`` (in parallel over the runs); outputs per run."""
    for b in prange(P.shape[0]):
        st, ts, nr = run_one(P[b], grids[b], decimation, logs[b], metrics[b])
        status[b] = st
        t_stop[b] = ts
        rows[b] = nr
