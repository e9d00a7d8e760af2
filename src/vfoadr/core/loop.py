"""The closed loop (SPEC §5 step order), written once for every plant, controller and path.

At each t_k = k h: the sensor measures η_k from the true state, the path is evaluated at the
measured position, the controller steps, the metrics accumulate, the plant turns the command into
its set-points (``command`` of the plant contract: a copy for the rigid body), the sample is
logged, then the plant advances from t_k to t_k + h with classic RK4 and the set-points held.

This module is importable and runs as it is (the paper's helix below as ``path_eval``, the
Fossen rigid body, VFO-ADR, white-noise sensor), which keeps it visible to readers, IDEs, linters
and type checkers. :mod:`vfoadr.engine` builds from it the loop of any path and components: it
replaces the import block's module names and the ``path_eval`` above the marker line with code
generated from the path's symbolic derivatives, then compiles the result once per (path,
components) and caches the machine code on disk. Where a slot is a Python function (a path given
as a callable, a user measurement function, a user wrench), the same source runs as Python with
the compiled pieces called from it.

Slots a generated module fills: ``path_eval(x, y, z, pe)`` (s, ∇s, Hessians at a point),
``sensor_*`` (:mod:`vfoadr.core.sensor` contract), ``env_hook(Pp, t, x)`` (per-step update of
the plant row, a no-op unless a wrench is a user function).
"""

import math

import numpy as np

from vfoadr.core._jit import kernel, parallel_kernel, prange
from vfoadr.core.metrics import ACC as METRICS_ACC
from vfoadr.core.metrics import add as metrics_add
from vfoadr.core.metrics import reset as metrics_reset
from vfoadr.core.rigid_body import LOGGED as PLANT_LOGGED
from vfoadr.core.rigid_body import NA as PLANT_NA
from vfoadr.core.rigid_body import NX as PLANT_NX
from vfoadr.core.rigid_body import command as plant_command
from vfoadr.core.rigid_body import init as plant_init
from vfoadr.core.rigid_body import rhs as plant_rhs
from vfoadr.core.sensor import STATE as SENSOR_STATE
from vfoadr.core.sensor import init as sensor_init
from vfoadr.core.sensor import measure as sensor_measure
from vfoadr.core.status import STATUS_OK, output_status, state_status
from vfoadr.core.vfo_adr import LOGGED as CTRL_LOGGED
from vfoadr.core.vfo_adr import OUT as CTRL_OUT
from vfoadr.core.vfo_adr import STATE as CTRL_STATE
from vfoadr.core.vfo_adr import init as controller_init
from vfoadr.core.vfo_adr import step as controller_step

# --- path (replaced in generated modules) ---


@kernel
def path_eval(x, y, z, out):  # type: ignore[no-untyped-def]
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


# --- slots (copied into generated modules, replaced by Python functions where needed) ---


@kernel
def env_hook(Pp, t, x):  # type: ignore[no-untyped-def]
    """Per-step update of the plant row (nothing to do when the environment is compiled)."""
    return


# --- loop (everything below is copied into generated modules) ---

#: Run row: step, number of steps, initial η and ν.
RUN_H, RUN_N, RUN_ETA0, RUN_NU0 = 0, 1, 2, 8
RUN_SIZE = 14
#: Log row: plant η and ν, the logged head of the controller output, the plant's logged
#: entries (none for the rigid body), t.
N_LOG = 12 + CTRL_LOGGED + PLANT_LOGGED + 1
#: Length of the measured vector: η (6), ν (6), η fresh, η age (s), ν fresh, spare.
N_MEASURED = 16
#: Work space of the RK4 step: four stage derivatives and the stage state.
N_RK = 5 * PLANT_NX
# sizes as plain integers, which numba freezes into the machine code
N_SENSOR_STATE = SENSOR_STATE.size
N_CTRL_STATE = CTRL_STATE.size
N_CTRL_OUT = CTRL_OUT.size
N_METRICS = METRICS_ACC.size


@kernel
def rk4_step(Pp, grid, t, h, x, u, K):  # type: ignore[no-untyped-def]
    """x ← x + one classic RK4 step of the plant with the set-points u held (in place).

    ``K`` holds the four stage derivatives at [0, NX), ..., [3 NX, 4 NX) and the stage state at
    [4 NX, 5 NX).
    """
    n = PLANT_NX
    xs = 4 * n
    for s in range(4):
        # one call site with run-time offsets: the right-hand side is compiled (and inlined) once
        src = x
        c = 0.0
        if s > 0:
            c = 1.0 if s == 3 else 0.5
            for i in range(n):
                K[xs + i] = x[i] + c * h * K[(s - 1) * n + i]
            src = K
        plant_rhs(Pp, grid, t + c * h, src, xs * min(s, 1), u, K, n * s, K)
    for i in range(n):
        x[i] = x[i] + (h / 6.0) * (K[i] + 2.0 * K[n + i] + 2.0 * K[2 * n + i] + K[3 * n + i])


@kernel
def controller_update(Pc, t, eta, pe, cs, out):  # type: ignore[no-untyped-def]
    """One controller sample from the measured η: the path at the measured position, the step.

    Returns STATUS_OK, or STATUS_CONTROLLER when the command is not finite.
    """
    path_eval(eta[0], eta[1], eta[2], pe)
    controller_step(Pc, t, eta, pe, cs, out)
    return output_status(out, 12)


@kernel
def run_one(Pp, Pc, Ps, Pm, Pr, grid, decimation, log, m):  # type: ignore[no-untyped-def]
    """Simulate one run; accumulate the metrics into ``m``, log every ``decimation``-th sample.

    Returns (status, stop time, number of logged rows).
    """
    n = int(Pr[RUN_N])
    h = Pr[RUN_H]
    x = np.empty(PLANT_NX)
    for i in range(PLANT_NX):
        x[i] = 0.0
    for i in range(6):
        x[i] = Pr[RUN_ETA0 + i]
        x[6 + i] = Pr[RUN_NU0 + i]
    ss = np.zeros(N_SENSOR_STATE)
    cs = np.zeros(N_CTRL_STATE)
    out = np.zeros(N_CTRL_OUT)
    # the measured vector (sensor contract): η at [0, 6), ν at [6, 12), then the flags
    eta = np.empty(N_MEASURED)
    pe = np.empty(26)
    K = np.empty(N_RK)
    ua = np.zeros(PLANT_NA)
    lg = np.zeros(PLANT_LOGGED)
    plant_init(Pp, grid, x)
    sensor_init(Ps, x, ss)
    metrics_reset(m)
    want_log = log.shape[0] > 0
    rows = 0
    status = STATUS_OK
    t_stop = n * h
    for k in range(n + 1):
        t = k * h
        for i in range(6):
            eta[6 + i] = x[6 + i]  # true ν unless the sensor measures it
        eta[12] = 1.0  # a new η sample, taken now, unless the sensor says otherwise
        eta[13] = 0.0
        eta[14] = 1.0
        eta[15] = 0.0
        sensor_measure(Ps, k, t, x, ss, eta)
        if k == 0:
            controller_init(Pc, eta, cs)
        status = controller_update(Pc, t, eta, pe, cs, out)
        if status != STATUS_OK:
            t_stop = t
            break
        metrics_add(Pm, t, out, m)
        # the plant turns the command into what it applies over the step (a copy for the rigid
        # body; allocation and saturation for an actuated vehicle) and says what it logs
        plant_command(Pp, grid, t, x, out, ua, lg)
        if want_log and (k % decimation == 0 or k == n) and rows < log.shape[0]:
            for i in range(12):
                log[rows, i] = x[i]
            for i in range(CTRL_LOGGED):
                log[rows, 12 + i] = out[i]
            for i in range(PLANT_LOGGED):
                log[rows, 12 + CTRL_LOGGED + i] = lg[i]
            log[rows, 12 + CTRL_LOGGED + PLANT_LOGGED] = t
            rows += 1
        if k == n:
            break
        env_hook(Pp, t, x)
        rk4_step(Pp, grid, t, h, x, ua, K)
        status = state_status(x)
        if status != STATUS_OK:
            t_stop = t + h
            break
    return status, t_stop, rows


@parallel_kernel
def run_batch(Pp, Pc, Ps, Pm, Pr, grids, decimation, logs, m, status, t_stop, rows):  # type: ignore[no-untyped-def]
    """Run every row of the parameter arrays, in parallel over the runs; outputs per run."""
    for b in prange(Pp.shape[0]):
        st, ts, nr = run_one(Pp[b], Pc[b], Ps[b], Pm[b], Pr[b], grids[b], decimation, logs[b], m[b])
        status[b] = st
        t_stop[b] = ts
        rows[b] = nr
