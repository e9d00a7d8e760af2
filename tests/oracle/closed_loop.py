"""Oracle: the project's numpy closed loop (SPEC §5 step order), frozen and independent.

It uses only the numpy oracle modules beside it (controller step, plant, RK4, metrics, noise)
and returns plain arrays, so that tests compare :mod:`vfoadr.core` against a second, separately
written implementation of the same specification.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .controller import controller_step, initial_state
from .integrators import check_state, plant_rhs, rk4_step
from .metrics import MetricAccumulator
from .noise import measure

#: Logged signals, in the order of :data:`vfoadr.engine.CLOSED_LOOP_SIGNALS`.
SIGNALS = ("eta", "nu", "tau", "nu_c", "e_p", "e_o", "e_aux", "flags", "eps_hat", "d_hat", "delta")


@dataclass
class OracleRun:
    """What the oracle loop computed: signals per sample, metrics, and how it ended."""

    t: list[float] = field(default_factory=list)
    signals: dict[str, list[np.ndarray]] = field(default_factory=lambda: {s: [] for s in SIGNALS})
    metrics: dict | None = None
    status: str = "completed"
    stop_time: float | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        return np.array(self.signals[name])


def run(
    vehicle,
    path,
    params,
    eta0,
    nu0=(0.0,) * 6,
    *,
    t_final: float,
    env=None,
    noise=None,
    windows=((40.0, 50.0), (90.0, 100.0)),
    sup=(90.0, 100.0),
    t_off=None,
) -> OracleRun:
    """Simulate the closed loop with the numpy oracle.

    ``noise`` is ``(std, bias, seed, wrap_yaw)`` or None; ``t_off`` (freeze counting) defaults
    to the controller's.
    """
    h = params.h
    n = round(t_final / h)
    x = np.concatenate([np.asarray(eta0, float), np.asarray(nu0, float)])
    acc = MetricAccumulator(windows, sup, params.t_off if t_off is None else t_off)
    out = OracleRun()

    def meas(k, eta):
        return eta.copy() if noise is None else measure(*noise, k, eta)

    state = initial_state(meas(0, x[:6]))
    gamma = vehicle.gamma
    for k in range(n + 1):
        t = k * h
        o = controller_step(params, path, gamma, state, meas(k, x[:6]), t)
        state = o.state
        d = o.diagnostics
        acc.add(t, d.e_p, d.e_o, d.e_theta_a, d.e_psi_a, o.nu_c, o.tau_applied, d.frozen)
        row = {
            "eta": x[:6].copy(),
            "nu": x[6:].copy(),
            "tau": o.tau_applied,
            "nu_c": o.nu_c,
            "e_p": d.e_p,
            "e_o": d.e_o,
            "e_aux": np.array([d.e_theta_a, d.e_psi_a]),
            "flags": np.array([float(d.frozen), d.scale]),
            "eps_hat": d.eps_hat,
            "d_hat": d.d_hat,
            "delta": np.array([d.delta_p, d.delta_o]),
        }
        out.t.append(t)
        for s in SIGNALS:
            out.signals[s].append(np.asarray(row[s], dtype=float))
        if k == n:
            break
        tau_k = o.tau_applied
        x = rk4_step(lambda s, y, tau_k=tau_k: plant_rhs(s, y, tau_k, vehicle, env), t, x, h)
        cause = check_state(t + h, x)
        if cause is not None:
            out.status, out.stop_time = cause, t + h
            break
    out.metrics = acc.result()
    return out
