"""Robustness studies: Monte Carlo over uncertainty, disturbances and noise (plan → run → reduce).

A study names a base scenario and distributions over its keys (:mod:`.spec`); :func:`plan_study`
draws every run from one master seed; :func:`run_study` runs them through a swappable executor
(serial, local processes, Dask), persisting each finished run so an interrupted study resumes
without losing or repeating any (damaged or foreign records are moved aside and run again);
:func:`reduce_study` writes the table, summary and figures. :func:`estimate_study` sizes a
plan before it runs (runs, steps, disk space).
"""

from .estimate import StudyEstimate, estimate_study
from .execute import (
    DaskExecutor,
    ProcessExecutor,
    SerialExecutor,
    flatten_metrics,
    make_executor,
    run_chunk,
)
from .plan import RunPlan, StudyPlan, plan_study
from .spec import StudySpec, VarySpec, builtin_studies, check_param, load_study, study_from_dict
from .store import StudyStore
from .study import KEY_METRICS, StudyOutcome, format_summary, reduce_study, resume_plan, run_study

__all__ = [
    "KEY_METRICS",
    "DaskExecutor",
    "ProcessExecutor",
    "RunPlan",
    "SerialExecutor",
    "StudyEstimate",
    "StudyOutcome",
    "StudyPlan",
    "StudySpec",
    "StudyStore",
    "VarySpec",
    "builtin_studies",
    "check_param",
    "estimate_study",
    "flatten_metrics",
    "format_summary",
    "load_study",
    "make_executor",
    "plan_study",
    "reduce_study",
    "resume_plan",
    "run_chunk",
    "run_study",
    "study_from_dict",
]
