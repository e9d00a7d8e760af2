"""Integration of the plant alone, outside the controller (SPEC §2).

The default is classic fixed-step RK4 with the input held over each step (sample-and-hold), the
same compiled step the closed loop uses (:func:`vfoadr.core.loop.rk4_step` on
:func:`vfoadr.core.rigid_body.rhs`). An adaptive ``scipy.integrate.solve_ivp`` integration of the
same sample-and-hold system serves as the reference in tests. A wrench given as a user function
is sampled at every t_k and held over the step, like the input.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import rigid_body
from ..core.status import COS_THETA_MIN, STATUS_NAMES, STATUS_OK, state_status, stop_message
from ..environment import ConstantWrench, Environment
from ..errors import DivergenceError, ParameterError, SingularityError
from ..progress import NoProgress, ProgressMeter
from ..vehicles.rigid_body import VehicleParams
from .results import ETA, NU, TAU, Recorder, SimulationResult

__all__ = [
    "COS_THETA_MIN",
    "Plant",
    "TauLaw",
    "check_decimation",
    "check_state",
    "module_rk4_step",
    "plant_rhs",
    "simulate",
    "simulate_adaptive",
    "step_count",
]

Array = NDArray[np.float64]
TauLaw = Callable[[float, Array, Array], ArrayLike]


class Plant:
    """A vehicle and its environment packed once for the core: ẋ and RK4 steps from Python.

    Parameters
    ----------
    vehicle : VehicleParams
        The vehicle (packed by :func:`vfoadr.core.rigid_body.pack`).
    env : Environment, optional
        Current and external wrench (None: still water, no wrench).
    h : float
        Step (s), for sampling a current given as a function of time at the RK4 stage times.
    t_final : float
        Horizon of that sampling (s).
    """

    def __init__(
        self,
        vehicle: VehicleParams,
        env: Environment | None = None,
        h: float = 1e-3,
        t_final: float = 0.0,
    ) -> None:
        self.row, self.grid = rigid_body.pack(vehicle, env, h, t_final)
        # a sea's per-step state (SPEC §22.3): started at the first step's state, then brought
        # to each step's (t, x) before the step, as the loop does
        self._sea = self.row[rigid_body.ROW.at.SEA_ON] != 0.0
        self._sea_started = False
        wrench = None if env is None else env.wrench
        self._wrench = None if wrench is None or isinstance(wrench, ConstantWrench) else wrench
        self._dx = np.zeros(rigid_body.NX)
        self._K = np.zeros(5 * rigid_body.NX)
        self._u = np.zeros(rigid_body.NU)

    def hold(self, t: float, x: Array) -> None:
        """Sample a user wrench at (t, η, ν) and hold it until the next call.

        Does nothing for no wrench or a constant one.

        Parameters
        ----------
        t : float
            Time (s).
        x : ndarray, shape (12,)
            Plant state [η, ν] (m, rad, m/s, rad/s).
        """
        if self._wrench is not None:
            w = np.asarray(self._wrench(t, x[:6].copy(), x[6:12].copy()), dtype=float)
            self.row[rigid_body.ROW.slice("WRENCH")] = w.reshape(6)

    def environment(self, t: float, x: Array) -> tuple[float, float]:
        """Bring a sea to the step's (t, x): the plant contract's ``environment`` (SPEC §22.3).

        The first call starts the sea at (t, x) (the plant contract's ``init``). Without a sea
        it does nothing.

        Parameters
        ----------
        t : float
            Time of the step (s).
        x : ndarray, shape (12,)
            Plant state [η, ν].

        Returns
        -------
        (float, float)
            Whether a sea is on (1.0 or 0.0) and the incident wave's pressure head at the body
            origin (m).
        """
        if not self._sea:
            return 0.0, 0.0
        xx = np.ascontiguousarray(x, dtype=float)
        if not self._sea_started:
            rigid_body.init(self.row, self.grid, xx)
            self._sea_started = True
        on, head = rigid_body.environment(self.row, self.grid, float(t), xx)
        return float(on), float(head)

    def rhs(self, t: float, x: ArrayLike, tau: ArrayLike) -> Array:
        """ẋ = [η̇, ν̇] at (t, x) with the command τ (Γ applied by the plant).

        Parameters
        ----------
        t : float
            Time (s).
        x : array_like, shape (12,)
            Plant state [η, ν] (m, rad, m/s, rad/s).
        tau : array_like, shape (6,)
            Commanded generalised force τ (N, N m).

        Returns
        -------
        ndarray, shape (12,)
            The derivative [η̇, ν̇] (a new array).
        """
        xx = np.ascontiguousarray(x, dtype=float)
        self._u[:] = tau
        rigid_body.rhs(self.row, self.grid, float(t), xx, 0, self._u, self._dx, 0, self._dx)
        return self._dx.copy()

    def step(self, t: float, x: Array, tau: ArrayLike, h: float) -> None:
        """Advance x from t to t + h in place (RK4, τ held).

        Parameters
        ----------
        t : float
            Time at the start of the step (s).
        x : ndarray, shape (12,)
            Plant state [η, ν], overwritten with the state at t + h.
        tau : array_like, shape (6,)
            Generalised force τ held over the step (N, N m).
        h : float
            Step (s).
        """
        from ..core.loop import rk4_step

        if self._sea:
            self.environment(t, x)
        self._u[:] = tau
        rk4_step(self.row, self.grid, float(t), float(h), x, self._u, self._K)


def module_rk4_step(
    module: Any, P: Array, grid: Array, t: float, h: float, x: Array, ua: Array
) -> None:
    """Advance x from t to t + h in place: one classic RK4 step of a plant module's ``rhs``.

    The arithmetic of :func:`vfoadr.core.loop.rk4_step` (stage states x + c h k, c = ½, ½, 1,
    then x + h/6 (k₁ + 2k₂ + 2k₃ + k₄)), for any module of the plant contract called from
    Python (the simulated vehicle of software-in-the-loop runs, the node's actuator model).

    Parameters
    ----------
    module : module
        A plant module (``NX``, ``rhs``), e.g. :mod:`vfoadr.core.remus_actuated`.
    P, grid : ndarray
        Its parameter row and environment grid (its ``pack``).
    t : float
        Time at the start of the step (s).
    h : float
        Step (s).
    x : ndarray, shape (module.NX,)
        The state, overwritten with the state at t + h.
    ua : ndarray
        The plant's held input (its ``command``'s set-points), held over the step.
    """
    n = module.NX
    K = np.empty((4, n))
    work = np.empty(5 * n)
    for s in range(4):
        c = 0.0 if s == 0 else (1.0 if s == 3 else 0.5)
        src = x if s == 0 else x + c * h * K[s - 1]
        d = np.empty(n)
        module.rhs(P, grid, t + c * h, np.ascontiguousarray(src), 0, ua, d, 0, work)
        K[s] = d
    x[:] = x + (h / 6.0) * (K[0] + 2.0 * K[1] + 2.0 * K[2] + K[3])


def plant_rhs(
    t: float, x: Array, tau: Array, params: VehicleParams, env: Environment | None
) -> Array:
    """Right-hand side of the plant state x = [η, ν] (12,), from the compiled core.

    Packs the vehicle on every call; for many calls build a :class:`Plant` once.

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
        Disturbances (a current given as a function of time is evaluated at t).

    Returns
    -------
    ndarray, shape (12,)
        The derivative ẋ = [η̇, ν̇].
    """
    plant = Plant(params, _at_time(env, t))
    plant.hold(t, np.asarray(x, dtype=float))
    return plant.rhs(t, x, tau)


def _at_time(env: Environment | None, t: float) -> Environment | None:
    # a function-of-time current frozen at t, for a single evaluation of the plant
    from ..environment import ConstantCurrent, GaussMarkovCurrent

    if env is None or env.current is None:
        return env
    if isinstance(env.current, ConstantCurrent | GaussMarkovCurrent):
        return env
    v, a = env.current(t)
    return Environment(
        current=_Frozen(np.asarray(v, float), np.asarray(a, float)), wrench=env.wrench
    )


class _Frozen:
    def __init__(self, v: Array, a: Array) -> None:
        self.v, self.a = v, a

    def __call__(self, t: float) -> tuple[Array, Array]:
        return self.v, self.a


def check_state(t: float, x: Array) -> str | None:
    """Why the state ``x = [η, ν, ...]`` cannot go on, or ``None`` when it can.

    Parameters
    ----------
    t : float
        Time (s).
    x : ndarray
        State whose first 12 entries are η and ν.

    Returns
    -------
    str or None
        ``"non-finite"`` or ``"pitch-singularity"``.
    """
    st = state_status(np.ascontiguousarray(x, dtype=float))
    return None if st == STATUS_OK else STATUS_NAMES[int(st)]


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
    cls = SingularityError if cause == "pitch-singularity" else DivergenceError
    raise cls(stop_message(cause, t), time=t, cause=cause, result=result)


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
    return eta0, nu0, step_count(t_final, h)


def check_decimation(decimation: Any) -> int:
    """A validated log decimation (an integer >= 1).

    Parameters
    ----------
    decimation : int
        Log every n-th sample; a bool or a non-integer is refused.

    Returns
    -------
    int
        ``decimation`` as a Python int.

    Raises
    ------
    ParameterError
        For anything but an integer >= 1.
    """
    if isinstance(decimation, bool) or not isinstance(decimation, int | np.integer):
        raise ParameterError("decimation", f"must be an integer >= 1, got {decimation!r}")
    if decimation < 1:
        raise ParameterError("decimation", f"must be an integer >= 1, got {decimation!r}")
    return int(decimation)


def step_count(t_final: float, h: float) -> int:
    """The number of steps h in the horizon t_final, which must be a whole number of them.

    Parameters
    ----------
    t_final : float
        Horizon (s), >= 0.
    h : float
        Step (s), > 0.

    Returns
    -------
    int
        ``round(t_final / h)``.

    Raises
    ------
    ParameterError
        For a step or horizon out of range, too many steps (2⁶² or more), or a horizon that
        is not a whole number of steps (to 1e-9 relative).
    """
    if not (math.isfinite(h) and h > 0):
        raise ParameterError("h", f"step must be > 0 s, got {h!r}")
    if not (math.isfinite(t_final) and t_final >= 0):
        raise ParameterError("t_final", f"must be >= 0 s, got {t_final!r}")
    ratio = t_final / h
    if not ratio < 2.0**62:  # inf for a subnormal h: the count would not fit an integer
        raise ParameterError("t_final", f"t_final / h = {ratio:.3g} steps is too many (h = {h!r})")
    n = round(ratio)
    if abs(n * h - t_final) > 1e-9 * max(1.0, t_final):
        raise ParameterError("t_final", f"must be a whole number of steps h = {h} (got {t_final})")
    return n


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
        When ``|cos θ| < 1e-6``; ``err.result`` holds what was computed.
    DivergenceError
        When the state becomes non-finite; ``err.result`` holds what was computed.
    """
    eta0, nu0, n = _check_common(eta0, nu0, t_final, h)
    decimation = check_decimation(decimation)
    law = _tau_law(tau)
    meter = progress or NoProgress()
    rec = Recorder((ETA, NU, TAU), n + 2, decimation)
    attrs = {"vehicle": vehicle.name, "h": h, "integrator": "rk4", "status": "completed"}
    x = np.concatenate([eta0, nu0])
    plant = Plant(vehicle, env, h, t_final)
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
            plant.hold(t, x)
            plant.step(t, x, tau_k, h)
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
    cur = None if env is None else env.current
    from ..environment import ConstantCurrent, GaussMarkovCurrent

    if cur is not None and not isinstance(cur, ConstantCurrent | GaussMarkovCurrent):
        raise ParameterError(
            "env.current",
            "the adaptive reference takes a constant or Gauss-Markov current (a function of time "
            "is sampled at RK4 stage times only)",
        )
    plant = Plant(vehicle, env, h, t_final)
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
        plant.hold(t, x)
        sol = solve_ivp(
            lambda s, y, tau_k=tau_k: plant.rhs(s, y, tau_k),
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
