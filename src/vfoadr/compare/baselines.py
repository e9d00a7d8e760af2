"""The controllers a comparison runs: VFO-ADR, its ablations and the baselines of the field.

Each entry turns a built scenario (vehicle, path, gains, horizon) and the path's parametric twin
into the :class:`~vfoadr.engine.Components` and the parameter object of one controller module of
the core. The vehicle, path, disturbances, sensor and initial state are the scenario's, the same
for every controller; only the controller differs.

=====================  ===========================================================================
``vfo-adr``            the paper's cascade as the scenario configures it
``vfo``                the same without drift compensation (δ_p = δ_o = 0 throughout)
``vfo-measured-nu``    the same fed ε from the measured body velocities instead of the ESO's ε̂
                       (ideal velocity sensing; ``measured_nu = 1``), with a low-pass of at least
                       max(50 ms, 2/ω_o) on the ε that feeds δ_p, δ_o (:data:`MEASURED_NU_T_EPS`)
``alos``               3-D ALOS guidance on the path's parametric twin with the LOS observer and
                       the autopilots (:mod:`vfoadr.core.alos`, :mod:`vfoadr.core.autopilots`)
``gvf``                the 3-D guiding vector field on the two surfaces with the same autopilots
                       (:mod:`vfoadr.core.gvf`)
=====================  ===========================================================================

Their tuning for a scenario (:func:`guidance_tuning`) is geometric: the look-ahead distance is a
quarter of the twin's smallest radius of curvature, at most :data:`LOOKAHEAD_TIME` times the
desired speed (MSS's REMUS demo: 20 m at 1.5 m/s, 13 s) and at most 20 m; the crab-angle adaptation
is critically damped for the linearised cross-track loop, γ = u_d / (4Δ²); the field gains of the
GVF are k = 1/Δ; the autopilots follow from the vehicle's inertia and damping
(:meth:`~vfoadr.core.autopilots.AutopilotParams.for_vehicle` at the desired speed). A comparison
file overrides any of these per controller.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from ..engine import Components
from ..errors import ParameterError

__all__ = [
    "BASELINES",
    "LOOKAHEAD_TIME",
    "MEASURED_NU_T_EPS",
    "Baseline",
    "baseline_names",
    "get_baseline",
    "guidance_tuning",
    "parse_controllers",
]

#: Shortest low-pass time constant (s) on the measured ε fed to the drift compensation of
#: ``vfo-measured-nu``; it is at least 2/ω_o (the slowest ESO bandwidth) too, unless the scenario
#: sets T_eps. A measured ε = J(ν_c⁻ − ν) carries the previous command itself; fed back through
#: δ = 1 with one sample of delay it is a marginally stable discrete integrator that chatters or
#: diverges once δ ramps in (measured: on the paper scenario ‖Γτ‖ over (90, 100] is 11.3 without a
#: filter, 0.116 with 50 ms; on remus-helix, ω_o = 2, the run leaves the path with 0.5 s and
#: follows it within 0.015 m with 1 s). The ESO's ε̂ lags by about 1/ω_o; this gives the measured
#: one a comparable lag.
MEASURED_NU_T_EPS = 0.05

#: Longest look-ahead of the guidance baselines, in seconds of travel at the desired speed: the
#: cross-track error of the linearised LOS loop decays with time constant Δ/u_d.
LOOKAHEAD_TIME = 5.0


@dataclass(frozen=True)
class Baseline:
    """One controller of a comparison.

    Parameters
    ----------
    name : str
        Its name on the command line.
    label : str
        Short label for tables and legends.
    description : str
        One line: what it is and where it comes from.
    make : callable
        ``make(built, twin, overrides=None) -> (Components, params)``; ``overrides`` are
        parameter values that replace the tuning rule's (a comparison file's table).
    parametric : bool
        Whether it follows the twin (a parametric curve) rather than the two surfaces.
    """

    name: str
    label: str
    description: str
    make: Callable[[Any, Any], tuple[Components, Any]]
    parametric: bool = False


def _components(built: Any, controller: str) -> Components:
    base = getattr(built, "components", None) or Components()
    return replace(base, controller=controller)


def _vfo_adr(
    built: Any, twin: Any, overrides: dict[str, Any] | None = None
) -> tuple[Components, Any]:
    p = built.params.with_(**overrides) if overrides else built.params
    return _components(built, "vfoadr.core.vfo_adr"), p


def _vfo(built: Any, twin: Any, overrides: dict[str, Any] | None = None) -> tuple[Components, Any]:
    comp, p = _vfo_adr(built, twin, overrides)
    return comp, p.with_(schedule=replace(p.schedule, delta_p=0.0, delta_o=0.0))


def _vfo_measured_nu(
    built: Any, twin: Any, overrides: dict[str, Any] | None = None
) -> tuple[Components, Any]:
    import numpy as np

    comp, p = _vfo_adr(built, twin, overrides)
    slowest = float(np.min(np.atleast_1d(p.omega_o)))
    t_eps = p.T_eps if p.T_eps > 0 else max(MEASURED_NU_T_EPS, 2.0 / slowest, p.h)
    return comp, p.with_(measured_nu=1.0, T_eps=t_eps)


def guidance_tuning(built: Any, twin: Any) -> dict[str, float]:
    """The scenario-relative tuning of the guidance baselines.

    Parameters
    ----------
    built : BuiltScenario
        The scenario; its controller's desired speed ``u_d`` sets the look-ahead.
    twin : ParametricTwin
        The parametric twin of the path; its curvature bounds the look-ahead.

    Returns
    -------
    dict
        ``delta`` (m, look-ahead), ``gamma`` (adaptation gain), ``k`` (1/m, field gain),
        ``rho_min`` (m, smallest radius of curvature of the twin), ``u_d`` (m/s), ``window``
        (m, half-width of ALOS's projection window).
    """
    import numpy as np

    t = np.asarray(twin.tangents)
    ds = np.diff(np.asarray(twin.s))
    keep = ds > 0  # corners of a polyline are zero-length segments
    turn = np.linalg.norm(np.diff(t, axis=0), axis=1)[keep] / ds[keep]
    kappa = float(np.max(turn)) if turn.size else 0.0
    rho = 1.0 / kappa if kappa > 1e-9 else float("inf")
    u_d = float(built.params.u_d)
    delta = min(20.0, rho / 4.0, LOOKAHEAD_TIME * u_d)
    # the window must not reach the next turn of a helix: at most Δ, at least a few knots
    window = max(10.0 * twin.max_spacing, min(2.0 * delta, 5.0))
    return {
        "delta": delta,
        "gamma": u_d / (4.0 * delta * delta),
        "k": 1.0 / delta,
        "rho_min": rho,
        "u_d": u_d,
        "window": window,
    }


def _autopilot(built: Any, overrides: dict[str, Any]) -> Any:
    from ..core.autopilots import AutopilotParams

    kw = {"speed": float(built.params.u_d), "omega_u": 1.0, **overrides}
    return AutopilotParams.for_vehicle(built.vehicle, **kw)


def _split(overrides: dict[str, Any] | None) -> tuple[dict[str, Any], dict[str, Any]]:
    o = dict(overrides or {})
    ap = o.pop("autopilot", {})
    if not isinstance(ap, dict):
        raise ParameterError("autopilot", "give a table of autopilot settings")
    return o, ap


def _alos(built: Any, twin: Any, overrides: dict[str, Any] | None = None) -> tuple[Components, Any]:
    from ..core.alos import AlosParams

    o, ap = _split(overrides)
    g = guidance_tuning(built, twin)
    wp = getattr(getattr(built.scenario, "path", None), "waypoints", None)
    if wp is not None:
        # a waypoint route is followed as its polyline, as MSS's ALOS does (the distance of the
        # comparison is still measured to the scenario's rounded path)
        import numpy as np

        from ..paths.twin import ParametricTwin

        twin = ParametricTwin.from_waypoints(np.column_stack([wp.x, wp.y, wp.z]))
    kw: dict[str, Any] = {
        "h": built.params.h,
        "u_d": g["u_d"],
        "delta_h": g["delta"],
        "delta_v": g["delta"],
        "gamma_h": g["gamma"],
        "gamma_v": g["gamma"],
        "window": g["window"],
        **o,
    }
    return _components(built, "vfoadr.core.alos"), AlosParams(
        twin=twin, autopilot=_autopilot(built, ap), **kw
    )


def _gvf(built: Any, twin: Any, overrides: dict[str, Any] | None = None) -> tuple[Components, Any]:
    from ..core.gvf import GvfParams

    o, ap = _split(overrides)
    g = guidance_tuning(built, twin)
    kw: dict[str, Any] = {
        "h": built.params.h,
        "u_d": g["u_d"],
        "k1": g["k"],
        "k2": g["k"],
        "crab": 1.0,
        **o,
    }
    return _components(built, "vfoadr.core.gvf"), GvfParams(autopilot=_autopilot(built, ap), **kw)


BASELINES: dict[str, Baseline] = {
    b.name: b
    for b in (
        Baseline(
            "vfo-adr",
            "VFO-ADR",
            "VFO-ADR as configured (Łakomy & Michałek): output feedback, drift compensation",
            _vfo_adr,
        ),
        Baseline(
            "vfo",
            "VFO",
            "VFO-ADR without drift compensation (δ_p = δ_o = 0 throughout)",
            _vfo,
        ),
        Baseline(
            "vfo-measured-nu",
            "VFO, measured ν",
            "VFO-ADR fed ε from the measured ν instead of the ESO's ε̂ (ideal velocity sensing)",
            _vfo_measured_nu,
        ),
        Baseline(
            "alos",
            "3-D ALOS",
            "3-D ALOS guidance (Fossen & Aguiar 2024; MSS ALOS3D.m) on the twin, with autopilots",
            _alos,
            parametric=True,
        ),
        Baseline(
            "gvf",
            "GVF",
            "3-D guiding vector field (Yao et al. 2021) on the two surfaces, with autopilots",
            _gvf,
        ),
    )
}


def register(baseline: Baseline) -> None:
    """Add a controller to :data:`BASELINES` (a name may be registered once).

    Parameters
    ----------
    baseline : Baseline
    """
    if baseline.name in BASELINES:
        raise ValueError(f"baseline {baseline.name!r} is already registered")
    BASELINES[baseline.name] = baseline


def baseline_names() -> tuple[str, ...]:
    """The names of the controllers a comparison can run, in table order.

    Returns
    -------
    tuple of str
        Every name :func:`get_baseline` accepts.
    """
    return tuple(BASELINES)


def get_baseline(name: str) -> Baseline:
    """A controller by name.

    Parameters
    ----------
    name : str
        One of :func:`baseline_names`.

    Returns
    -------
    Baseline
        Its label, description and the function that makes its components.

    Raises
    ------
    ParameterError
        For an unknown name (the message lists the valid ones).
    """
    try:
        return BASELINES[name]
    except KeyError:
        raise ParameterError(
            "controllers", f"unknown controller {name!r}; choose from {', '.join(BASELINES)}"
        ) from None


def parse_controllers(text: str | None) -> tuple[str, ...]:
    """The controller names of ``--controllers a,b,c`` (all of them when ``None``).

    Parameters
    ----------
    text : str or None
        Comma-separated names (spaces around them ignored), or None for all.

    Returns
    -------
    tuple of str
        The names in the order given (every one of :func:`baseline_names` for None).

    Raises
    ------
    ParameterError
        For an empty list, an unknown or a repeated name.
    """
    if text is None:
        return baseline_names()
    names = tuple(n.strip() for n in str(text).split(","))
    if not names or any(not n for n in names):
        raise ParameterError(
            "controllers", f"give a comma-separated list from {', '.join(BASELINES)}"
        )
    for n in names:
        get_baseline(n)
    if len(set(names)) != len(names):
        raise ParameterError("controllers", f"a controller is named twice in {text!r}")
    return names
