"""Tuning the VFO-ADR gains and filter settings against noise, uncertainty and effort.

:func:`tune` searches a :class:`SearchSpace` of named controller settings (default
:func:`default_space`: ω_o per axis group, K per group, k_p, δ_p, δ_o and the filter time
constants) for the minimum of an :class:`Objective` (a statistic of the window-mean ‖e_p‖ over
the runs, plus λ times that of ‖Γτ‖, plus a penalty per stopped run), one compiled batch per
generation (or by successive halving over the draws, :func:`halving_schedule`, one batch a
rung), optionally validated on draws the search never saw; :func:`write_tune_outputs` writes the
tuned scenario file, a report and the convergence plot.
"""

from .objective import STATISTICS, Objective, RunPart, Score
from .outputs import tuned_scenario_dict, write_tune_outputs
from .space import DEFAULT_NAMES, DEFAULT_RANGES, SearchSpace, TuneParam, default_space, make_space
from .tuner import (
    OPTIMIZERS,
    TUNE_SEED_OFFSET,
    Evaluator,
    TuneResult,
    halving_schedule,
    ideal_scenario,
    prepare_runs,
    resolve_tune_seed,
    tune,
)

__all__ = [
    "DEFAULT_NAMES",
    "DEFAULT_RANGES",
    "OPTIMIZERS",
    "STATISTICS",
    "TUNE_SEED_OFFSET",
    "Evaluator",
    "Objective",
    "RunPart",
    "Score",
    "SearchSpace",
    "TuneParam",
    "TuneResult",
    "default_space",
    "halving_schedule",
    "ideal_scenario",
    "make_space",
    "prepare_runs",
    "resolve_tune_seed",
    "tune",
    "tuned_scenario_dict",
    "write_tune_outputs",
]
