"""What a scenario does: the building of a run from the file's validated models.

:func:`build_scenario` turns a :class:`~vfoadr.scenarios.schema.ScenarioSpec` into the numeric
objects of a run (:class:`~vfoadr.scenarios.built.BuiltScenario`): the vehicle with its scale
factors and actuator settings, the path, the controller parameters, the sensor suite and
navigation filter, the metric windows, the path watch and the environment, checking what only
the whole file can (a preset of another vehicle, a path whose surfaces never meet near the
start, a speed the vehicle cannot reach). :class:`Scenario` is the model users load, with
:meth:`Scenario.build`.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..core.nav_eskf_params import NavFilter, check_suite
from ..core.vfo_adr_params import ControllerParams
from ..environment import (
    ConstantCurrent,
    ConstantWrench,
    Environment,
    GaussMarkovCurrent,
    current_from_speed_direction,
)
from ..errors import ParameterError, PathError, ScenarioError
from ..paths import ExpressionPath, check_point, get_path, waypoint_path
from ..scheduled_current import FirstOrderStep, ScheduledCurrent
from ..sensors import suite
from ..simulation.metrics import PathWatch, Windows
from ..vehicles import get_vehicle
from ..vehicles.limits import check_speed
from ..waves import SeaState, WaveLoads
from .built import BuiltScenario
from .numbers import six
from .presets import controller_preset
from .schema import (
    CHANNEL_CLASSES,
    NAVIGATION_FILTERS,
    DisturbanceSpec,
    MetricsSpec,
    NavigationSpec,
    NoiseSpec,
    ScenarioSpec,
    SensorsSpec,
    WatchSpec,
    WavesSpec,
)
from .tables import params_from_model

__all__ = [
    "Scenario",
    "build_scenario",
    "metric_windows",
    "navigation_filter",
    "path_watch",
    "sensor_suite",
]


class Scenario(ScenarioSpec):
    """A complete scenario (TOML top level).

    Build the numeric objects with :meth:`build`; run with :func:`vfoadr.scenarios.run_scenario`.
    """

    def build(self) -> BuiltScenario:
        """Validate across fields and build vehicle, path, controller and environment.

        Returns
        -------
        BuiltScenario
            Vehicle, path, controller parameters, initial state, environment, measurement,
            windows and sensor objects of the scenario.

        Raises
        ------
        ScenarioError
            Naming the field or the cause (ω_o h too large, a path whose gradients vanish or
            are collinear at the start, an unknown vehicle or path, ...).
        """
        return build_scenario(self)


def build_scenario(scenario: ScenarioSpec) -> BuiltScenario:
    """The numeric objects of a run of ``scenario``: :meth:`Scenario.build` as a function.

    Parameters
    ----------
    scenario : ScenarioSpec
        The validated scenario.

    Returns
    -------
    BuiltScenario
        What :meth:`Scenario.build` returns.

    Raises
    ------
    ScenarioError
        As :meth:`Scenario.build` does.
    """
    try:
        v = get_vehicle(scenario.vehicle.name)
    except ParameterError as exc:
        raise ScenarioError(f"vehicle.name: {exc.problem}") from None
    vs = scenario.vehicle
    scales = (vs.mass_scale, vs.inertia_scale, vs.added_mass_scale, vs.damping_scale)
    if scales != (1.0, 1.0, 1.0, 1.0):
        M_RB = v.M_RB.copy()
        M_RB[:3, :] *= vs.mass_scale
        M_RB[3:, :3] *= vs.mass_scale
        M_RB[3:, 3:] *= vs.inertia_scale
        cf = v.crossflow
        if cf is not None:
            cf = dataclasses.replace(cf, cd=cf.cd * vs.damping_scale)
        ld = v.lift_drag
        if ld is not None:
            ld = dataclasses.replace(ld, cd0=ld.cd0 * vs.damping_scale)
        try:
            # W and B scale together: the body stays as buoyant as the nominal one
            v = v.with_(
                M_RB=M_RB,
                M_A=v.M_A * vs.added_mass_scale,
                D_l=v.D_l * vs.damping_scale,
                D_q=v.D_q * vs.damping_scale,
                W=v.W * vs.mass_scale,
                B=v.B * vs.mass_scale,
                crossflow=cf,
                lift_drag=ld,
            )
        except ParameterError as exc:
            raise ScenarioError(f"vehicle: scaled parameters invalid: {exc}") from None
    if vs.delta_max is not None:
        v = _actuated_limits(v, vs.delta_max)
    if vs.propeller_schedule is not None:
        v = _actuated_schedule(v, vs.propeller_schedule)
    ps = scenario.path
    try:
        if ps.waypoints is not None:
            wp = ps.waypoints
            path = waypoint_path(wp.x, wp.y, wp.z, radius=wp.radius)
        elif ps.s1 is not None:
            path = ExpressionPath(ps.s1, ps.s2 or "", ps.params, name="custom", sigma=ps.sigma)
        else:
            path = get_path(str(ps.builtin), **ps.params, sigma=ps.sigma)
        eta0 = np.array(scenario.initial.eta, dtype=float)
        check_point(path, eta0[:3])
        if ps.s1 is not None:
            _check_surfaces_meet(path, eta0[:3])
    except PathError as exc:
        raise ScenarioError(f"path: {exc}") from None
    except TypeError as exc:
        raise ScenarioError(f"path.params: {exc}") from None
    c = scenario.controller
    preset = getattr(c, "preset", None)
    if preset is not None and controller_preset(preset).vehicle != scenario.vehicle.name:
        raise ScenarioError(
            f"controller.preset: {preset!r} is the block of vehicle "
            f"{controller_preset(preset).vehicle}, not of {scenario.vehicle.name} (give the "
            "controller keys instead)"
        )
    try:
        params = params_from_model(ControllerParams, c, h=scenario.simulation.h)
    except ParameterError as exc:
        raise ScenarioError(f"controller.{exc.name}: {exc.problem}") from None
    check_speed(scenario.vehicle.name, params.u_d)
    (averages, sup), notes = metric_windows(scenario.metrics, scenario.simulation.t_final)
    sensors = None
    if scenario.sensors is not None and not scenario.sensors.is_default():
        if _measurement(scenario.disturbances.noise) is not None:
            raise ScenarioError(
                "sensors: give either [sensors] or [disturbances.noise], not both (the "
                "suite's channels take std and bias: sensors.position.std, ...)"
            )
        sensors = sensor_suite(scenario.sensors, scenario.simulation.h)
    navigation = None
    if scenario.navigation is not None:
        navigation = navigation_filter(scenario.navigation, scenario.simulation.h, sensors)
    windows = Windows(averages=averages, sup=sup, t_off=params.t_off)
    try:
        watch = path_watch(scenario.watch, scenario.vehicle.name, params.u_d, windows)
    except ParameterError as exc:
        raise ScenarioError(f"{exc.name}: {exc.problem}") from None
    try:
        env = _environment(scenario.disturbances, scenario.simulation.t_final)
    except ParameterError as exc:
        raise ScenarioError(f"disturbances.{exc.name}: {exc.problem}") from None
    if scenario.disturbances.waves is not None and getattr(v, "spheroid", None) is None:
        raise ScenarioError(
            f"disturbances.waves: vehicle {scenario.vehicle.name!r} has no submerged hull for "
            "wave loads (a vehicle with a spheroid: remus100, remus100-actuated)"
        )
    return BuiltScenario(
        scenario=scenario,
        vehicle=v,
        path=path,
        params=params,
        eta0=eta0,
        nu0=np.array(scenario.initial.nu, dtype=float),
        t_final=scenario.simulation.t_final,
        env=env,
        measurement=_measurement(scenario.disturbances.noise),
        windows=windows,
        decimation=scenario.simulation.decimation,
        notes=notes,
        sensors=sensors,
        navigation=navigation,
        watch=watch,
    )


def sensor_suite(table: SensorsSpec, h: float) -> Any:
    """The :class:`~vfoadr.core.sensor_suite_params.SensorSuite` for the step h.

    Parameters
    ----------
    table : SensorsSpec
        The ``[sensors]`` table.
    h : float
        Controller step (s), the unit of every channel's period and delay.

    Returns
    -------
    SensorSuite
        The named suite bound to ``h``, with the channel tables' changes applied (a
        disabled table turns its channel off).

    Raises
    ------
    ScenarioError
        Naming the field (``sensors.position.delay: ...``).
    """
    try:
        base = suite(table.suite, h, seed=table.seed, scale=table.scale, wrap_yaw=table.wrap_yaw)
    except ParameterError as exc:
        raise ScenarioError(f"{exc.name}: {exc.problem}") from None
    changes: dict[str, Any] = {}
    for c, cls in CHANNEL_CLASSES.items():
        spec = getattr(table, c)
        if spec is None:
            continue
        if not spec.enabled:
            changes[c] = None
            continue
        ch = getattr(base, c) or cls()
        kw = {f.name: getattr(ch, f.name) for f in dataclasses.fields(cls)}
        kw.update({k: v for k in kw if (v := getattr(spec, k)) is not None})
        try:
            changes[c] = cls(**kw)
        except ParameterError as exc:
            raise ScenarioError(f"sensors.{c}.{exc.name}: {exc.problem}") from None
    return base.with_(**changes)


def navigation_filter(spec: NavigationSpec, h: float, sensors: Any) -> Any:
    """The :class:`~vfoadr.core.nav_eskf_params.NavFilter` for the suite, or None.

    Parameters
    ----------
    spec : NavigationSpec
        The ``[navigation]`` table.
    h : float
        Controller step (s).
    sensors : SensorSuite or None
        The scenario's suite (:func:`sensor_suite`), whose figures the filter is told.

    Returns
    -------
    NavFilter or None
        The filter's settings; None for ``filter = "none"``.

    Raises
    ------
    ScenarioError
        Naming the field (``navigation.position_std: ...``), or the channel the suite lacks.
    """
    given = {
        f.name: v
        for f in dataclasses.fields(NavFilter)
        if f.name != "h"
        and f.name in type(spec).model_fields
        and (v := getattr(spec, f.name)) is not None
    }
    if spec.filter == "none":
        if given:
            raise ScenarioError(
                f"navigation.{next(iter(given))}: no filter to set (navigation.filter is "
                f"'none'; choose from {', '.join(NAVIGATION_FILTERS)})"
            )
        return None
    if sensors is None:
        raise ScenarioError(
            "navigation.filter: the filter fuses a sensor suite; give [sensors] suite = "
            "'auv-nav', 'mocap-imu', ... (`vfoadr list`)"
        )
    try:
        nav = NavFilter.for_suite(sensors, **given)
        check_suite(nav, sensors)
    except ParameterError as exc:
        name = exc.name if exc.name.startswith("navigation") else f"navigation.{exc.name}"
        raise ScenarioError(f"{name}: {exc.problem}") from None
    return nav


def metric_windows(spec: MetricsSpec, t_final: float) -> tuple[Any, tuple[str, ...]]:
    """The metric windows of a run of horizon ``t_final``, and notes on what was adapted.

    Parameters
    ----------
    spec : MetricsSpec
        The ``[metrics]`` table.
    t_final : float
        Horizon (s).

    Returns
    -------
    windows : tuple
        ``(averages, sup)``: the averaging windows, a tuple of ``(t1, t2]`` pairs (s), and
        the window ``[t1, t2]`` of the ultimate bounds (s); the file's where given, else the
        paper's scaled to ``t_final``.
    notes : tuple of str
        What was adapted (the paper's windows scaled to a horizon other than 100 s).

    Raises
    ------
    ScenarioError
        For a window given in the file that reaches past the horizon.
    """
    T = float(t_final)
    notes: list[str] = []
    paper = Windows.paper(T)
    avg: tuple[tuple[float, float], ...] = tuple(paper.averages)
    if spec.windows is not None:
        avg = tuple((float(a), float(b)) for a, b in spec.windows)
    sup = paper.sup if spec.sup is None else (float(spec.sup[0]), float(spec.sup[1]))
    given = [(f"windows[{i}]", w) for i, w in enumerate(avg)] if spec.windows else []
    if spec.sup is not None:
        given.append(("sup", sup))
    for name, (t1, t2) in given:
        if t2 > T * (1 + 1e-12):
            raise ScenarioError(
                f"metrics.{name}: ({t1:g}, {t2:g}] ends after t_final = {T:g} s; give windows "
                "inside the horizon, or leave them out for the paper's, scaled to it"
            )
    if (spec.windows is None or spec.sup is None) and T != 100.0:
        shown = ", ".join(f"({a:g}, {b:g}]" for a, b in avg)
        notes.append(
            f"metrics: the paper's windows scaled to the {T:g}-s horizon: {shown}, "
            f"sup [{sup[0]:g}, {sup[1]:g}]"
        )
    return (avg, sup), tuple(notes)


def path_watch(spec: WatchSpec, vehicle: str, u_d: float | None, windows: Any) -> Any:
    """The :class:`~vfoadr.simulation.metrics.PathWatch` of a run, or None when disabled.

    Parameters
    ----------
    spec : WatchSpec
        The ``[watch]`` table.
    vehicle : str
        Vehicle name (its defaults).
    u_d : float or None
        The controller's desired speed (m/s).
    windows : Windows
        The run's metric windows.

    Returns
    -------
    PathWatch or None
        The vehicle's criteria with the keys given here; None with ``enabled = false``.
    """
    if not spec.enabled:
        return None
    base = PathWatch.default(vehicle, u_d, windows)
    given = {k: float(v) for k, v in spec.model_dump(exclude={"enabled"}).items() if v is not None}
    if spec.crawl_speed is not None:
        # a floor faster than the vehicle goes would call every run a crawl
        check_speed(vehicle, float(spec.crawl_speed), "watch.crawl_speed")
    return dataclasses.replace(base, **given)


def _actuated_schedule(v: Any, sched: list[float]) -> Any:
    # vehicle.propeller_schedule: an open-loop rpm ramp of an actuated vehicle
    act = getattr(v, "actuators", None)
    if act is None:
        raise ScenarioError(
            f"vehicle.propeller_schedule: {v.name!r} has no propeller (only actuated vehicles, "
            "such as remus100-actuated, take a schedule)"
        )
    n0, n1, rate = (float(x) for x in sched)
    if rate <= 0.0:
        raise ScenarioError(f"vehicle.propeller_schedule: the rate must be > 0 rpm/s, got {rate:g}")
    try:
        return v.with_(actuators=dataclasses.replace(act, rpm_start=n0, rpm_end=n1, rpm_rate=rate))
    except ParameterError as exc:
        raise ScenarioError(f"vehicle.propeller_schedule: {exc.problem}") from None


def _check_surfaces_meet(path: Any, p0: Any) -> None:
    # two surfaces that never meet (or only far from the start) give a path the vehicle cannot
    # reach: refused before the run, not found out as a run that goes nowhere
    try:
        path.project(p0, max_iter=500)
    except PathError as exc:
        raise PathError(
            f"the surfaces s1 = 0 and s2 = 0 do not meet near the initial position "
            f"({', '.join(f'{v:g}' for v in p0)}): {exc}; check [path] s1, s2 and [initial] eta"
        ) from None


def _actuated_limits(v: Any, delta_max: float) -> Any:
    # vehicle.delta_max: the fin limit of an actuated vehicle
    act = getattr(v, "actuators", None)
    if act is None:
        raise ScenarioError(
            f"vehicle.delta_max: {v.name!r} has no fins (only actuated vehicles, such as "
            "remus100-actuated, take a deflection limit)"
        )
    try:
        return v.with_(actuators=dataclasses.replace(act, delta_max=delta_max))
    except ParameterError as exc:
        raise ScenarioError(f"vehicle.delta_max: {exc.problem}") from None


def _environment(d: DisturbanceSpec, duration: float) -> Any:
    current: Any = None
    if d.current is not None:
        cs = d.current
        if cs.type == "schedule":
            current = ScheduledCurrent(
                cs.speed or 0.0,
                cs.direction,
                cs.vertical_speed,
                None if cs.speed_step is None else FirstOrderStep(*cs.speed_step),
                None if cs.direction_step is None else FirstOrderStep(*cs.direction_step),
            )
        elif cs.type == "constant":
            vel = (
                np.array(cs.velocity, dtype=float)
                if cs.velocity is not None
                else current_from_speed_direction(cs.speed or 0.0, cs.direction, cs.vertical_angle)
            )
            current = ConstantCurrent(vel)
        else:
            current = GaussMarkovCurrent(
                cs.speed or 0.0,
                mu=cs.mu,
                sigma=cs.sigma,
                beta=cs.direction,
                alpha=cs.vertical_angle,
                direction_sigma=cs.direction_sigma,
                duration=duration + 1.0,
                dt=cs.dt,
                seed=cs.seed,
            )
    wrench = None if d.wrench is None else ConstantWrench(np.array(d.wrench, dtype=float))
    waves = None if d.waves is None else _waves(d.waves)
    if current is None and wrench is None and waves is None:
        return None
    return Environment(current=current, wrench=wrench, waves=waves)


def _waves(w: WavesSpec) -> WaveLoads:
    try:
        sea = SeaState(
            kind=w.spectrum,
            params=w.spectrum_params(),
            heading=w.heading,
            spreading=w.spreading,
            components=w.components,
            directions=w.directions,
            omega_max=w.omega_max,
            seed=w.seed,
        )
    except ParameterError as exc:
        raise ParameterError(f"waves.{exc.name}", exc.problem) from None
    return WaveLoads(sea, model=w.model, froude_krylov=w.froude_krylov, diffraction=w.diffraction)


def _measurement(n: NoiseSpec | None) -> Any:
    if n is None:
        return None
    std = np.array(six("white_std", n.white_std), dtype=float)
    bias = np.array(six("bias", n.bias), dtype=float)
    if not np.any(std) and not np.any(bias) and not n.wrap_yaw:
        return None
    # h is bound when the scenario is run (see BuiltScenario.measurement_for)
    return (std, bias, n.seed, n.wrap_yaw)
