"""Oracle: the numpy plant right-hand side and the classic RK4 step, frozen."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from vfoadr.geometry import eta_dot

from .plant import vehicle_dynamics

Array = NDArray[np.float64]
COS_THETA_MIN = 1e-6


def plant_rhs(t: float, x: Array, tau: Array, params, env) -> Array:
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
