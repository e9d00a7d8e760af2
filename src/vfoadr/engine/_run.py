"""Running closed-loop cases on the core loop: packing, batches, results, stops.

Every face (``simulate_closed_loop``, ``run_scenario``, studies, the CLI) comes through here, so
a case is validated, run and reported in one way: the same parameter errors, the same stop
reasons, the same result layout, whether the loop is compiled or runs as Python.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import metrics as core_metrics
from ..core import nav_none, rigid_body, sensor, vfo_adr
from ..core.sensor_suite_params import SensorSuite
from ..core.status import (
    STATUS_NAMES,
    STATUS_OK,
    STATUS_SINGULAR,
    stop_message,
    watch_cause,
    watch_message,
)
from ..environment import (
    ConstantCurrent,
    ConstantWrench,
    Environment,
    GaussMarkovCurrent,
)
from ..errors import DivergenceError, ParameterError, SingularityError
from ..measurement import MeasurementNoise
from ..progress import NoProgress, ProgressMeter
from ..simulation.integrators import _check_common, check_decimation
from ..simulation.metrics import PathWatch, Windows
from ..simulation.results import SimulationResult
from ._codegen import CompiledLoop, compile_path, python_loop, warm_up
from ._components import DEFAULT, Components
from ._signals import signals_of

__all__ = [
    "ENGINES",
    "BatchResult",
    "Case",
    "check_velocity_source",
    "prepare",
    "run_batch",
    "run_case",
    "unsupported_reason",
]

Array = NDArray[np.float64]

#: Engine choices: ``auto`` (compiled where it applies), ``fast`` (compiled, or an error),
#: ``python`` (the loop in Python around the compiled pieces).
ENGINES = ("auto", "fast", "python")


@dataclass(frozen=True)
class Case:
    """One closed-loop run.

    Parameters
    ----------
    vehicle : VehicleParams
        The vehicle's rigid-body, added-mass, damping and restoring parameters (and, for an
        actuated vehicle, its actuators through ``plant_module``).
    path : Path
        An expression path (compiled) or any path with ``evaluate`` (Python slot).
    params : ControllerParams
        The controller's settings (for another controller module: what its ``pack`` takes).
    eta0 : array_like, shape (6,)
        Initial pose (x, y, z in m, NED; φ, θ, ψ in rad, ZYX).
    nu0 : array_like, shape (6,)
        Initial body velocities (u, v, w in m/s; p, q, r in rad/s); default zero.
    t_final : float
        Horizon (s), default 100.
    env : Environment, optional
        Currents (constant, Gauss-Markov, a function of time) and an external wrench (constant,
        or a user function sampled at every step).
    windows : Windows, optional
        Averaging windows (1 to 4) and a sup window (default the paper's).
    measurement : MeasurementNoise, SensorSuite or callable, optional
        Noise, bias and wrapped yaw on the measured η, or ``measurement(t, eta) -> eta_m``, or
        a :class:`~vfoadr.core.sensor_suite_params.SensorSuite` (rates, latency, drift and
        dropouts per channel; :func:`vfoadr.sensors.suite` gives the built-in ones), which
        selects the sensor :mod:`vfoadr.core.sensor_suite`.
    components : Components
        Plant, controller, sensor and navigation modules of the core (default: the Fossen rigid
        body, VFO-ADR, white noise and bias, no navigation); ``vehicle``, ``params``,
        ``measurement`` and ``navigation`` are what their ``pack`` functions take. A vehicle
        with a ``plant_module`` (``remus100-actuated``) replaces the default plant with its own
        (:func:`components_of`).
    navigation : object, optional
        The navigation filter's settings (for example a
        :class:`~vfoadr.core.nav_eskf_params.NavFilter`), between the sensor and the controller;
        its ``navigation_module`` names the module it selects. None: the controller reads the
        sensor's measured vector as it is.
    watch : PathWatch, None or "default"
        When the run has lost its path or is crawling (judged on the true state; SPEC §6.2);
        ``"default"``: :meth:`PathWatch.default` for the vehicle, the controller's ``u_d`` and
        the windows; None: not watched.
    """

    vehicle: Any
    path: Any
    params: Any
    eta0: ArrayLike
    nu0: ArrayLike = (0.0,) * 6
    t_final: float = 100.0
    env: Environment | None = None
    windows: Windows | None = None
    measurement: Any = None
    components: Components = DEFAULT
    navigation: Any = None
    watch: Any = "default"


@dataclass
class BatchResult:
    """Per-run outcome of :func:`run_batch`.

    Attributes
    ----------
    metrics : list of dict
        Table-2 metrics of each run (same layout as ``result.attrs["metrics"]``), of the errors
        at the true pose.
    status : list of str
        ``"completed"``, the stop cause (:data:`vfoadr.core.status.STATUS_NAMES`), or for a run
        that ran to its end but lost its path, ``"lost-path"`` or ``"crawl"``
        (:data:`vfoadr.core.status.LOST_CAUSES`).
    stop_time : ndarray
        Time each run ended (its horizon when completed).
    results : list of SimulationResult or None
        Decimated trajectories, when asked for.
    compile_seconds : float
        Time spent compiling or loading kernels in this call.
    run_seconds : float
        Wall time of the loops themselves.
    cache_hits : list of bool
        Per compiled loop used, whether its machine code came from the disk cache.
    reasons : list of str or None
        The one-line reason of each run that stopped or lost its path (None when completed).
    engines : list of str
        ``"fast"`` (compiled loop) or ``"python"`` per run.
    metrics_view : list of dict
        The same metrics of the errors the controller computed from what it read (equal to
        ``metrics`` when it read the true state).
    """

    metrics: list[dict[str, Any]]
    status: list[str]
    stop_time: Array
    results: list[SimulationResult] | None = None
    compile_seconds: float = 0.0
    run_seconds: float = 0.0
    cache_hits: list[bool] = field(default_factory=list)
    reasons: list[str | None] = field(default_factory=list)
    engines: list[str] = field(default_factory=list)
    metrics_view: list[dict[str, Any]] = field(default_factory=list)


#: The sensor module a :class:`~vfoadr.core.sensor_suite_params.SensorSuite` measurement implies.
SUITE_SENSOR = "vfoadr.core.sensor_suite"


def components_of(case: Case) -> Components:
    """The components a case runs with: its own, with the plant its vehicle implies.

    A vehicle with a ``plant_module`` attribute (an actuated vehicle, such as
    ``remus100-actuated``) names the plant module it needs; it replaces the default plant (a
    plant named explicitly in ``case.components`` is kept). A
    :class:`~vfoadr.core.sensor_suite_params.SensorSuite` measurement likewise replaces the
    default sensor with :mod:`vfoadr.core.sensor_suite`.

    Parameters
    ----------
    case : Case

    Returns
    -------
    Components
    """
    comp = case.components
    implied = getattr(case.vehicle, "plant_module", None)
    if implied is not None and comp.plant == DEFAULT.plant:
        comp = dataclasses.replace(comp, plant=str(implied))
    # a SensorSuite measurement implies the multi-channel sensor (another sensor named is kept)
    if isinstance(case.measurement, SensorSuite) and comp.sensor == DEFAULT.sensor:
        comp = dataclasses.replace(comp, sensor=SUITE_SENSOR)
    # navigation settings name the filter module they are for
    nav = getattr(case.navigation, "navigation_module", None)
    if nav is not None and comp.navigation == DEFAULT.navigation:
        comp = dataclasses.replace(comp, navigation=str(nav))
    return comp


def _user_measurement(measurement: Any, components: Components) -> Any:
    # a Python function standing in for the default sensor (another sensor module takes its
    # parameter object through its own pack)
    if components.sensor != DEFAULT.sensor or measurement is None:
        return None
    return None if isinstance(measurement, MeasurementNoise | SensorSuite) else measurement


def unsupported_reason(
    path: Any,
    env: Environment | None,
    measurement: Any,
    windows: Windows | None = None,
    components: Components = DEFAULT,
) -> str | None:
    """Why the loop of a case cannot be compiled whole, or ``None`` when it can.

    Such a case runs with the loop in Python around the compiled core pieces.

    Parameters
    ----------
    path, env, measurement, windows, components
        As in :class:`Case` (``windows`` is accepted for symmetry; every window set compiles).

    Returns
    -------
    str or None
        One line saying what keeps the case from the compiled loop, or None.
    """
    if not getattr(path, "has_expressions", False):
        return "the path is a Python callable (only expression paths are compiled)"
    if _user_measurement(measurement, components) is not None:
        return "the measurement model is a user function"
    if env is not None and env.wrench is not None and not isinstance(env.wrench, ConstantWrench):
        return "the external wrench is a user function"
    return None


@dataclass
class _Packed:
    rows: tuple[Array, Array, Array, Array, Array, Array]
    grid: Array
    windows: Windows
    n_steps: int
    t_off: float
    watch: PathWatch | None = None


def check_velocity_source(case: Case) -> None:
    """Refuse, before the run, a controller that reads ν where nothing measures or estimates it.

    A controller module says it reads the body velocities of the measured vector (``eta[6:12]``)
    with ``reads_nu(params)`` (the baselines' autopilots, VFO-ADR's ``measured_nu``). Under a
    sensor suite with a channel on, that block holds only what the DVL and the gyros measured
    (0 where a channel is off, never the true ν) or a filter's ν̂ (SPEC §19.1), so such a
    controller needs a suite with a ``dvl`` and a ``gyro``, or a navigation filter. Ideal sensing
    (no suite, or one with no channel on) and the default sensor pass the true ν and are accepted.
    The paper's noise model (:class:`~vfoadr.measurement.MeasurementNoise`, white noise and a
    bias on η) with any noise measures η only, so such a controller is refused under it too.

    Parameters
    ----------
    case : Case
        The run: its measurement (the suite), components and controller parameters.

    Raises
    ------
    ParameterError
        One line naming the controller and what to add.
    """
    meas = case.measurement
    if _measures_eta_only(meas):
        comp = components_of(case)
        reads = getattr(comp.module("controller"), "reads_nu", None)
        if comp.sensor == DEFAULT.sensor and reads is not None and reads(case.params):
            raise ParameterError(
                "disturbances.noise",
                f"the controller ({comp.controller}) reads the body velocities ν, but the "
                "noise model measures η only and would hand it the true ν: measure ν with a "
                '[sensors] suite and a filter (e.g. suite = "mocap-imu" with [navigation] '
                'filter = "eskf", as paper-helix-mocap) or remove [disturbances.noise]',
            )
        return
    if not isinstance(meas, SensorSuite) or not (meas.channels() or meas.imu is not None):
        return
    comp = components_of(case)
    if comp.navigation != DEFAULT.navigation or (meas.dvl is not None and meas.gyro is not None):
        return
    reads = getattr(comp.module("controller"), "reads_nu", None)
    if reads is None or not reads(case.params):
        return
    missing = " and no ".join(n for n in ("dvl", "gyro") if getattr(meas, n) is None)
    raise ParameterError(
        "navigation.filter",
        f"the controller ({comp.controller}) reads the body velocities ν, but the sensor suite "
        f'has no {missing} and no filter estimates them: add [navigation] filter = "eskf" '
        "(with an imu, or a dvl and a gyro) or use a suite with a dvl and a gyro ('auv-nav')",
    )


def _measures_eta_only(meas: Any) -> bool:
    # the paper's noise model (white noise and a bias on η) with any noise: ν is not measured
    return isinstance(meas, MeasurementNoise) and bool(
        np.any(meas.white_std != 0) or np.any(meas.bias != 0)
    )


def _pack(c: Case) -> _Packed:
    eta0, nu0, n = _check_common(c.eta0, c.nu0, c.t_final, c.params.h)
    h = c.params.h
    # no windows: the paper's, scaled to the horizon (never empty, never silently NaN)
    windows = c.windows or Windows.paper(float(c.t_final))
    windows.check_within(float(c.t_final))
    # a controller's parameters carry h; t_off (when it has one) starts the freeze count
    t_off = windows.t_off if windows.t_off is not None else getattr(c.params, "t_off", 0.0)
    meas = c.measurement
    if isinstance(meas, MeasurementNoise | SensorSuite) and not math.isclose(
        meas.h, h, rel_tol=1e-12
    ):
        raise ParameterError(
            "measurement.h", f"must equal the controller's step h = {h:g} s, got {meas.h:g}"
        )
    cur = None if c.env is None else c.env.current
    if cur is not None and not isinstance(cur, ConstantCurrent | GaussMarkovCurrent):
        if not callable(cur):
            raise ParameterError("env.current", f"must be a current object, got {cur!r}")
    comp = components_of(c)
    plant, ctrl, sens = comp.module("plant"), comp.module("controller"), comp.module("sensor")
    nav = comp.module("navigation")
    Pp, grid = plant.pack(c.vehicle, c.env, h, float(c.t_final))
    Pc = ctrl.pack(c.params, float(getattr(c.path, "sigma", 1)), c.vehicle.gamma)
    Ps = sens.pack(None if _user_measurement(meas, comp) is not None else meas)
    if c.navigation is not None:
        nav_h = getattr(c.navigation, "h", h)
        if not math.isclose(nav_h, h, rel_tol=1e-12):
            raise ParameterError(
                "navigation.h", f"must equal the controller's step h = {h:g} s, got {nav_h:g}"
            )
        # a filter says, before the run, what it needs of the sensors
        check = getattr(nav, "check_suite", None)
        if check is not None:
            check(c.navigation, meas)
    check_velocity_source(c)
    Pn = nav.pack(c.navigation)
    watch = c.watch
    if isinstance(watch, str):
        if watch != "default":
            raise ParameterError("watch", f"must be a PathWatch, None or 'default', got {watch!r}")
        watch = PathWatch.default(
            str(getattr(c.vehicle, "name", "")), getattr(c.params, "u_d", None), windows
        )
    elif watch is not None and not isinstance(watch, PathWatch):
        raise ParameterError("watch", f"must be a PathWatch, None or 'default', got {watch!r}")
    Pm = core_metrics.pack(
        windows,
        t_off,
        float(getattr(c.path, "sigma", 1)),
        watch,
        getattr(c.path, "end", None),
        h,
    )
    Pr = np.zeros(14)
    Pr[0] = h
    Pr[1] = n
    Pr[2:8] = eta0
    Pr[8:14] = nu0
    return _Packed((Pp, Pc, Ps, Pn, Pm, Pr), grid, windows, n, t_off, watch)


def _loop_of(c: Case, engine: str) -> CompiledLoop:
    comp = components_of(c)
    reason = unsupported_reason(c.path, c.env, c.measurement, components=comp)
    if engine == "fast" and reason is not None:
        raise ParameterError("engine", f"the fast engine cannot run this case: {reason}")
    if engine == "python" or reason is not None:
        wrench = None if c.env is None else c.env.wrench
        return python_loop(
            c.path,
            _user_measurement(c.measurement, comp),
            None if wrench is None or isinstance(wrench, ConstantWrench) else wrench,
            comp,
        )
    return compile_path(c.path, comp)


def prepare(path: Any) -> tuple[float, bool]:
    """Compile the loop of a path now (or load it from the disk cache).

    Parameters
    ----------
    path : ExpressionPath
        The path whose loop is generated and compiled (an expression path; its symbolic
        derivatives give the loop's ``path_eval``).

    Returns
    -------
    seconds : float
        Time taken.
    from_cache : bool
        Whether the machine code was loaded from the cache.
    """
    loop = compile_path(path)
    rows = (
        np.zeros((1, rigid_body.ROW.size)),
        np.zeros((1, vfo_adr.ROW.size)),
        np.zeros((1, sensor.ROW.size)),
        np.zeros((1, nav_none.ROW.size)),
        np.zeros((1, core_metrics.ROW.size)),
        np.zeros((1, loop.module.RUN_SIZE)),
        np.zeros((1, 1, 6)),
    )
    rows[5][0, 0] = 1.0
    return warm_up(loop, rows, batch=False)


def _log_to_result(
    log: Array, rows: int, attrs: dict[str, Any], components: Components = DEFAULT
) -> SimulationResult:
    specs = signals_of(
        components.module("controller"),
        components.module("plant"),
        components.module("navigation"),
    )
    data = log[:rows]
    signals: dict[str, Array] = {}
    col = 0
    # views of the log, not copies: a long log is held once
    for spec in specs:
        signals[spec.name] = data[:, col : col + spec.size]
        col += spec.size
    return SimulationResult(data[:, col], signals, {s.name: s for s in specs}, attrs)


def _stack(rows: list[Array]) -> Array:
    # rows of one kind, one per run; a controller may append a variable-length section (a curve
    # table) after its fixed row, so shorter rows are padded with zeros (never read)
    n = max(r.shape[0] for r in rows)
    out = np.zeros((len(rows), n))
    for i, r in enumerate(rows):
        out[i, : r.shape[0]] = r
    return out


def run_batch(
    cases: Sequence[Case],
    *,
    log: bool = False,
    decimation: int = 100,
    engine: str = "auto",
) -> BatchResult:
    """Run independent closed-loop cases; compiled cases in parallel over the runs.

    Parameters
    ----------
    cases : sequence of Case
        The independent runs (B of them); compiled cases that share a path run in parallel.
    log : bool
        Keep decimated trajectories (memory grows with B × steps / decimation).
    decimation : int
        Keep every ``decimation``-th sample when logging.
    engine : str
        One of :data:`ENGINES`.

    Returns
    -------
    BatchResult
        Per-run status, stop time and reason, metrics (true state and the controller's view)
        and, with ``log``, the decimated trajectories.

    Raises
    ------
    ParameterError
        For a bad case (the message names the case when there are several), a bad decimation
        or an engine that cannot run a case.
    """
    decimation = check_decimation(decimation)
    if engine not in ENGINES:
        raise ParameterError("engine", f"unknown engine {engine!r}; choose from {ENGINES}")
    B = len(cases)
    packed: list[_Packed] = []
    loops: list[CompiledLoop] = []
    for b, c in enumerate(cases):
        try:
            packed.append(_pack(c))
            loops.append(_loop_of(c, engine))
        except ParameterError as exc:
            if B > 1:
                raise ParameterError(f"case {b}: {exc.name}", exc.problem) from None
            raise
    n_max = max((p.n_steps for p in packed), default=0)
    n_rows = n_max // decimation + 2 if log else 0
    status = np.zeros(B, dtype=np.int64)
    t_stop = np.zeros(B)
    rows = np.zeros(B, dtype=np.int64)
    acc = np.zeros((B, 2 * core_metrics.ACC.size))
    logs: list[Array] = [np.zeros((0, 0))] * B
    compile_s = 0.0
    run_s = 0.0
    hits: list[bool] = []

    groups: dict[str, list[int]] = {}
    for b, lp in enumerate(loops):
        if lp.compiled:
            groups.setdefault(lp.key, []).append(b)
    for idx in groups.values():
        mod = loops[idx[0]].module
        sel = np.array(idx)
        stacked = [_stack([packed[b].rows[j] for b in idx]) for j in range(6)]
        n_grid = max(packed[b].grid.shape[0] for b in idx)
        grids = np.zeros((len(idx), n_grid, 6))
        for j, b in enumerate(idx):
            g = packed[b].grid
            grids[j, : g.shape[0]] = g
            grids[j, g.shape[0] :] = g[-1]
        single = len(idx) == 1  # one run: the serial loop, no parallel machinery to compile
        sec, hit = warm_up(loops[idx[0]], (*stacked, grids), batch=not single)
        compile_s += sec
        hits.append(hit)
        lg = np.zeros((len(idx), n_rows, mod.N_LOG))
        mg = np.zeros((len(idx), 2 * core_metrics.ACC.size))
        sg = np.zeros(len(idx), dtype=np.int64)
        tg = np.zeros(len(idx))
        rg = np.zeros(len(idx), dtype=np.int64)
        t0 = time.perf_counter()
        if single:
            sg[0], tg[0], rg[0] = mod.run_one(
                *(a[0] for a in stacked), grids[0], decimation, lg[0], mg[0]
            )
        else:
            mod.run_batch(*stacked, grids, decimation, lg, mg, sg, tg, rg)
        run_s += time.perf_counter() - t0
        acc[sel], status[sel], t_stop[sel], rows[sel] = mg, sg, tg, rg
        for j, b in enumerate(idx):
            logs[b] = lg[j]
    for b, lp in enumerate(loops):
        if lp.compiled:
            continue
        mod = lp.module
        lg1 = np.zeros((n_rows, mod.N_LOG))
        t0 = time.perf_counter()
        with np.errstate(all="ignore"):
            st, ts, nr = mod.run_one(*packed[b].rows, packed[b].grid, decimation, lg1, acc[b])
        run_s += time.perf_counter() - t0
        status[b], t_stop[b], rows[b] = st, ts, nr
        logs[b] = lg1

    na = core_metrics.ACC.size
    metrics = [core_metrics.decode(acc[b, :na], packed[b].windows) for b in range(B)]
    metrics_view = [core_metrics.decode(acc[b, na:], packed[b].windows) for b in range(B)]
    names = [STATUS_NAMES[int(s)] for s in status]
    reasons: list[str | None] = [
        None if s == STATUS_OK else stop_message(names[b], float(t_stop[b]))
        for b, s in enumerate(status)
    ]
    # a run that ran to its end (or its goal) but lost its path or crawled says so
    lost: list[tuple[str, float, float] | None] = [None] * B
    for b in range(B):
        if status[b] == STATUS_OK:
            lost[b] = watch_cause(metrics[b].get("watch"))
        if lost[b] is not None:
            cause, tw, value = lost[b]  # type: ignore[misc]
            names[b] = cause
            reasons[b] = watch_message(cause, tw, value, packed[b].watch)
    engines = ["fast" if lp.compiled else "python" for lp in loops]
    results = None
    if log:
        results = []
        for b, c in enumerate(cases):
            attrs: dict[str, Any] = {
                "vehicle": c.vehicle.name,
                "path": getattr(c.path, "name", type(c.path).__name__),
                "h": c.params.h,
                "t_final": c.t_final,
                "engine": engines[b],
                "integrator": "rk4",
                "status": (
                    "stopped" if status[b] != STATUS_OK else "lost" if lost[b] else "completed"
                ),
                "metrics": metrics[b],
                "metrics_view": metrics_view[b],
                "t_off": packed[b].t_off,
            }
            if status[b] != STATUS_OK:
                attrs["stop_reason"] = names[b]
                attrs["stop_time"] = float(t_stop[b])
            elif lost[b] is not None:
                attrs["lost_reason"] = names[b]
                attrs["lost_time"] = lost[b][1]  # type: ignore[index]
                attrs["lost_message"] = reasons[b]
            arrived = metrics[b]["watch"]["arrived_time"]
            if arrived is not None:
                attrs["arrived_time"] = arrived
            results.append(_log_to_result(logs[b], int(rows[b]), attrs, components_of(c)))
    return BatchResult(
        metrics, names, t_stop, results, compile_s, run_s, hits, reasons, engines, metrics_view
    )


def run_case(
    case: Case,
    *,
    decimation: int = 1,
    engine: str = "auto",
    progress: ProgressMeter | None = None,
) -> SimulationResult:
    """Run one case and return its result, or raise the documented error when it stops.

    Parameters
    ----------
    case : Case
        The run: vehicle, path, controller settings, initial state, environment and sensors.
    decimation : int
        Log every ``decimation``-th sample (metrics always use every sample).
    engine : str
        One of :data:`ENGINES`.
    progress : ProgressMeter, optional
        Told the number of steps at the start and at the end.

    Returns
    -------
    SimulationResult
        The labelled signals of the run (decimated) with its metrics in ``attrs``; a run that
        lost its path or crawled is returned (``attrs["status"]`` ``"lost"``, with
        ``lost_reason``, ``lost_time`` and ``lost_message``), not raised.

    Raises
    ------
    SingularityError, DivergenceError
        When the run stops; ``err.result`` holds what was computed, with its metrics so far.
    ParameterError
        For a bad argument.
    """
    meter = progress or NoProgress()
    n = round(case.t_final / case.params.h) if case.params.h > 0 else 0
    meter.start(n, "closed loop")
    try:
        br = run_batch([case], log=True, decimation=decimation, engine=engine)
        meter.update(n)
    finally:
        meter.close()
    assert br.results is not None
    res = br.results[0]
    res.attrs["compile_seconds"] = br.compile_seconds
    st = br.status[0]
    if st != "completed" and res.attrs["status"] == "stopped":
        t = float(br.stop_time[0])
        msg = br.reasons[0] or st
        cls = SingularityError if st == STATUS_NAMES[STATUS_SINGULAR] else DivergenceError
        raise cls(msg, time=t, cause=st, result=res)
    return res
