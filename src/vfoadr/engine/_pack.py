"""Packing reference objects (vehicle, path, controller, environment) into kernel rows."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..environment import ConstantCurrent, ConstantWrench, Environment, GaussMarkovCurrent
from ..measurement import MeasurementNoise
from . import _layout as L

__all__ = ["pack_run", "unsupported_reason"]


def unsupported_reason(
    path: Any, env: Environment | None, measurement: Any, windows: Any
) -> str | None:
    """Why the compiled engine cannot run this case, or ``None`` when it can.

    Parameters
    ----------
    path, env, measurement, windows
        As for :func:`vfoadr.simulation.closed_loop.simulate_closed_loop`.

    Returns
    -------
    str or None
    """
    if getattr(path, "sympy_expressions", None) is None:
        return "the path is a Python callable (only expression paths are compiled)"
    if measurement is not None and not isinstance(measurement, MeasurementNoise):
        return "the measurement model is a user function"
    if env is not None:
        if env.current is not None and not isinstance(
            env.current, ConstantCurrent | GaussMarkovCurrent
        ):
            return "the current is a user function of time"
        if env.wrench is not None and not isinstance(env.wrench, ConstantWrench):
            return "the external wrench is a user function"
    if windows is not None and len(windows.averages) != 2:
        return "the compiled metrics take exactly two averaging windows"
    return None


def pack_run(
    vehicle: Any,
    path: Any,
    params: Any,
    eta0: NDArray[np.float64],
    nu0: NDArray[np.float64],
    t_final: float,
    env: Environment | None,
    windows: Any,
    measurement: MeasurementNoise | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One parameter row and the current grid of one run.

    Returns
    -------
    row : ndarray, shape (N_PARAMS,)
    grid : ndarray, shape (n, 3)
        Gauss-Markov current samples (one dummy row when unused).
    """
    P = np.zeros(L.N_PARAMS)
    P[L.M_INV : L.M_INV + 36] = vehicle.M_inv.ravel()
    P[L.M_RB : L.M_RB + 36] = vehicle.M_RB.ravel()
    P[L.M_A : L.M_A + 36] = vehicle.M_A.ravel()
    P[L.D_L : L.D_L + 36] = vehicle.D_l.ravel()
    P[L.D_Q : L.D_Q + 6] = vehicle.D_q
    P[L.W], P[L.B] = vehicle.W, vehicle.B
    P[L.R_G : L.R_G + 3] = vehicle.r_g
    P[L.R_B : L.R_B + 3] = vehicle.r_b
    P[L.GAMMA : L.GAMMA + 6] = vehicle.gamma
    cf = vehicle.crossflow
    if cf is not None:
        P[L.CF_ON] = 1.0
        P[L.CF_L] = cf.length
        P[L.CF_K] = 0.5 * cf.rho * cf.diameter * cf.cd * (cf.length / cf.n_strips)
        P[L.CF_N] = cf.n_strips
    P[L.H] = params.h
    P[L.K : L.K + 6] = params.K
    P[L.B_HAT : L.B_HAT + 6] = params.B_hat
    g = params.eso_gains
    P[L.L1 : L.L1 + 6] = g[:, 0]
    P[L.L2 : L.L2 + 6] = g[:, 1]
    P[L.L3 : L.L3 + 6] = g[:, 2]
    P[L.K_PHI], P[L.K_P], P[L.K_THETA], P[L.K_PSI] = (
        params.k_phi,
        params.k_p,
        params.k_theta,
        params.k_psi,
    )
    P[L.XI_D], P[L.U_D], P[L.SIGMA] = params.xi_d, params.u_d, float(path.sigma)
    sch = params.schedule
    P[L.DELTA_P], P[L.DELTA_O] = sch.delta_p, sch.delta_o
    P[L.T_SWITCH], P[L.T_DELTA] = sch.t_switch, sch.time_constant
    P[L.T_OFF], P[L.EPS_FREEZE] = params.t_off, params.eps_freeze
    if params.scaling is not None:
        sc = params.scaling
        P[L.SC_ON] = 1.0
        P[L.NU_MAX : L.NU_MAX + 3] = sc.nu_max
        if sc.a_max is not None:
            P[L.SC_ACC] = 1.0
            P[L.A_MAX : L.A_MAX + 3] = sc.a_max
        P[L.T_F] = sc.T_f
    P[L.ETA0 : L.ETA0 + 6] = eta0
    P[L.NU0 : L.NU0 + 6] = nu0
    P[L.N_STEPS] = round(t_final / params.h)
    grid = np.zeros((1, 3))
    if env is not None and env.current is not None:
        cur = env.current
        if isinstance(cur, ConstantCurrent):
            P[L.CUR_TYPE] = 1.0
            P[L.CUR_V : L.CUR_V + 3] = cur.velocity
        else:
            P[L.CUR_TYPE] = 2.0
            P[L.CUR_DT] = cur.dt
            grid = np.ascontiguousarray(cur.samples)
    if env is not None and env.wrench is not None:
        P[L.WRENCH_ON] = 1.0
        P[L.WRENCH : L.WRENCH + 6] = env.wrench.wrench
    if measurement is not None:
        P[L.NOISE_ON] = 1.0
        P[L.NOISE_STD : L.NOISE_STD + 6] = measurement.white_std
        P[L.NOISE_BIAS : L.NOISE_BIAS + 6] = measurement.bias
        P[L.NOISE_SEED] = float(measurement.seed)
        P[L.WRAP_YAW] = 1.0 if measurement.wrap_yaw else 0.0
    if windows is None:
        from ..simulation.metrics import Windows

        windows = Windows()
    (a1, b1), (a2, b2) = windows.averages
    P[L.WIN : L.WIN + 4] = (a1, b1, a2, b2)
    P[L.SUP : L.SUP + 2] = windows.sup
    if not math.isfinite(P[L.T_SWITCH]):
        P[L.T_SWITCH] = 1e300  # numba compares fine with inf, but keep the row finite
    return P, grid
