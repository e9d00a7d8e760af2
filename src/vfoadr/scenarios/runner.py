"""Running a scenario and writing its outputs (results, metrics, figures) atomically."""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._json import finite_or_none
from ..engine import ENGINES as _ENGINES
from ..engine import unsupported_reason
from ..engine.closed_loop import simulate_closed_loop
from ..errors import ScenarioError, SimulationError
from ..progress import ProgressMeter
from ..simulation.metrics import METRIC_LABELS, PAPER_TABLE2
from ..simulation.results import SimulationResult
from .build import Scenario
from .built import BuiltScenario
from .loader import load_scenario
from .preflight import MARKER, check_size, output_folder, run_estimate

__all__ = [
    "ENGINES",
    "MARKER",
    "ScenarioRun",
    "choose_engine",
    "metrics_rows",
    "run_scenario",
    "write_outputs",
]


@dataclass
class ScenarioRun:
    """A finished (or stopped) scenario run.

    Attributes
    ----------
    scenario : Scenario
    built : BuiltScenario
    result : SimulationResult
        Logged signals (partial when the run stopped).
    metrics : dict
        Table-2 metrics over every sample.
    error : SimulationError or None
        Why the run stopped early, if it did.
    engine : str
        Which implementation ran (``"fast"`` or ``"python"``).
    files : list of Path
        The files :func:`write_outputs` wrote (empty until then).
    engine_note : str or None
        Why the loop ran in Python under ``engine="auto"``; ``None`` when compiled or asked for.
    notes : tuple of str
        What was adapted while building (metric windows scaled to the horizon).
    """

    scenario: Scenario
    built: BuiltScenario
    result: SimulationResult
    metrics: dict[str, Any]
    error: SimulationError | None = None
    engine: str = "fast"
    files: list[Path] = field(default_factory=list)
    engine_note: str | None = None
    notes: tuple[str, ...] = ()

    @property
    def completed(self) -> bool:
        """Whether the run reached its horizon (or its goal), lost or not."""
        return self.error is None

    @property
    def lost(self) -> str | None:
        """The one-line reason when the run ran to its end but lost its path or crawled."""
        if self.error is not None or self.result.attrs.get("status") != "lost":
            return None
        return str(self.result.attrs.get("lost_message"))

    @property
    def status(self) -> str:
        """``"completed"``, ``"stopped"`` (ended early) or ``"lost"`` (lost its path or crawled)."""
        if self.error is not None:
            return "stopped"
        return "lost" if self.lost else "completed"


ENGINES = _ENGINES


def choose_engine(built: BuiltScenario, engine: str = "auto") -> tuple[str, str | None]:
    """How a scenario's loop runs, and why not compiled when it is not.

    Parameters
    ----------
    built : BuiltScenario
        The built scenario (its path, environment, measurement model and windows decide).
    engine : str
        ``"auto"`` (compiled where it applies), ``"fast"`` (compiled, or an error) or
        ``"python"`` (the loop in Python around the compiled pieces).

    Returns
    -------
    engine : str
        ``"fast"`` or ``"python"``.
    reason : str or None
        Why ``"auto"`` runs the loop in Python.

    Raises
    ------
    ScenarioError
        For an unknown engine, or ``"fast"`` on a case it cannot compile.
    """
    if engine == "reference":
        raise ScenarioError(
            "engine: 'reference' is gone (the numpy reference is now the tests' oracle); "
            f"choose from {', '.join(ENGINES)}"
        )
    if engine not in ENGINES:
        raise ScenarioError(f"engine: unknown engine {engine!r}; choose from {', '.join(ENGINES)}")
    if engine == "python":
        return "python", None
    reason = unsupported_reason(built.path, built.env, built.measurement_model(), built.windows)
    if reason is None:
        return "fast", None
    if engine == "fast":
        raise ScenarioError(f"engine: the fast engine cannot run this scenario: {reason}")
    return "python", reason


def run_scenario(
    scenario: Scenario | str | os.PathLike[str],
    *,
    progress: ProgressMeter | None = None,
    engine: str = "auto",
    built: BuiltScenario | None = None,
    allow_large: bool = False,
) -> ScenarioRun:
    """Build and simulate a scenario; a stopped run is returned with its error, not raised.

    Parameters
    ----------
    scenario : Scenario, str or path-like
        Validated scenario, or what :func:`~vfoadr.scenarios.load_scenario` takes (a built-in
        name or a TOML file), loaded first.
    progress : ProgressMeter, optional
        Told the number of steps.
    engine : str
        ``"auto"`` (default: the compiled loop where it applies), ``"fast"`` or ``"python"``.
    built : BuiltScenario, optional
        The result of ``scenario.build()`` when the caller already has it.
    allow_large : bool
        Run even when the size estimate is above this machine's limits (see
        :func:`vfoadr.scenarios.preflight.check_size`).

    Returns
    -------
    ScenarioRun
        ``run.engine`` says how the loop ran, ``run.engine_note`` why it was not compiled,
        ``run.notes`` what was adapted (metric windows scaled to the horizon).

    Raises
    ------
    ScenarioError
        When the scenario is inconsistent (see :meth:`Scenario.build`), the engine unknown, or
        the run too big for this machine.
    TypeError
        For a ``scenario`` that is none of these.
    """
    if isinstance(scenario, str | os.PathLike):
        scenario = load_scenario(scenario)
    elif not isinstance(scenario, Scenario):
        raise TypeError(
            "scenario: give a Scenario (vfoadr.load_scenario), a built-in name or a TOML file, "
            f"not {type(scenario).__name__}"
        )
    b = built if built is not None else scenario.build()
    which, note = choose_engine(b, engine)
    check_size(run_estimate(b), allow_large=allow_large)
    args = (b.vehicle, b.path, b.params, b.eta0, b.nu0)
    common = {
        "t_final": b.t_final,
        "env": b.env,
        "measurement": b.measurement_model(),
        "decimation": b.decimation,
        "windows": b.windows,
        "navigation": b.navigation,
        "watch": b.watch,
    }
    try:
        result = simulate_closed_loop(*args, **common, progress=progress, engine=which)
        error = None
    except SimulationError as exc:
        result = exc.result  # type: ignore[assignment]
        error = exc
    result.attrs["scenario"] = scenario.name
    if b.notes:
        result.attrs["notes"] = list(b.notes)
    run = ScenarioRun(scenario, b, result, dict(result.attrs["metrics"]), error, which)
    run.engine_note = note
    run.notes = b.notes
    return run


def metrics_rows(metrics: dict[str, Any], paper: bool = True) -> list[dict[str, Any]]:
    """Flatten metrics into rows ``{signal, window, value, paper}`` for tables and CSV.

    Parameters
    ----------
    metrics : dict
        As in ``result.attrs["metrics"]``.
    paper : bool
        Whether to add the paper's value where the window matches Table 2.

    Returns
    -------
    list of dict
        One row per window mean and per ultimate bound, with keys ``kind`` (``"mean"`` or
        ``"sup"``), ``signal`` (label), ``key``, ``window``, ``value`` and ``paper`` (the
        paper's Table-2 value, or ``None``).
    """
    rows = []
    for win, vals in metrics["window_means"].items():
        for key, label in METRIC_LABELS.items():
            ref = PAPER_TABLE2["window_means"].get(win, {}).get(key) if paper else None
            rows.append(
                {
                    "kind": "mean",
                    "signal": label,
                    "key": key,
                    "window": win,
                    "value": vals[key],
                    "paper": ref,
                }
            )
    sup = metrics["sup"]
    for key, label in (("e_2pi", "sup ‖e_2π‖"), ("e_p", "sup ‖e_p‖")):
        ref = PAPER_TABLE2["sup"][key] if paper and sup["window"] == "[90, 100]" else None
        rows.append(
            {
                "kind": "sup",
                "signal": label,
                "key": key,
                "window": sup["window"],
                "value": sup[key],
                "paper": ref,
            }
        )
    return rows


def write_outputs(
    run: ScenarioRun,
    outdir: str | os.PathLike[str],
    *,
    figures: bool | None = None,
    on_file: Callable[[Path], None] | None = None,
    figure_workers: int = 1,
) -> list[Path]:
    """Write a run's outputs into ``outdir``, all or nothing.

    Everything is written into a temporary sibling folder that is renamed onto ``outdir`` at the
    end, so an interrupted write leaves no half-written folder. An existing ``outdir`` is
    replaced only if vfoadr wrote it (it holds :data:`MARKER`).

    Files: ``results.nc`` (NetCDF), ``metrics.json``, ``metrics.csv``, ``scenario.json``,
    ``vfoadr-run.json``, optional ``results.csv`` and the Fig. 3 PNGs (plus ``actuators.png``
    and ``crab_angles.png`` for a vehicle with real actuators, and ``navigation_error.png``
    when the controller read anything but the true state).

    Parameters
    ----------
    run : ScenarioRun
        The run to write; its ``files`` is set to the files written.
    outdir : path-like
        The output folder (created, or replaced when vfoadr wrote it).
    figures : bool, optional
        Override the scenario's ``output.figures``.
    on_file : callable, optional
        Called with each final path (for reporting).
    figure_workers : int
        Draw the figures in this many processes (see :func:`vfoadr.plots.save_figures`).

    Returns
    -------
    list of Path
        The files written (at their final location).
    """
    out = Path(outdir)
    attrs = run.result.attrs
    status = {
        "scenario": run.scenario.name,
        "status": run.status,
        "stop_reason": None if run.error is None else run.error.cause,
        "stop_time": None if run.error is None else run.error.time,
        "lost_reason": attrs.get("lost_reason") if run.lost else None,
        "lost_time": attrs.get("lost_time") if run.lost else None,
        "arrived_time": attrs.get("arrived_time"),
        "message": str(run.error) if run.error is not None else run.lost,
        "engine": run.engine,
    }
    with output_folder(out, status) as tmp:
        spec = run.scenario.output
        if spec.netcdf:
            run.result.to_netcdf(tmp / "results.nc")
        if spec.csv:
            run.result.to_csv(tmp / "results.csv")
        (tmp / "metrics.json").write_text(
            json.dumps(
                finite_or_none(
                    {
                        **status,
                        "metrics_of": "true state",
                        "metrics": run.metrics,
                        "metrics_view": run.result.attrs.get("metrics_view", run.metrics),
                        "paper": PAPER_TABLE2,
                    }
                ),
                indent=2,
                allow_nan=False,
            )
            + "\n",
            "utf-8",
        )
        rows = metrics_rows(run.metrics)
        with open(tmp / "metrics.csv", "w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["kind"])
            writer.writeheader()
            writer.writerows({k: "" if v is None else v for k, v in r.items()} for r in rows)
        (tmp / "scenario.json").write_text(run.scenario.model_dump_json(indent=2) + "\n", "utf-8")
        if (spec.figures if figures is None else figures) and len(run.result.t) > 1:
            from ..plots import save_figures

            length = _curve_length(run)
            # 1 cm steps, but at most about 5000 of them (a kilometre-long route)
            ref = run.built.path.trace(run.built.eta0[:3], length, step=max(0.01, length / 5000))
            save_figures(run.result, tmp, reference=ref, workers=figure_workers)
            _actuator_figures(run, tmp)
            _navigation_figures(run, tmp)
            _sea_figures(run, tmp)
    files = sorted(p for p in out.iterdir() if p.is_file())
    for f in files:
        if on_file is not None:
            on_file(f)
    run.files = files
    return files


def _actuator_figures(run: ScenarioRun, folder: Path) -> None:
    # a vehicle with real actuators: its actuator signals and crab angles, with its limits
    from ..plots_actuated import has_actuators, save_actuator_figures

    act = getattr(run.built.vehicle, "actuators", None)
    if act is not None and has_actuators(run.result):
        save_actuator_figures(run.result, folder, n_max=act.n_max, delta_max=act.delta_max)


def _navigation_figures(run: ScenarioRun, folder: Path) -> None:
    # sensors that are not ideal: what the controller read against the truth
    from ..plots_navigation import has_navigation_error, save_navigation_figures

    if has_navigation_error(run.result):
        save_navigation_figures(run.result, folder)


def _sea_figures(run: ScenarioRun, folder: Path) -> None:
    # a run in a sea: the surface above the vehicle and the loads beside the path error
    env = run.built.env
    loads = None if env is None else env.waves
    if loads is not None:
        from ..plots_sea import save_sea_figures

        save_sea_figures(run.result, folder, loads, run.built.vehicle.spheroid)


def _curve_length(run: ScenarioRun) -> float:
    # long enough to cover the travelled distance, plus a margin
    import numpy as np

    p = run.result["eta"][:, :3]
    travelled = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) if len(p) > 1 else 0.0
    return max(1.0, 1.2 * travelled + 0.5)
