"""Closed-loop simulation of the VFO-ADR controller and a vehicle (SPEC §5 step order).

At each t_k = k h: measure η_k (optionally through a measurement model), run one controller step,
log, then advance the plant from t_k to t_k + h with RK4 and the applied input held.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..control.controller import (
    ControllerParams,
    LevelSurfacePath,
    controller_step,
    initial_state,
)
from ..environment import Environment
from ..errors import ParameterError
from ..progress import NoProgress, ProgressMeter
from ..vehicles.rigid_body import VehicleParams
from .integrators import _check_common, check_state, plant_rhs, raise_stop, rk4_step
from .metrics import MetricAccumulator, Windows
from .results import ETA, NU, TAU, Recorder, Signal, SimulationResult

__all__ = ["CLOSED_LOOP_SIGNALS", "Measurement", "simulate_closed_loop"]

Array = NDArray[np.float64]
Measurement = Callable[[float, Array], ArrayLike]

CLOSED_LOOP_SIGNALS: tuple[Signal, ...] = (
    ETA,
    NU,
    TAU,
    Signal(
        "nu_c",
        ("u_c", "v_c", "w_c", "p_c", "q_c", "r_c"),
        ("m/s",) * 3 + ("rad/s",) * 3,
        "commanded body velocity ν_c (after command scaling)",
    ),
    Signal("e_p", ("s1", "s2"), ("-", "-"), "position error e_p = [s₁(p), s₂(p)] (19)"),
    Signal(
        "e_o",
        ("e_phi", "e_theta", "e_psi"),
        ("rad",) * 3,
        "orientation error [φ_d − φ, θ_d − θ, wrap(ψ_d − ψ)] (20)",
    ),
    Signal(
        "e_aux", ("e_theta_a", "e_psi_a"), ("rad", "rad"), "auxiliary errors θ_a − θ, ψ_a − ψ (48)"
    ),
    Signal(
        "eps_hat",
        ("x", "y", "z", "phi", "theta", "psi"),
        ("m/s",) * 3 + ("rad/s",) * 3,
        "ESO estimate ε̂ of the error velocity d(η_c − η)/dt",
    ),
    Signal(
        "d_hat",
        ("x", "y", "z", "phi", "theta", "psi"),
        ("m/s²",) * 3 + ("rad/s²",) * 3,
        "ESO estimate d̂ of the total disturbance",
    ),
    Signal("delta", ("delta_p", "delta_o"), ("-", "-"), "drift-compensation gains δ_p, δ_o"),
    Signal(
        "flags",
        ("frozen", "scale"),
        ("-", "-"),
        "Remark-8 freeze (1 = held) and the command scaling factor s",
    ),
)


def simulate_closed_loop(
    vehicle: VehicleParams,
    path: LevelSurfacePath,
    params: ControllerParams,
    eta0: ArrayLike,
    nu0: ArrayLike = (0.0,) * 6,
    *,
    t_final: float,
    env: Environment | None = None,
    measurement: Measurement | None = None,
    decimation: int = 1,
    windows: Windows | None = None,
    progress: ProgressMeter | None = None,
) -> SimulationResult:
    """Simulate the VFO-ADR closed loop.

    Parameters
    ----------
    vehicle : VehicleParams
        The plant.
    path : LevelSurfacePath
        Path to follow.
    params : ControllerParams
        Controller settings; ``params.h`` is the step of both controller and plant.
    eta0, nu0 : array_like, shape (6,)
        Initial configuration and body velocity.
    t_final : float
        Horizon (s), a whole number of steps.
    env : Environment, optional
        Currents and external wrench acting on the plant.
    measurement : callable, optional
        ``measurement(t, eta) -> eta_measured`` (noise, bias, wrapping); default: exact.
    decimation : int
        Log every ``decimation``-th sample (metrics always use every sample).
    windows : Windows, optional
        Metric windows; default the paper's (40, 50] and (90, 100].
    progress : ProgressMeter, optional
        Receives progress in steps.

    Returns
    -------
    SimulationResult
        The signals of :data:`CLOSED_LOOP_SIGNALS`; ``result.attrs["metrics"]`` holds the
        metrics accumulated over every sample.

    Raises
    ------
    SingularityError, DivergenceError
        When the run stops; ``err.result`` holds what was computed (with its metrics so far).
    """
    eta0, nu0, n = _check_common(eta0, nu0, t_final, params.h)
    if decimation < 1:
        raise ParameterError("decimation", f"must be an integer >= 1, got {decimation!r}")
    h = params.h
    meter = progress or NoProgress()
    rec = Recorder(CLOSED_LOOP_SIGNALS, n + 2, decimation)
    acc = MetricAccumulator(windows or Windows())
    attrs: dict[str, object] = {
        "vehicle": vehicle.name,
        "path": getattr(path, "name", type(path).__name__),
        "h": h,
        "t_final": t_final,
        "engine": "reference",
        "integrator": "rk4",
        "status": "completed",
    }
    state = initial_state(eta0 if measurement is None else measurement(0.0, eta0))
    gamma = vehicle.gamma
    x = np.concatenate([eta0, nu0])
    meter.start(n, "closed loop")
    try:
        for k in range(n + 1):
            t = k * h
            eta_m = x[:6] if measurement is None else np.asarray(measurement(t, x[:6].copy()))
            out = controller_step(params, path, gamma, state, eta_m, t)
            state = out.state
            d = out.diagnostics
            acc.add(t, d.e_p, d.e_o, d.e_theta_a, d.e_psi_a, out.nu_c, out.tau_applied, d.frozen)
            if rec.wants(k) or k == n:
                rec.record(
                    t,
                    {
                        "eta": x[:6],
                        "nu": x[6:],
                        "tau": out.tau_applied,
                        "nu_c": out.nu_c,
                        "e_p": d.e_p,
                        "e_o": d.e_o,
                        "e_aux": (d.e_theta_a, d.e_psi_a),
                        "eps_hat": d.eps_hat,
                        "d_hat": d.d_hat,
                        "delta": (d.delta_p, d.delta_o),
                        "flags": (float(d.frozen), d.scale),
                    },
                )
            if k == n:
                break
            tau_k = out.tau_applied
            x = rk4_step(lambda s, y, tau_k=tau_k: plant_rhs(s, y, tau_k, vehicle, env), t, x, h)
            cause = check_state(t + h, x)
            if cause is not None:
                attrs["metrics"] = acc.result()
                raise_stop(cause, t + h, x, rec.result(attrs))
            if k % 2000 == 0:
                meter.update(k)
        meter.update(n)
    finally:
        meter.close()
    attrs["metrics"] = acc.result()
    return rec.result(attrs)
