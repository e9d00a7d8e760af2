"""Controller-independent metrics of a run: distance to the path, progress, effort, saturation.

Every controller (VFO-ADR and the parametric baselines) is scored by the same numbers, computed
from the logged positions against the path's parametric twin (:mod:`vfoadr.paths.twin`): the
Euclidean distance to the curve by projection (a whole-curve search for the first sample, then a
window that follows the previous foot point, :meth:`ParametricTwin.track`), its mean, RMS and
maximum over a time window, the convergence time, the along-track speed ds*/dt, the control
effort from the logged command and the time spent saturated. SPEC: "Parametric twin and
distance to the path".
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from .results import SimulationResult

if TYPE_CHECKING:
    from ..paths._base import Path
    from ..paths.twin import ParametricTwin

__all__ = ["common_metrics", "nav_cross_error", "track_path", "twin_for_result"]

Array = NDArray[np.float64]


def _positions(result: SimulationResult) -> Array:
    if not isinstance(result, SimulationResult):
        raise ParameterError("result", f"must be a SimulationResult, got {type(result).__name__}")
    if "eta" not in result:
        raise ParameterError("result", "has no 'eta' signal (the logged positions)")
    p = np.asarray(result["eta"][:, :3], dtype=float)
    if p.shape[0] == 0:
        raise ParameterError("result", "has no samples")
    if not np.all(np.isfinite(p)):
        k = int(np.flatnonzero(~np.all(np.isfinite(p), axis=1))[0])
        raise ParameterError(
            "result", f"position at sample {k} (t = {result.t[k]:g}) is not finite"
        )
    return p


def twin_for_result(
    result: SimulationResult, path: Path, *, ds: float = 0.05, margin: float | None = None
) -> ParametricTwin:
    """The twin of ``path`` that covers a run: traced around the start, as far as it went.

    The curve is traced from the projection of the first logged position, ``margin`` back and
    ``margin`` + (distance travelled) + ``margin`` forward, along the path's direction of
    motion; a closed curve closes.

    Parameters
    ----------
    result : SimulationResult
        A run with the ``eta`` signal.
    path : Path
        The level-surface path the run followed.
    ds : float, optional
        Knot spacing (m).
    margin : float, optional
        Extra arc length at both ends (m); default a quarter of the distance travelled, at
        least 1 m.

    Returns
    -------
    ParametricTwin
        The traced arc-length table of the path around the run, knots ``ds`` apart.

    Raises
    ------
    PathError, ParameterError
        As :func:`vfoadr.paths.trace_twin`.
    """
    from ..paths.twin import trace_twin

    p = _positions(result)
    travelled = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
    extra = max(1.0, 0.25 * travelled) if margin is None else float(margin)
    if not (math.isfinite(extra) and extra > 0.0):
        raise ParameterError("margin", f"must be a finite positive length, got {margin!r}")
    back = trace_twin(path, p[0], length=extra, ds=ds, direction=-1)
    forward = travelled + 2.0 * extra
    if back.closed:
        return trace_twin(path, p[0], length=forward, ds=ds)
    return trace_twin(path, back.points[-1], length=forward + extra, ds=ds)


def track_path(
    result: SimulationResult, twin: ParametricTwin, *, window: float | None = None
) -> tuple[Array, Array]:
    """Foot-point arc length and distance to the path of every logged position.

    Parameters
    ----------
    result : SimulationResult
        A run with the ``eta`` signal.
    twin : ParametricTwin
        The path's twin.
    window : float, optional
        Base half-width of the tracking window (m), see :meth:`ParametricTwin.track`.

    Returns
    -------
    s_star : ndarray, shape (N,)
        Arc length of the nearest curve point (unwrapped over laps of a closed curve).
    distance : ndarray, shape (N,)
        Euclidean distance to the curve (m).
    """
    return twin.track(_positions(result), window=window)


def _window_mask(
    t: Array, window: tuple[float, float] | None
) -> tuple[NDArray[np.bool_], float, float]:
    if window is None:
        return np.ones(t.shape, dtype=bool), float(t[0]), float(t[-1])
    try:
        t0, t1 = (float(v) for v in window)
    except (TypeError, ValueError):
        raise ParameterError("window", f"must be a pair (t0, t1), got {window!r}") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
        raise ParameterError("window", f"must be finite with t0 < t1, got ({t0:g}, {t1:g})")
    mask = (t > t0) & (t <= t1)
    if not np.any(mask):
        raise ParameterError("window", f"({t0:g}, {t1:g}] holds no samples of the run")
    return mask, t0, t1


def common_metrics(
    result: SimulationResult,
    twin: ParametricTwin | Path,
    *,
    window: tuple[float, float] | None = None,
    threshold: float = 0.1,
    track_window: float | None = None,
    saturation_signal: str = "saturated",
    saturated: Any = None,
) -> dict[str, Any]:
    """The controller-independent metrics of a run, as one flat row.

    Parameters
    ----------
    result : SimulationResult
        A run: ``eta`` is needed; ``tau`` (the applied Γτ) gives the effort and a signal named
        ``saturation_signal`` (nonzero = saturated, any number of columns) the saturated time.
    twin : ParametricTwin or Path
        The path's twin; a level-surface path is traced first (:func:`twin_for_result`).
    window : (t0, t1), optional
        Samples with t0 < t <= t1 (the core's window convention) enter the window statistics;
        default: all samples.
    threshold : float, optional
        Distance (m) for the convergence time.
    track_window : float, optional
        Base half-width of the projection window (m), see :meth:`ParametricTwin.track`.
    saturation_signal : str, optional
        Name of the per-sample saturation flag signal.
    saturated : array_like, shape (N,) or (N, k), optional
        Per-sample saturation flags given directly (nonzero = saturated), in place of a signal.

    Returns
    -------
    dict
        ``t0``, ``t1``, ``samples`` (in the window); ``distance_mean``, ``distance_rms``,
        ``distance_max`` (m, window) and ``distance_final`` (m, last sample);
        ``convergence_time`` (s: the first sample time from which every later sample of the
        run is below ``threshold``; NaN if the last one is not) and ``threshold``;
        ``progress`` (m: s* at the window's last sample minus s* at its first) and
        ``along_track_speed`` (m/s: mean over the window of ds*/dt, by central differences);
        ``tau_mean`` (mean over the window of ‖Γτ‖, the norm of the six generalised forces)
        and ``tau_sq_integral`` (∫‖Γτ‖² dt over the window by the trapezoid rule, the sample
        before the window included), NaN without ``tau``; ``saturation_logged`` (bool),
        ``saturated_time`` (s: Σ (t_k - t_{k-1}) over the saturated samples k of the window:
        a sample stands for the interval that ends at it) and ``saturated_fraction`` (of the
        window's time), NaN when not logged;
        ``status``, ``stop_reason`` (None when completed) and ``stop_time`` (NaN when
        completed). ``pandas.DataFrame([row])`` makes a table row of it.

    Raises
    ------
    ParameterError
        If the result has no finite positions, the window is empty or invalid, or the threshold
        is not a positive number.
    """
    from ..paths.twin import ParametricTwin

    if isinstance(threshold, bool) or not isinstance(threshold, int | float):
        raise ParameterError("threshold", f"must be a positive number, got {threshold!r}")
    if not (math.isfinite(threshold) and threshold > 0.0):
        raise ParameterError("threshold", f"must be a finite positive distance, got {threshold!r}")
    p = _positions(result)
    t = np.asarray(result.t, dtype=float)
    mask, t0, t1 = _window_mask(t, window)
    if not isinstance(twin, ParametricTwin):
        twin = twin_for_result(result, twin)
    s_star, dist = twin.track(p, window=track_window)

    d_w = dist[mask]
    above = np.flatnonzero(dist >= threshold)
    if above.size == 0:
        convergence = float(t[0])
    elif above[-1] == t.size - 1:
        convergence = math.nan
    else:
        convergence = float(t[above[-1] + 1])
    speed = np.gradient(s_star, t) if t.size > 1 else np.zeros(1)
    s_w = s_star[mask]

    # sample k stands for (t_{k-1}, t_k], so the samples of a window (t0, t1] on the time grid
    # cover exactly (t0, t1]
    idx = np.flatnonzero(mask)
    prev = np.maximum(idx - 1, 0)
    dt_back = (t[idx] - t[prev]).astype(float)
    span = float(np.sum(dt_back))
    if "tau" in result:
        tau_norm = np.linalg.norm(np.asarray(result["tau"], dtype=float), axis=1)
        tau_mean = float(np.mean(tau_norm[idx]))
        sq = tau_norm**2
        tau_sq = float(np.sum(0.5 * (sq[prev] + sq[idx]) * dt_back))  # trapezoid rule
    else:
        tau_mean = tau_sq = math.nan
    logged = saturated is not None or saturation_signal in result
    if logged:
        src = saturated if saturated is not None else result[saturation_signal]
        flags = np.asarray(src, dtype=float).reshape(t.size, -1)
        saturated = np.any(flags != 0.0, axis=1)
        sat_time = float(np.sum(dt_back[saturated[idx]]))
        sat_fraction = sat_time / span if span > 0.0 else math.nan
    else:
        sat_time = sat_fraction = math.nan

    stopped = result.status != "completed"
    stop_time = result.attrs.get("stop_time")
    return {
        "t0": t0,
        "t1": t1,
        "samples": int(mask.sum()),
        "distance_mean": float(np.mean(d_w)),
        "distance_rms": float(np.sqrt(np.mean(d_w**2))),
        "distance_max": float(np.max(d_w)),
        "distance_final": float(dist[-1]),
        "threshold": float(threshold),
        "convergence_time": convergence,
        "progress": float(s_w[-1] - s_w[0]),
        "along_track_speed": float(np.mean(speed[mask])),
        "tau_mean": tau_mean,
        "tau_sq_integral": tau_sq,
        "saturation_logged": logged,
        "saturated_time": sat_time,
        "saturated_fraction": sat_fraction,
        "status": result.status,
        "stop_reason": result.attrs.get("stop_reason") if stopped else None,
        "stop_time": float(stop_time) if stopped and stop_time is not None else math.nan,
    }


def nav_cross_error(
    result: SimulationResult, twin: ParametricTwin, window: tuple[float, float]
) -> float:
    """Mean over a window of the part of the navigation's position error across the path.

    With δp = p̂ − p the error of the position the controller read (the logged ``nav_error``)
    and t̂ the path's unit tangent at the true position's foot point,
    δp⊥ = δp − (t̂ᵀ δp) t̂; the result is the mean of ‖δp⊥‖ over the logged samples with
    t0 < t <= t1. A controller that held its estimate on the path would sit this far off it
    (SPEC §6.2): the cost of the navigation, which the controller cannot remove.

    Parameters
    ----------
    result : SimulationResult
        A closed-loop run with ``eta`` and ``nav_error``.
    twin : ParametricTwin
        The path's twin.
    window : (float, float)
        Window (t0, t1] (s).

    Returns
    -------
    float
        Mean ‖δp⊥‖ (m); 0 for a run whose controller read the true position, NaN when the run
        logged no ``nav_error`` or no sample in the window.
    """
    t = np.asarray(result.t, dtype=float)
    sel = (t > float(window[0])) & (t <= float(window[1]))
    if "nav_error" not in result or not np.any(sel):
        return math.nan
    s_star, _ = track_path(result, twin)
    tan = np.asarray(twin.tangent(s_star[sel]), dtype=float)
    dp = np.asarray(result["nav_error"], dtype=float)[sel, :3]
    along = np.sum(dp * tan, axis=1, keepdims=True)
    cross = dp - along * tan
    return float(np.mean(np.linalg.norm(cross, axis=1)))
