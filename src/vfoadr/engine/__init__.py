"""The compiled fast path: one numba kernel of the whole closed loop, for single runs and batches.

The kernel (controller step of SPEC §5, RK4 plant step, metric accumulation) is the same
algorithm as the numpy reference in :mod:`vfoadr.control` and :mod:`vfoadr.simulation`, which
stays the oracle: the tests check the two against each other. It is compiled per path (from the
path's symbolic derivatives) and cached on disk, and a batch runs its independent runs on all
cores with ``numba.prange``.

Cases the kernel does not cover (a Python-callable path, a measurement model, a user-function
current or wrench) are reported by :func:`unsupported_reason`; callers then use the reference.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import DivergenceError, SingularityError
from ..simulation.closed_loop import CLOSED_LOOP_SIGNALS
from ..simulation.integrators import COS_THETA_MIN, _check_common
from ..simulation.metrics import METRIC_LABELS, Windows, window_label
from ..simulation.results import SimulationResult
from . import _layout as L
from ._codegen import cache_dir, compile_path, warm_up
from ._pack import pack_run, unsupported_reason

__all__ = [
    "BatchResult",
    "Case",
    "cache_dir",
    "prepare",
    "run_batch",
    "simulate_fast",
    "unsupported_reason",
]

Array = NDArray[np.float64]
_STATUS = {
    L.STATUS_OK: "completed",
    L.STATUS_SINGULAR: "pitch-singularity",
    L.STATUS_NONFINITE: "non-finite",
}


@dataclass(frozen=True)
class Case:
    """One run of a batch.

    Parameters
    ----------
    vehicle : VehicleParams
    path : ExpressionPath
        All cases of one :func:`run_batch` call may use different paths; each distinct path has
        its own compiled kernel.
    params : ControllerParams
    eta0, nu0 : array_like, shape (6,)
    t_final : float
    env : Environment, optional
        Constant or Gauss-Markov current, constant wrench.
    windows : Windows, optional
        Two averaging windows and a sup window (default the paper's).
    measurement : MeasurementNoise, optional
        Noise, bias and wrapped yaw on the measured η.
    """

    vehicle: Any
    path: Any
    params: Any
    eta0: ArrayLike
    nu0: ArrayLike = (0.0,) * 6
    t_final: float = 100.0
    env: Any = None
    windows: Windows | None = None
    measurement: Any = None


@dataclass
class BatchResult:
    """Per-run outcome of :func:`run_batch`.

    Attributes
    ----------
    metrics : list of dict
        Table-2 metrics of each run (same layout as ``result.attrs["metrics"]``).
    status : list of str
        ``"completed"``, ``"pitch-singularity"`` or ``"non-finite"``.
    stop_time : ndarray
        Time each run ended (its horizon when completed).
    results : list of SimulationResult or None
        Decimated trajectories, when asked for.
    compile_seconds : float
        Time spent compiling or loading kernels in this call.
    run_seconds : float
        Wall time of the kernels themselves.
    """

    metrics: list[dict[str, Any]]
    status: list[str]
    stop_time: Array
    results: list[SimulationResult] | None = None
    compile_seconds: float = 0.0
    run_seconds: float = 0.0
    cache_hits: list[bool] = field(default_factory=list)


def _metrics_dict(m: Array, windows: Windows, freeze_t_off: float) -> dict[str, Any]:
    means = {}
    for wi, (t1, t2) in enumerate(windows.averages):
        c = m[14 + wi]
        vals = m[7 * wi : 7 * wi + 7] / c if c else np.full(7, math.nan)
        means[window_label(t1, t2)] = {
            k: float(v) for k, v in zip(METRIC_LABELS, vals, strict=True)
        }
    sup = [float(v) if v != -math.inf else math.nan for v in m[16:18]]
    return {
        "window_means": means,
        "sup": {
            "e_2pi": sup[0],
            "e_p": sup[1],
            "window": window_label(*windows.sup).replace("(", "["),
        },
        "freeze_count": int(m[18]),
        "freeze_after_t_off": int(m[19]),
    }


def _log_to_result(log: Array, rows: int, attrs: dict[str, Any]) -> SimulationResult:
    data = log[:rows]
    signals: dict[str, Array] = {}
    col = 0
    for spec in CLOSED_LOOP_SIGNALS:
        signals[spec.name] = data[:, col : col + spec.size].copy()
        col += spec.size
    return SimulationResult(
        data[:, col].copy(), signals, {s.name: s for s in CLOSED_LOOP_SIGNALS}, attrs
    )


def prepare(path: Any) -> tuple[float, bool]:
    """Compile the kernel of a path now (or load it from the disk cache).

    Parameters
    ----------
    path : ExpressionPath

    Returns
    -------
    seconds : float
        Time taken.
    from_cache : bool
        Whether the machine code was loaded from the cache.
    """
    compiled = compile_path(path)
    P = np.zeros((1, L.N_PARAMS))
    P[0, L.H] = 1.0
    return warm_up(compiled, P, np.zeros((1, 1, 3)))


def run_batch(
    cases: Sequence[Case],
    *,
    log: bool = False,
    decimation: int = 100,
) -> BatchResult:
    """Run independent closed-loop cases with the compiled kernel, in parallel over the runs.

    Parameters
    ----------
    cases : sequence of Case
    log : bool
        Keep decimated trajectories (memory grows with B × steps / decimation).
    decimation : int
        Keep every ``decimation``-th sample when logging.

    Returns
    -------
    BatchResult
    """
    if decimation < 1:
        raise ValueError(f"decimation must be >= 1, got {decimation}")
    B = len(cases)
    rows_P = np.zeros((B, L.N_PARAMS))
    grids_list = []
    windows_list = []
    for b, c in enumerate(cases):
        reason = unsupported_reason(c.path, c.env, c.measurement, c.windows)
        if reason is not None:
            raise ValueError(f"case {b}: the compiled engine cannot run it: {reason}")
        eta0, nu0, _ = _check_common(c.eta0, c.nu0, c.t_final, c.params.h)
        rows_P[b], grid = pack_run(
            c.vehicle, c.path, c.params, eta0, nu0, c.t_final, c.env, c.windows, c.measurement
        )
        grids_list.append(grid)
        windows_list.append(c.windows or Windows())
    n_grid = max(g.shape[0] for g in grids_list) if grids_list else 1
    grids = np.zeros((B, n_grid, 3))
    for b, g in enumerate(grids_list):
        grids[b, : g.shape[0]] = g
        grids[b, g.shape[0] :] = g[-1]
    n_max = int(rows_P[:, L.N_STEPS].max()) if B else 0
    n_rows = n_max // decimation + 2 if log else 0
    logs = np.zeros((B, n_rows, L.N_LOG))
    metrics = np.zeros((B, L.N_METRICS))
    status = np.zeros(B, dtype=np.int64)
    t_stop = np.zeros(B)
    rows = np.zeros(B, dtype=np.int64)

    # group by path: one kernel each
    groups: dict[str, list[int]] = {}
    compiled = {}
    for b, c in enumerate(cases):
        cp = compile_path(c.path)
        compiled[cp.key] = cp
        groups.setdefault(cp.key, []).append(b)
    compile_s = 0.0
    hits = []
    run_s = 0.0
    for key, idx in groups.items():
        cp = compiled[key]
        sel = np.array(idx)
        sec, hit = warm_up(cp, rows_P[sel], grids[sel])
        compile_s += sec
        hits.append(hit)
        Pg = np.ascontiguousarray(rows_P[sel])
        Gg = np.ascontiguousarray(grids[sel])
        lg = np.ascontiguousarray(logs[sel])
        mg = np.zeros((len(idx), L.N_METRICS))
        sg = np.zeros(len(idx), dtype=np.int64)
        tg = np.zeros(len(idx))
        rg = np.zeros(len(idx), dtype=np.int64)
        t0 = time.perf_counter()
        cp.module.run_batch(Pg, Gg, decimation, lg, mg, sg, tg, rg)
        run_s += time.perf_counter() - t0
        logs[sel], metrics[sel], status[sel], t_stop[sel], rows[sel] = lg, mg, sg, tg, rg

    out_metrics = [
        _metrics_dict(metrics[b], windows_list[b], cases[b].params.t_off) for b in range(B)
    ]
    results = None
    if log:
        results = []
        for b, c in enumerate(cases):
            attrs = {
                "vehicle": c.vehicle.name,
                "path": getattr(c.path, "name", "path"),
                "h": c.params.h,
                "t_final": c.t_final,
                "engine": "fast",
                "integrator": "rk4",
                "status": "completed" if status[b] == 0 else "stopped",
                "metrics": out_metrics[b],
            }
            if status[b] != 0:
                attrs["stop_reason"] = _STATUS[int(status[b])]
                attrs["stop_time"] = float(t_stop[b])
            results.append(_log_to_result(logs[b], int(rows[b]), attrs))
    return BatchResult(
        out_metrics, [_STATUS[int(s)] for s in status], t_stop, results, compile_s, run_s, hits
    )


def simulate_fast(
    vehicle: Any,
    path: Any,
    params: Any,
    eta0: ArrayLike,
    nu0: ArrayLike = (0.0,) * 6,
    *,
    t_final: float,
    env: Any = None,
    measurement: Any = None,
    decimation: int = 1,
    windows: Windows | None = None,
) -> SimulationResult:
    """The compiled counterpart of :func:`~vfoadr.simulation.closed_loop.simulate_closed_loop`.

    Same arguments (the measurement model must be a
    :class:`~vfoadr.measurement.MeasurementNoise`) and the same result; raises the same
    :class:`~vfoadr.errors.SingularityError` / :class:`~vfoadr.errors.DivergenceError`.

    Returns
    -------
    SimulationResult
    """
    br = run_batch(
        [Case(vehicle, path, params, eta0, nu0, t_final, env, windows, measurement)],
        log=True,
        decimation=decimation,
    )
    res = br.results[0]  # type: ignore[index]
    res.attrs["compile_seconds"] = br.compile_seconds
    st = br.status[0]
    if st == "pitch-singularity":
        t = float(br.stop_time[0])
        raise SingularityError(
            f"pitch singularity at t = {t:.4f} s: |cos θ| < {COS_THETA_MIN:g}; Euler angles are "
            "undefined there (Remark 1)",
            time=t,
            cause=st,
            result=res,
        )
    if st == "non-finite":
        t = float(br.stop_time[0])
        raise DivergenceError(
            f"state became non-finite at t = {t:.4f} s (the closed loop or the plant blew up)",
            time=t,
            cause=st,
            result=res,
        )
    return res
