"""The closed loop (SPEC §5 step order), written once for every plant, controller and path.

At each t_k = k h: the plant brings its environment to t_k (a sea's loads at the hull), the
sensor measures η_k from the true state, the navigation turns the
measured vector into what the controller reads (nothing, by default: :mod:`vfoadr.core.nav_none`),
the path is evaluated at the position the controller reads, the controller steps, the errors are
taken again at the true pose (:func:`truth_errors`) and both the true and the controller's view
accumulate into the metrics, the plant turns the command into its set-points (``command`` of the
plant contract: a copy for the rigid body) and the generalised force it delivers over the step is
put in the measured vector for the controller's next step (``DELIVERED``), the sample is logged,
then the plant advances from t_k to t_k + h with classic RK4 and the set-points held.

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
from vfoadr.core.measured import ACCEL as M_ACCEL
from vfoadr.core.measured import DELIVERED as M_DELIVERED
from vfoadr.core.measured import N_MEASURED, world_velocity
from vfoadr.core.measured import REACH as M_REACH
from vfoadr.core.measured import SEA as M_SEA
from vfoadr.core.metrics import ACC as METRICS_ACC
from vfoadr.core.metrics import add as metrics_add
from vfoadr.core.metrics import add_speed as metrics_add_speed
from vfoadr.core.metrics import arrived as metrics_arrived
from vfoadr.core.metrics import reset as metrics_reset
from vfoadr.core.metrics import speed_along as path_speed_along
from vfoadr.core.metrics import watch as metrics_watch
from vfoadr.core.metrics import watch_every as metrics_watch_every
from vfoadr.core.nav_none import LOGGED as NAV_LOGGED
from vfoadr.core.nav_none import STATE as NAV_STATE
from vfoadr.core.nav_none import init as nav_init
from vfoadr.core.nav_none import log as nav_log
from vfoadr.core.nav_none import step as nav_step
from vfoadr.core.outputs import COMMON
from vfoadr.core.rigid_body import DELIVERED as PLANT_DELIVERED
from vfoadr.core.rigid_body import LOGGED as PLANT_LOGGED
from vfoadr.core.rigid_body import NA as PLANT_NA
from vfoadr.core.rigid_body import NX as PLANT_NX
from vfoadr.core.rigid_body import command as plant_command
from vfoadr.core.rigid_body import environment as plant_environment
from vfoadr.core.rigid_body import init as plant_init
from vfoadr.core.rigid_body import reach as plant_reach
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
#: What the controller believed, logged beside the truth: e_p (2), e_o (3), e_aux (2) as the
#: controller computed them, the η it read (6, yaw unwrapped), and the error of what it read
#: against the truth (12: η with ψ wrapped, then ν).
N_VIEW = 25
#: Log row: plant η and ν, the logged head of the controller output with its errors taken at
#: the true pose, the plant's logged entries (none for the rigid body), the navigation's logged
#: entries (none without navigation), the controller's view (N_VIEW), t.
N_LOG = 12 + CTRL_LOGGED + PLANT_LOGGED + NAV_LOGGED + N_VIEW + 1
#: Work space of the RK4 step: four stage derivatives and the stage state.
N_RK = 5 * PLANT_NX
# sizes as plain integers, which numba freezes into the machine code
N_SENSOR_STATE = SENSOR_STATE.size
N_CTRL_STATE = CTRL_STATE.size
N_CTRL_OUT = CTRL_OUT.size
N_NAV_STATE = NAV_STATE.size
#: The metrics accumulator of a run: the truth's, then the controller's view's.
N_METRICS = 2 * METRICS_ACC.size
N_ACC = METRICS_ACC.size
N_COMMON = COMMON.size
C_E_P = COMMON.at.E_P
C_E_O = COMMON.at.E_O
C_E_AUX = COMMON.at.E_AUX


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
def truth_errors(x, eta, pe, pt, out, tout):  # type: ignore[no-untyped-def]
    """``tout`` ← the common head of ``out`` with its errors taken at the true pose ``x``.

    e_p = (s₁, s₂) at the true position (``pe`` reused when the controller read the true
    position, else the path evaluated again into ``pt``); the orientation errors keep the
    references the controller computed and take the true attitude instead of the one it read
    (``eta[3:6]`` after the step, yaw unwrapped): e_ψ is wrapped again, e_θa and e_ψa are not.
    Where the controller read the true pose every entry is copied unchanged, bit for bit.
    Returns whether the path was evaluated again (``pt`` then holds it at the true position).
    """
    for i in range(N_COMMON):
        tout[i] = out[i]
    moved = eta[0] != x[0] or eta[1] != x[1] or eta[2] != x[2]
    if moved:
        path_eval(x[0], x[1], x[2], pt)
        tout[C_E_P] = pt[0]
        tout[C_E_P + 1] = pt[1]
    d_phi = eta[3] - x[3]
    d_theta = eta[4] - x[4]
    d_psi = eta[5] - x[5]
    if d_phi != 0.0:
        tout[C_E_O] = out[C_E_O] + d_phi
    if d_theta != 0.0:
        tout[C_E_O + 1] = out[C_E_O + 1] + d_theta
        tout[C_E_AUX] = out[C_E_AUX] + d_theta
    if d_psi != 0.0:
        tout[C_E_O + 2] = (out[C_E_O + 2] + d_psi + math.pi) % (2.0 * math.pi) - math.pi
        tout[C_E_AUX + 1] = out[C_E_AUX + 1] + d_psi
    return moved


@kernel
def run_one(Pp, Pc, Ps, Pn, Pm, Pr, grid, decimation, log, m):  # type: ignore[no-untyped-def]
    """Simulate one run; accumulate the metrics into ``m``, log every ``decimation``-th sample.

    ``m`` holds two accumulators: the metrics of the true errors (:func:`truth_errors`) at
    ``[0, N_ACC)``, those of the errors the controller computed at ``[N_ACC, 2 N_ACC)``.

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
    ns = np.zeros(N_NAV_STATE)
    cs = np.zeros(N_CTRL_STATE)
    out = np.zeros(N_CTRL_OUT)
    tout = np.zeros(N_COMMON)
    # the measured vector (vfoadr.core.measured): η at [0, 6), ν at [6, 12), the flags, then
    # the raw channel blocks (left at 0 by a sensor without channels)
    eta = np.zeros(N_MEASURED)
    pe = np.empty(26)
    pt = np.empty(26)
    nlg = np.zeros(max(NAV_LOGGED, 1))
    m_true = m[0:N_ACC]
    m_view = m[N_ACC : 2 * N_ACC]
    K = np.empty(N_RK)
    ua = np.zeros(PLANT_NA)
    box = np.zeros(12)
    vw_prev = np.zeros(3)
    lg = np.zeros(PLANT_LOGGED)
    plant_init(Pp, grid, x)
    sensor_init(Ps, x, ss)
    metrics_reset(m_true)
    metrics_reset(m_view)
    want_log = log.shape[0] > 0
    # the watch judges every `every`-th sample (a countdown: no division in the loop)
    every = metrics_watch_every(Pm)
    countdown = 1
    done = False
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
        # the true mean acceleration over the last step in {n}, unless the sensor measures it
        eta[M_ACCEL] = 1.0
        vw0, vw1, vw2 = world_velocity(x)
        if k > 0:
            eta[M_ACCEL + 1] = (vw0 - vw_prev[0]) / h
            eta[M_ACCEL + 2] = (vw1 - vw_prev[1]) / h
            eta[M_ACCEL + 3] = (vw2 - vw_prev[2]) / h
        else:
            eta[M_ACCEL + 1] = eta[M_ACCEL + 2] = eta[M_ACCEL + 3] = 0.0
        vw_prev[0], vw_prev[1], vw_prev[2] = vw0, vw1, vw2
        # the environment's state at t_k (a sea's sums at the hull) and what a pressure sensor
        # adds to the depth under it
        sea_on, sea_head = plant_environment(Pp, grid, t, x)
        eta[M_SEA] = sea_on
        eta[M_SEA + 1] = sea_head
        sensor_measure(Ps, k, t, x, ss, eta)
        if k == 0:
            nav_init(Pn, eta, ns)
        nav_step(Pn, k, t, eta, ns)
        # the box of Γτ the plant can deliver at the velocity the controller reads (measured
        # vector's REACH block; read only by a controller option)
        plant_reach(Pp, eta, box)
        for i in range(12):
            eta[M_REACH + 1 + i] = box[i]
        eta[M_REACH] = 1.0
        if k == 0:
            controller_init(Pc, eta, cs)
        status = controller_update(Pc, t, eta, pe, cs, out)
        if status != STATUS_OK:
            t_stop = t
            break
        moved = truth_errors(x, eta, pe, pt, out, tout)
        metrics_add(Pm, t, tout, m_true)
        metrics_add(Pm, t, out, m_view)
        # the speed along the path: of the true state, at the true position, in both
        # accumulators (the controller has no other view of it)
        v_path = path_speed_along(Pm, pt if moved else pe, vw0, vw1, vw2)
        metrics_add_speed(Pm, t, v_path, m_true)
        metrics_add_speed(Pm, t, v_path, m_view)
        # has the run lost its path, or is it crawling? Is a mission with an end over (the true
        # position past its goal)? Judged on the true state every `every`-th sample (SPEC §6.2)
        countdown -= 1
        if countdown == 0:
            countdown = every
            metrics_watch(Pm, t, tout, v_path, m_true)
            done = metrics_arrived(Pm, t, x, m_true)
        # the plant turns the command into what it applies over the step (a copy for the rigid
        # body; allocation and saturation for an actuated vehicle) and says what it logs
        plant_command(Pp, grid, t, x, out, ua, lg)
        # what the plant delivers over this step, for the controller's next step (measured
        # vector's DELIVERED block; read only by a controller option)
        for i in range(6):
            eta[M_DELIVERED + 1 + i] = out[i] if PLANT_DELIVERED < 0 else lg[PLANT_DELIVERED + i]
        eta[M_DELIVERED] = 1.0
        if want_log and (k % decimation == 0 or k == n or done) and rows < log.shape[0]:
            for i in range(12):
                log[rows, i] = x[i]
            for i in range(CTRL_LOGGED):
                log[rows, 12 + i] = tout[i] if i < N_COMMON else out[i]
            for i in range(PLANT_LOGGED):
                log[rows, 12 + CTRL_LOGGED + i] = lg[i]
            c0 = 12 + CTRL_LOGGED + PLANT_LOGGED
            if NAV_LOGGED > 0:
                nav_log(Pn, ns, nlg)
                for i in range(NAV_LOGGED):
                    log[rows, c0 + i] = nlg[i]
            c0 += NAV_LOGGED
            for i in range(2):
                log[rows, c0 + i] = out[C_E_P + i]
            for i in range(3):
                log[rows, c0 + 2 + i] = out[C_E_O + i]
            for i in range(2):
                log[rows, c0 + 5 + i] = out[C_E_AUX + i]
            for i in range(6):
                log[rows, c0 + 7 + i] = eta[i]
            for i in range(12):
                log[rows, c0 + 13 + i] = eta[i] - x[i]
            dw = log[rows, c0 + 18]
            if dw != 0.0:
                log[rows, c0 + 18] = (dw + math.pi) % (2.0 * math.pi) - math.pi
            log[rows, c0 + N_VIEW] = t
            rows += 1
        if done:
            t_stop = t
            break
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
def run_batch(Pp, Pc, Ps, Pn, Pm, Pr, grids, decimation, logs, m, status, t_stop, rows):  # type: ignore[no-untyped-def]
    """Run every row of the parameter arrays, in parallel over the runs; outputs per run."""
    for b in prange(Pp.shape[0]):
        st, ts, nr = run_one(
            Pp[b], Pc[b], Ps[b], Pn[b], Pm[b], Pr[b], grids[b], decimation, logs[b], m[b]
        )
        status[b] = st
        t_stop[b] = ts
        rows[b] = nr
