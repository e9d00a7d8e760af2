"""vfoadr: robust output-feedback VFO-ADR path following of underactuated 3D vehicles.

The front door: ``import vfoadr as vf`` gives the names a user needs, in one flat namespace
(:data:`__all__`), whichever module defines them::

    import vfoadr as vf

    run = vf.run_scenario(vf.load_scenario("paper-helix"))
    table = vf.format_metrics_table(run.metrics)  # the text `vfoadr run` prints

    path = vf.ExpressionPath("x**2/9 + y**2/4 - 1", "z - 0.2*x")
    result = vf.simulate_closed_loop(vf.paper_ellipsoid(), path, vf.ControllerParams(h=2e-3),
                                     [3.5, 0, 0.7, 0, 0, -0.8], t_final=60.0)

These names stay where they are when the modules behind them move. Each is documented once, in
the API reference's front-door section; the subpackages (:mod:`vfoadr.scenarios`,
:mod:`vfoadr.compare`, ...) hold the rest, and are attributes too (``vf.scenarios``).

A few names differ from the name in their home module, where that name is taken:
``vf.compare_controllers`` is ``vfoadr.compare.compare`` and ``vf.tune_controller`` is
``vfoadr.tune.tune`` (``vf.compare`` and ``vf.tune`` are the subpackages, whatever was imported
before), and the figures of a comparison are ``vf.plot_comparison_paths``, ``_distance``,
``_commands``, ``_controls`` and ``vf.plot_study_comparison`` (``vf.plot_commands`` and
``vf.plot_controls`` are the run's Fig. 3d and 3e).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._version import __version__ as __version__

# The front door, name -> the public module it is taken from. The names are loaded on first
# use (PEP 562), not here: the modules behind them bring numba, scipy and pydantic (about a
# second), and every ``vfoadr`` command, ``vfoadr --help`` included, imports this package first.
_HOME: dict[str, str] = {
    # running a scenario
    "Scenario": "vfoadr.scenarios",
    "BuiltScenario": "vfoadr.scenarios",
    "ScenarioRun": "vfoadr.scenarios",
    "load_scenario": "vfoadr.scenarios",
    "scenario_from_dict": "vfoadr.scenarios",
    "parse_overrides": "vfoadr.scenarios",
    "builtin_scenarios": "vfoadr.scenarios",
    "builtins": "vfoadr.registry",
    "run_scenario": "vfoadr.scenarios",
    "write_outputs": "vfoadr.scenarios",
    "scenario_json_schema": "vfoadr.scenarios",
    "Ensemble": "vfoadr.scenarios.ensemble",
    "run_ensemble": "vfoadr.scenarios.ensemble",
    "format_metrics_table": "vfoadr.report",
    "format_view_line": "vfoadr.report",
    # the closed loop
    "simulate_closed_loop": "vfoadr.engine.closed_loop",
    "SimulationResult": "vfoadr.simulation",
    "simulate": "vfoadr.simulation",
    "distance_to_path": "vfoadr.simulation.metrics",
    "Case": "vfoadr.engine",
    "BatchResult": "vfoadr.engine",
    "run_case": "vfoadr.engine",
    "run_batch": "vfoadr.engine",
    "simulate_fast": "vfoadr.engine",
    "Environment": "vfoadr.environment",
    "ConstantCurrent": "vfoadr.environment",
    "TimeVaryingCurrent": "vfoadr.environment",
    "GaussMarkovCurrent": "vfoadr.environment",
    "ConstantWrench": "vfoadr.environment",
    "current_from_speed_direction": "vfoadr.environment",
    "SeaState": "vfoadr.waves",
    "WaveLoads": "vfoadr.waves",
    "spheroid_rao": "vfoadr.waves",
    "MeasurementNoise": "vfoadr.measurement",
    "SensorSuite": "vfoadr.sensors",
    "builtin_suites": "vfoadr.sensors",
    # the controller
    "ControllerParams": "vfoadr.control",
    "DeltaSchedule": "vfoadr.control",
    "CommandScaling": "vfoadr.control",
    "eso_gains": "vfoadr.control",
    "VfoAdrController": "vfoadr.control",
    "controller_step": "vfoadr.control",
    "ObserverDesign": "vfoadr.control.design",
    "design_observer": "vfoadr.control.design",
    "noise_figures": "vfoadr.control.design",
    "ControllerNode": "vfoadr.robot",
    "SimVehicle": "vfoadr.robot",
    # paths
    "ExpressionPath": "vfoadr.paths",
    "CallablePath": "vfoadr.paths",
    "helix": "vfoadr.paths",
    "line": "vfoadr.paths",
    "circle": "vfoadr.paths",
    "get_path": "vfoadr.paths",
    "builtin_paths": "vfoadr.paths",
    "waypoint_path": "vfoadr.paths",
    "check_path": "vfoadr.paths",
    "check_point": "vfoadr.paths",
    "PathCheck": "vfoadr.paths",
    "trace_twin": "vfoadr.paths",
    "ParametricTwin": "vfoadr.paths",
    # vehicles
    "VehicleParams": "vfoadr.vehicles",
    "ActuatedVehicleParams": "vfoadr.vehicles",
    "CrossFlowDrag": "vfoadr.vehicles",
    "HullLiftDrag": "vfoadr.vehicles",
    "SpheroidHull": "vfoadr.vehicles",
    "ellipsoid_vehicle": "vfoadr.vehicles",
    "damping_from_time_constants": "vfoadr.vehicles",
    "rigid_body_mass_matrix": "vfoadr.vehicles",
    "b_hat_of": "vfoadr.vehicles",
    "get_vehicle": "vfoadr.vehicles",
    "builtin_vehicles": "vfoadr.vehicles",
    "paper_airship": "vfoadr.vehicles",
    "paper_ellipsoid": "vfoadr.vehicles",
    "remus100": "vfoadr.vehicles",
    "remus100_actuated": "vfoadr.vehicles",
    # studies
    "StudySpec": "vfoadr.studies",
    "load_study": "vfoadr.studies",
    "study_from_dict": "vfoadr.studies",
    "builtin_studies": "vfoadr.studies",
    "plan_study": "vfoadr.studies",
    "StudyPlan": "vfoadr.studies",
    "estimate_study": "vfoadr.studies",
    "run_study": "vfoadr.studies",
    "resume_plan": "vfoadr.studies",
    "reduce_study": "vfoadr.studies",
    "StudyOutcome": "vfoadr.studies",
    "StudyStore": "vfoadr.studies",
    "make_executor": "vfoadr.studies",
    "SerialExecutor": "vfoadr.studies",
    "ProcessExecutor": "vfoadr.studies",
    "DaskExecutor": "vfoadr.studies",
    "format_summary": "vfoadr.studies",
    # comparisons
    "compare_controllers": "vfoadr.compare",
    "compare_study": "vfoadr.compare",
    "Comparison": "vfoadr.compare",
    "StudyComparison": "vfoadr.compare",
    "Baseline": "vfoadr.compare",
    "baseline_names": "vfoadr.compare",
    "get_baseline": "vfoadr.compare",
    "ComparisonSpec": "vfoadr.compare",
    "load_comparison": "vfoadr.compare",
    "builtin_comparisons": "vfoadr.compare",
    "write_comparison": "vfoadr.compare",
    # tuning
    "tune_controller": "vfoadr.tune",
    "TuneResult": "vfoadr.tune",
    "SearchSpace": "vfoadr.tune",
    "TuneParam": "vfoadr.tune",
    "Objective": "vfoadr.tune",
    "default_space": "vfoadr.tune",
    "make_space": "vfoadr.tune",
    "write_tune_outputs": "vfoadr.tune",
    # figures
    "plot_path_3d": "vfoadr.plots",
    "plot_errors": "vfoadr.plots",
    "plot_auxiliary_errors": "vfoadr.plots",
    "plot_commands": "vfoadr.plots",
    "plot_controls": "vfoadr.plots",
    "save_figures": "vfoadr.plots",
    "plot_navigation_error": "vfoadr.plots_navigation",
    "plot_actuators": "vfoadr.plots_actuated",
    "plot_crab_angles": "vfoadr.plots_actuated",
    "plot_sea": "vfoadr.plots_sea",
    "plot_distributions": "vfoadr.studies.plots",
    "plot_envelope": "vfoadr.studies.plots",
    "plot_worst_paths": "vfoadr.studies.plots",
    "plot_comparison_paths": "vfoadr.compare.plots",
    "plot_comparison_distance": "vfoadr.compare.plots",
    "plot_comparison_commands": "vfoadr.compare.plots",
    "plot_comparison_controls": "vfoadr.compare.plots",
    "plot_study_comparison": "vfoadr.compare.plots",
    # errors
    "VfoadrError": "vfoadr.errors",
    "ParameterError": "vfoadr.errors",
    "PathError": "vfoadr.errors",
    "ScenarioError": "vfoadr.errors",
    "SimulationError": "vfoadr.errors",
    "SingularityError": "vfoadr.errors",
    "DivergenceError": "vfoadr.errors",
}

# A front-door name that differs from the name in its home module (there it is the second).
_ALIAS: dict[str, str] = {
    "compare_controllers": "compare",
    "tune_controller": "tune",
    "plot_comparison_paths": "plot_paths",
    "plot_comparison_distance": "plot_distance",
    "plot_comparison_commands": "plot_commands",
    "plot_comparison_controls": "plot_controls",
    "plot_study_comparison": "plot_study",
}

# Subpackages and modules reachable as attributes (``vf.compare.baseline_names()``), also
# before anything imported them.
_SUBMODULES = frozenset(
    {
        "compare",
        "control",
        "engine",
        "environment",
        "errors",
        "geometry",
        "measurement",
        "paths",
        "plot_helpers",
        "plots",
        "report",
        "robot",
        "scenarios",
        "sensors",
        "simulation",
        "studies",
        "tune",
        "vehicles",
        "waves",
    }
)

__all__ = [
    "ActuatedVehicleParams",
    "Baseline",
    "BatchResult",
    "BuiltScenario",
    "CallablePath",
    "Case",
    "CommandScaling",
    "Comparison",
    "ComparisonSpec",
    "ConstantCurrent",
    "ConstantWrench",
    "ControllerNode",
    "ControllerParams",
    "CrossFlowDrag",
    "DaskExecutor",
    "DeltaSchedule",
    "DivergenceError",
    "Ensemble",
    "Environment",
    "ExpressionPath",
    "GaussMarkovCurrent",
    "HullLiftDrag",
    "MeasurementNoise",
    "Objective",
    "ObserverDesign",
    "ParameterError",
    "ParametricTwin",
    "PathCheck",
    "PathError",
    "ProcessExecutor",
    "Scenario",
    "ScenarioError",
    "ScenarioRun",
    "SeaState",
    "SearchSpace",
    "SensorSuite",
    "SerialExecutor",
    "SimVehicle",
    "SimulationError",
    "SimulationResult",
    "SingularityError",
    "SpheroidHull",
    "StudyComparison",
    "StudyOutcome",
    "StudyPlan",
    "StudySpec",
    "StudyStore",
    "TimeVaryingCurrent",
    "TuneParam",
    "TuneResult",
    "VehicleParams",
    "VfoAdrController",
    "VfoadrError",
    "WaveLoads",
    "b_hat_of",
    "baseline_names",
    "builtin_comparisons",
    "builtin_paths",
    "builtin_scenarios",
    "builtin_studies",
    "builtin_suites",
    "builtin_vehicles",
    "builtins",
    "check_path",
    "check_point",
    "circle",
    "compare_controllers",
    "compare_study",
    "controller_step",
    "current_from_speed_direction",
    "damping_from_time_constants",
    "default_space",
    "design_observer",
    "distance_to_path",
    "ellipsoid_vehicle",
    "eso_gains",
    "estimate_study",
    "format_metrics_table",
    "format_summary",
    "format_view_line",
    "get_baseline",
    "get_path",
    "get_vehicle",
    "helix",
    "line",
    "load_comparison",
    "load_scenario",
    "load_study",
    "make_executor",
    "make_space",
    "noise_figures",
    "paper_airship",
    "paper_ellipsoid",
    "parse_overrides",
    "plan_study",
    "plot_actuators",
    "plot_auxiliary_errors",
    "plot_commands",
    "plot_comparison_commands",
    "plot_comparison_controls",
    "plot_comparison_distance",
    "plot_comparison_paths",
    "plot_controls",
    "plot_crab_angles",
    "plot_distributions",
    "plot_envelope",
    "plot_errors",
    "plot_navigation_error",
    "plot_path_3d",
    "plot_sea",
    "plot_study_comparison",
    "plot_worst_paths",
    "reduce_study",
    "remus100",
    "remus100_actuated",
    "resume_plan",
    "rigid_body_mass_matrix",
    "run_batch",
    "run_case",
    "run_ensemble",
    "run_scenario",
    "run_study",
    "save_figures",
    "scenario_from_dict",
    "scenario_json_schema",
    "simulate",
    "simulate_closed_loop",
    "simulate_fast",
    "spheroid_rao",
    "study_from_dict",
    "trace_twin",
    "tune_controller",
    "waypoint_path",
    "write_comparison",
    "write_outputs",
    "write_tune_outputs",
]

if TYPE_CHECKING:  # what a type checker sees: the same names, imported eagerly
    from .compare import Baseline as Baseline
    from .compare import Comparison as Comparison
    from .compare import ComparisonSpec as ComparisonSpec
    from .compare import StudyComparison as StudyComparison
    from .compare import baseline_names as baseline_names
    from .compare import builtin_comparisons as builtin_comparisons
    from .compare import compare as compare_controllers
    from .compare import compare_study as compare_study
    from .compare import get_baseline as get_baseline
    from .compare import load_comparison as load_comparison
    from .compare import write_comparison as write_comparison
    from .compare.plots import plot_commands as plot_comparison_commands
    from .compare.plots import plot_controls as plot_comparison_controls
    from .compare.plots import plot_distance as plot_comparison_distance
    from .compare.plots import plot_paths as plot_comparison_paths
    from .compare.plots import plot_study as plot_study_comparison
    from .control import CommandScaling as CommandScaling
    from .control import ControllerParams as ControllerParams
    from .control import DeltaSchedule as DeltaSchedule
    from .control import VfoAdrController as VfoAdrController
    from .control import controller_step as controller_step
    from .control import eso_gains as eso_gains
    from .control.design import ObserverDesign as ObserverDesign
    from .control.design import design_observer as design_observer
    from .control.design import noise_figures as noise_figures
    from .engine import BatchResult as BatchResult
    from .engine import Case as Case
    from .engine import run_batch as run_batch
    from .engine import run_case as run_case
    from .engine import simulate_fast as simulate_fast
    from .engine.closed_loop import (
        simulate_closed_loop as simulate_closed_loop,
    )
    from .environment import ConstantCurrent as ConstantCurrent
    from .environment import ConstantWrench as ConstantWrench
    from .environment import Environment as Environment
    from .environment import GaussMarkovCurrent as GaussMarkovCurrent
    from .environment import TimeVaryingCurrent as TimeVaryingCurrent
    from .environment import current_from_speed_direction as current_from_speed_direction
    from .errors import DivergenceError as DivergenceError
    from .errors import ParameterError as ParameterError
    from .errors import PathError as PathError
    from .errors import ScenarioError as ScenarioError
    from .errors import SimulationError as SimulationError
    from .errors import SingularityError as SingularityError
    from .errors import VfoadrError as VfoadrError
    from .measurement import (
        MeasurementNoise as MeasurementNoise,
    )
    from .paths import CallablePath as CallablePath
    from .paths import ExpressionPath as ExpressionPath
    from .paths import ParametricTwin as ParametricTwin
    from .paths import PathCheck as PathCheck
    from .paths import builtin_paths as builtin_paths
    from .paths import check_path as check_path
    from .paths import check_point as check_point
    from .paths import circle as circle
    from .paths import get_path as get_path
    from .paths import helix as helix
    from .paths import line as line
    from .paths import trace_twin as trace_twin
    from .paths import waypoint_path as waypoint_path
    from .plots import plot_auxiliary_errors as plot_auxiliary_errors
    from .plots import plot_commands as plot_commands
    from .plots import plot_controls as plot_controls
    from .plots import plot_errors as plot_errors
    from .plots import plot_path_3d as plot_path_3d
    from .plots import save_figures as save_figures
    from .plots_actuated import plot_actuators as plot_actuators
    from .plots_actuated import plot_crab_angles as plot_crab_angles
    from .plots_navigation import (
        plot_navigation_error as plot_navigation_error,
    )
    from .plots_sea import plot_sea as plot_sea
    from .registry import builtins as builtins
    from .report import format_metrics_table as format_metrics_table
    from .report import format_view_line as format_view_line
    from .robot import ControllerNode as ControllerNode
    from .robot import SimVehicle as SimVehicle
    from .scenarios import BuiltScenario as BuiltScenario
    from .scenarios import Scenario as Scenario
    from .scenarios import ScenarioRun as ScenarioRun
    from .scenarios import builtin_scenarios as builtin_scenarios
    from .scenarios import load_scenario as load_scenario
    from .scenarios import parse_overrides as parse_overrides
    from .scenarios import run_scenario as run_scenario
    from .scenarios import scenario_from_dict as scenario_from_dict
    from .scenarios import scenario_json_schema as scenario_json_schema
    from .scenarios import write_outputs as write_outputs
    from .scenarios.ensemble import Ensemble as Ensemble
    from .scenarios.ensemble import run_ensemble as run_ensemble
    from .sensors import SensorSuite as SensorSuite
    from .sensors import builtin_suites as builtin_suites
    from .simulation import SimulationResult as SimulationResult
    from .simulation import simulate as simulate
    from .simulation.metrics import (
        distance_to_path as distance_to_path,
    )
    from .studies import DaskExecutor as DaskExecutor
    from .studies import ProcessExecutor as ProcessExecutor
    from .studies import SerialExecutor as SerialExecutor
    from .studies import StudyOutcome as StudyOutcome
    from .studies import StudyPlan as StudyPlan
    from .studies import StudySpec as StudySpec
    from .studies import StudyStore as StudyStore
    from .studies import builtin_studies as builtin_studies
    from .studies import estimate_study as estimate_study
    from .studies import format_summary as format_summary
    from .studies import load_study as load_study
    from .studies import make_executor as make_executor
    from .studies import plan_study as plan_study
    from .studies import reduce_study as reduce_study
    from .studies import resume_plan as resume_plan
    from .studies import run_study as run_study
    from .studies import study_from_dict as study_from_dict
    from .studies.plots import plot_distributions as plot_distributions
    from .studies.plots import plot_envelope as plot_envelope
    from .studies.plots import plot_worst_paths as plot_worst_paths
    from .tune import Objective as Objective
    from .tune import SearchSpace as SearchSpace
    from .tune import TuneParam as TuneParam
    from .tune import TuneResult as TuneResult
    from .tune import default_space as default_space
    from .tune import make_space as make_space
    from .tune import tune as tune_controller
    from .tune import write_tune_outputs as write_tune_outputs
    from .vehicles import ActuatedVehicleParams as ActuatedVehicleParams
    from .vehicles import CrossFlowDrag as CrossFlowDrag
    from .vehicles import HullLiftDrag as HullLiftDrag
    from .vehicles import SpheroidHull as SpheroidHull
    from .vehicles import VehicleParams as VehicleParams
    from .vehicles import b_hat_of as b_hat_of
    from .vehicles import builtin_vehicles as builtin_vehicles
    from .vehicles import damping_from_time_constants as damping_from_time_constants
    from .vehicles import ellipsoid_vehicle as ellipsoid_vehicle
    from .vehicles import get_vehicle as get_vehicle
    from .vehicles import paper_airship as paper_airship
    from .vehicles import paper_ellipsoid as paper_ellipsoid
    from .vehicles import remus100 as remus100
    from .vehicles import remus100_actuated as remus100_actuated
    from .vehicles import rigid_body_mass_matrix as rigid_body_mass_matrix
    from .waves import SeaState as SeaState
    from .waves import WaveLoads as WaveLoads
    from .waves import spheroid_rao as spheroid_rao


def __getattr__(name: str) -> Any:
    if name in _HOME:
        value = getattr(importlib.import_module(_HOME[name]), _ALIAS.get(name, name))
        globals()[name] = value  # the next access is a plain module attribute
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__) | _SUBMODULES)
