"""The controllers a comparison runs: VFO-ADR, its ablations and the baselines of the field.

Each entry turns a built scenario (vehicle, path, gains, horizon) and the path's parametric twin
into the :class:`~vfoadr.engine.Components` and the parameter object of one controller module of
the core. The vehicle, path, disturbances, sensor and initial state are the scenario's, the same
for every controller; only the controller differs.

=====================  ===========================================================================
``vfo-adr``            the paper's cascade as the scenario configures it
``vfo``                the same without drift compensation (δ_p = δ_o = 0 throughout)
``vfo-measured-nu``    the same fed ε from the measured body velocities instead of the ESO's ε̂
                       (ideal velocity sensing; ``measured_nu = 1``), with a 50 ms low-pass on
                       the ε that feeds δ_p, δ_o (see :data:`MEASURED_NU_T_EPS`)
=====================  ===========================================================================

The parametric baselines (3-D ALOS, the guiding vector field) register themselves here too; see
:func:`baseline_names`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from ..engine import Components
from ..errors import ParameterError

__all__ = [
    "BASELINES",
    "MEASURED_NU_T_EPS",
    "Baseline",
    "baseline_names",
    "get_baseline",
    "parse_controllers",
]

#: Low-pass time constant (s) on the measured ε fed to the drift compensation of
#: ``vfo-measured-nu``. A measured ε = J(ν_c⁻ − ν) carries the previous command itself; fed back
#: through δ_o = 1 with one sample of delay it is a marginally stable discrete integrator that
#: chatters once δ ramps in (measured on the paper scenario: ‖Γτ‖ 11.3 over (90, 100] without a
#: filter, 0.116 with 50 ms). The ESO's ε̂ has its own lag; this gives the measured one a
#: comparable one, the scaling filter's T_f of the paper scenario.
MEASURED_NU_T_EPS = 0.05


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
        ``make(built, twin) -> (Components, params)``.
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


def _vfo_adr(built: Any, twin: Any) -> tuple[Components, Any]:
    return _components(built, "vfoadr.core.vfo_adr"), built.params


def _vfo(built: Any, twin: Any) -> tuple[Components, Any]:
    p = built.params
    return _components(built, "vfoadr.core.vfo_adr"), p.with_(
        schedule=replace(p.schedule, delta_p=0.0, delta_o=0.0)
    )


def _vfo_measured_nu(built: Any, twin: Any) -> tuple[Components, Any]:
    p = built.params
    t_eps = p.T_eps if p.T_eps > 0 else max(MEASURED_NU_T_EPS, p.h)
    return _components(built, "vfoadr.core.vfo_adr"), p.with_(measured_nu=1.0, T_eps=t_eps)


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
    """
    return tuple(BASELINES)


def get_baseline(name: str) -> Baseline:
    """A controller by name.

    Parameters
    ----------
    name : str

    Returns
    -------
    Baseline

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

    Returns
    -------
    tuple of str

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
