"""Tuning the VFO-ADR gains and filter settings against noise, uncertainty and effort.

:func:`tune` searches a :class:`SearchSpace` of named controller settings (default
:func:`default_space`: ω_o per axis group, K per group, k_p, δ_p, δ_o and the filter time
constants) for the minimum of an :class:`Objective` (a statistic of the window-mean ‖e_p‖ over
the runs, plus λ times that of ‖Γτ‖, plus a penalty per stopped run), one compiled batch per
generation; :func:`write_tune_outputs` writes the tuned scenario file, a report and the
convergence plot.
"""

from .objective import STATISTICS, Objective, Score
from .outputs import tuned_scenario_dict, write_tune_outputs
from .space import DEFAULT_NAMES, DEFAULT_RANGES, SearchSpace, TuneParam, default_space, make_space
from .tuner import OPTIMIZERS, Evaluator, TuneResult, prepare_runs, tune

__all__ = [
    "DEFAULT_NAMES",
    "DEFAULT_RANGES",
    "OPTIMIZERS",
    "STATISTICS",
    "Evaluator",
    "Objective",
    "Score",
    "SearchSpace",
    "TuneParam",
    "TuneResult",
    "default_space",
    "make_space",
    "prepare_runs",
    "tune",
    "tuned_scenario_dict",
    "write_tune_outputs",
]
