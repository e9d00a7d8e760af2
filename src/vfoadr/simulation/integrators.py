"""Integration of the plant, outside the model (SPEC §2).

The default is classic fixed-step RK4 with the input held over each step (sample-and-hold). An
adaptive ``scipy.integrate.solve_ivp`` integration of the same sample-and-hold system serves as
the reference in tests.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..environment import Environment
from ..errors import DivergenceError, ParameterError, SingularityError
from ..geometry import eta_dot
from ..progress import NoProgress, ProgressMeter
from ..vehicles.rigid_body import VehicleParams, vehicle_dynamics
from .results import ETA, NU, TAU, Recorder, SimulationResult

__all__ = [
    "COS_THETA_MIN",
    "TauLaw",
    "check_state",
    "plant_rhs",
    "rk4_step",
    "simulate",
    "simulate_adaptive",
]

Array = NDArray[np.float64]
TauLaw = Callable[[float, Array, Array], ArrayLike]

#: The run stops when |cos θ| falls below this (SPEC §1, Remark 1 of the paper).
COS_THETA_MIN = 1e-6


def plant_rhs(
    t: float, x: Array, tau: Array, params: VehicleParams, env: Environment | None
) -> Array:
    """Right-hand side of the plant state x = [η, ν] (12,).

    Parameters
    ----------
    t : float
        Time (s).
    x : ndarray, shape (12,)
        Stacked configuration and body velocity.
    tau : ndarray, shape (6,)
        Held generalised force (Γ is applied inside the model).
    params : VehicleParams
        Vehicle.
    env : Environment or None
        Disturbances.

    Returns
    -------
    ndarray, shape (12,)
    """
    eta, nu = x[:6], x[6:]
    out = np.empty(12)
    out[:6] = eta_dot(eta, nu)
    out[6:] = vehicle_dynamics(t, eta, nu, tau, params, env)
    return out


def rk4_step(f: Callable[[float, Array], Array], t: float, x: Array, h: float) -> Array:
    """One classic fourth-order Runge-Kutta step of ẋ = f(t, x).

    Parameters
    ----------
    f : callable
        Right-hand side ``f(t, x)``.
    t : float
        Current time.
    x : ndarray
        Current state.
    h : float
        Step.

    Returns
    -------
    ndarray
        State at ``t + h``.
    """
    k1 = f(t, x)
    k2 = f(t + 0.5 * h, x + 0.5 * h * k1)
    k3 = f(t + 0.5 * h, x + 0.5 * h * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def check_state(t: float, x: Array) -> str | None:
    """Why the state ``x = [η, ν, ...]`` cannot go on, or ``None`` when it can.

    Parameters
    ----------
    t : float
        Time (s), for the message.
    x : ndarray
        State whose first 12 entries are η and ν.

    Returns
    -------
    str or None
        ``"non-finite"`` or ``"pitch-singularity"``.
    """
    if not np.all(np.isfinite(x)):
        return "non-finite"
    # θ is continuous, so leaving (−π/2, π/2) between two samples means it passed ±π/2
    if abs(math.cos(x[4])) < COS_THETA_MIN or not abs(x[4]) < 0.5 * math.pi:
        return "pitch-singularity"
    return None


def raise_stop(cause: str, t: float, x: Array, result: SimulationResult) -> None:
    """Raise the documented error for a stopped run (see :func:`check_state`).

    Parameters
    ----------
    cause : str
        ``"non-finite"`` or ``"pitch-singularity"``.
    t : float
        Time of the stop (s).
    x : ndarray
        The offending state.
    result : SimulationResult
        What was computed up to the stop.
    """
    result.attrs["status"] = "stopped"
    result.attrs["stop_reason"] = cause
    result.attrs["stop_time"] = t
    if cause == "pitch-singularity":
        raise SingularityError(
            f"pitch singularity at t = {t:.4f} s: |cos θ| < {COS_THETA_MIN:g} "
            f"(θ = {x[4]:.6f} rad); Euler angles are undefined there (Remark 1)",
            time=t,
            cause=cause,
            result=result,
        )
    raise DivergenceError(
        f"state became non-finite at t = {t:.4f} s (the closed loop or the plant blew up)",
        time=t,
        cause=cause,
        result=result,
    )


def _check_common(
    eta0: ArrayLike, nu0: ArrayLike, t_final: float, h: float
) -> tuple[Array, Array, int]:
    eta0 = np.array(eta0, dtype=float)
    nu0 = np.array(nu0, dtype=float)
    if eta0.shape != (6,) or not np.all(np.isfinite(eta0)):
        raise ParameterError("eta0", f"must be 6 finite numbers, got {eta0!r}")
    if nu0.shape != (6,) or not np.all(np.isfinite(nu0)):
        raise ParameterError("nu0", f"must be 6 finite numbers, got {nu0!r}")
    if not abs(eta0[4]) < math.pi / 2:
        raise ParameterError("eta0[4]", f"initial pitch must lie in (-π/2, π/2), got {eta0[4]!r}")
    if not (math.isfinite(h) and h > 0):
        raise ParameterError("h", f"step must be > 0 s, got {h!r}")
    if not (math.isfinite(t_final) and t_final >= 0):
        raise ParameterError("t_final", f"must be >= 0 s, got {t_final!r}")
    n = round(t_final / h)
    if abs(n * h - t_final) > 1e-9 * max(1.0, t_final):
        raise ParameterError("t_final", f"must be a whole number of steps h = {h} (got {t_final})")
    return eta0, nu0, n


def _tau_law(tau: TauLaw | ArrayLike | None) -> TauLaw:
    if tau is None:
        zero = np.zeros(6)
        return lambda t, eta, nu: zero
    if callable(tau):
        return tau
    arr = np.array(tau, dtype=float)
    if arr.shape != (6,) or not np.all(np.isfinite(arr)):
        raise ParameterError("tau", f"must be 6 finite numbers or a callable, got {tau!r}")
    return lambda t, eta, nu: arr


def simulate(
    vehicle: VehicleParams,
    eta0: ArrayLike,
    nu0: ArrayLike = (0.0,) * 6,
    *,
    t_final: float,
    h: float = 1e-3,
    tau: TauLaw | ArrayLike | None = None,
    env: Environment | None = None,
    decimation: int = 1,
    progress: ProgressMeter | None = None,
) -> SimulationResult:
    """Open-loop (or user-fed-back) simulation with fixed-step RK4 and sample-and-hold input.

    At each t_k = k h the input τ_k = ``tau(t_k, η_k, ν_k)`` is computed once and held while the
    plant advances to t_k + h.

    Parameters
    ----------
    vehicle : VehicleParams
        The vehicle.
    eta0, nu0 : array_like, shape (6,)
        Initial configuration and body velocity.
    t_final : float
        Horizon (s), a whole number of steps.
    h : float
        Step (s).
    tau : callable or array_like or None
        Generalised force before Γ: a constant 6-vector, a law ``tau(t, eta, nu)``, or ``None``
        (zero).
    env : Environment, optional
        Currents and external wrench.
    decimation : int
        Log every ``decimation``-th sample (the last sample is always logged).
    progress : ProgressMeter, optional
        Receives progress in steps.

    Returns
    -------
    SimulationResult
        Signals ``eta``, ``nu`` and ``tau`` (applied, Γτ) at the logged samples.

    Raises
    ------
    SingularityError
        When |cos θ| < 1e-6; ``err.result`` holds what was computed.
    DivergenceError
        When the state becomes non-finite; ``err.result`` holds what was computed.
    """
    eta0, nu0, n = _check_common(eta0, nu0, t_final, h)
    law = _tau_law(tau)
    meter = progress or NoProgress()
    rec = Recorder((ETA, NU, TAU), n + 2, decimation)
    attrs = {"vehicle": vehicle.name, "h": h, "integrator": "rk4", "status": "completed"}
    x = np.concatenate([eta0, nu0])
    meter.start(n, "simulate")
    try:
        for k in range(n + 1):
            t = k * h
            tau_k = np.asarray(law(t, x[:6], x[6:]), dtype=float)
            applied = vehicle.gamma * tau_k
            if rec.wants(k) or k == n:
                rec.record(t, {"eta": x[:6], "nu": x[6:], "tau": applied})
            if k == n:
                break
            x = rk4_step(lambda s, y, tau_k=tau_k: plant_rhs(s, y, tau_k, vehicle, env), t, x, h)
            cause = check_state(t + h, x)
            if cause is not None:
                raise_stop(cause, t + h, x, rec.result(attrs))
            if k % 1000 == 0:
                meter.update(k)
        meter.update(n)
    finally:
        meter.close()
    return rec.result(attrs)


def simulate_adaptive(
    vehicle: VehicleParams,
    eta0: ArrayLike,
    nu0: ArrayLike = (0.0,) * 6,
    *,
    t_final: float,
    h: float,
    tau: TauLaw | ArrayLike | None = None,
    env: Environment | None = None,
    rtol: float = 1e-11,
    atol: float = 1e-12,
    method: str = "DOP853",
) -> SimulationResult:
    """Reference integration of the same sample-and-hold system with ``scipy.integrate.solve_ivp``.

    Each hold interval [t_k, t_k + h] is integrated adaptively to tight tolerances; slow, and meant
    for tests that check :func:`simulate`.

    Parameters
    ----------
    vehicle, eta0, nu0, t_final, h, tau, env
        As for :func:`simulate`.
    rtol, atol : float
        Tolerances of ``solve_ivp``.
    method : str
        ``solve_ivp`` method.

    Returns
    -------
    SimulationResult
        Every sample, signals ``eta``, ``nu``, ``tau``.
    """
    from scipy.integrate import solve_ivp

    eta0, nu0, n = _check_common(eta0, nu0, t_final, h)
    law = _tau_law(tau)
    rec = Recorder((ETA, NU, TAU), n + 1)
    x = np.concatenate([eta0, nu0])
    attrs = {
        "vehicle": vehicle.name,
        "h": h,
        "integrator": f"solve_ivp:{method}",
        "status": "completed",
    }
    for k in range(n + 1):
        t = k * h
        tau_k = np.asarray(law(t, x[:6], x[6:]), dtype=float)
        rec.record(t, {"eta": x[:6], "nu": x[6:], "tau": vehicle.gamma * tau_k})
        if k == n:
            break
        sol = solve_ivp(
            lambda s, y, tau_k=tau_k: plant_rhs(s, y, tau_k, vehicle, env),
            (t, t + h),
            x,
            method=method,
            rtol=rtol,
            atol=atol,
        )
        x = sol.y[:, -1]
        cause = check_state(t + h, x)
        if cause is not None:
            raise_stop(cause, t + h, x, rec.result(attrs))
    return rec.result(attrs)
