"""Tuning the controller's gains and filter settings: a population search, one batch a generation.

:func:`tune` searches a :class:`~vfoadr.tune.space.SearchSpace` for the parameters that minimise
an :class:`~vfoadr.tune.objective.Objective` over the runs of a scenario (or of a study's Monte
Carlo draws applied to it). Every generation of candidates is one :func:`vfoadr.engine.run_batch`
call over candidates × runs, so the compiled loop runs the whole generation in parallel.

The optimizer is scipy's differential evolution (``vectorized=True``, hence
``updating='deferred'``: a generation is evaluated as one array), chosen by measurement
(``benchmarks/bench_tuner.py``), with a Latin-hypercube initial population drawn from the seed
whose first member is the scenario's own setting, no polishing and a fixed number of generations
(``tol = 0``), so the work is known before it starts and the same seed gives the same result.
``optimizer="cma"`` runs CMA-ES instead (needs ``pip install cma``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError, ScenarioError, VfoadrError
from .objective import Objective, Score
from .space import SearchSpace, make_space

__all__ = ["OPTIMIZERS", "Evaluator", "TuneResult", "prepare_runs", "tune"]

#: Optimizers :func:`tune` knows.
OPTIMIZERS = ("de", "cma")

PlainObjective = Callable[[dict[str, float]], float]


@dataclass
class TuneResult:
    """What :func:`tune` found.

    Attributes
    ----------
    scenario : Scenario
        The scenario tuned (its own settings are the "before").
    space : SearchSpace
        The searched parameters and their ranges.
    best_values : dict
        The best value of each searched parameter.
    best_params : ControllerParams or None
        The scenario's parameters with the best values (None with a plain objective).
    best : Score
        The best candidate's objective and parts.
    before : Score
        The scenario's own setting, evaluated on the same runs.
    before_values : dict
        The searched parameters' values in the scenario (a group: the mean of its entries).
    history : list of dict
        Per generation (0: the initial population): ``generation``, ``evaluations`` (so far),
        ``best`` (so far), ``median`` and ``min`` (of this generation).
    settings : dict
        Optimizer, seed, popsize, maxiter, the objective's description, runs per candidate.
    seconds : float
        Wall time of the search.
    batches : int
        ``run_batch`` calls made (one per generation; 0 with a plain objective).
    runs : list of BuiltScenario
        The built runs each candidate was evaluated on (from :func:`prepare_runs`; not in the
        ``repr``).
    """

    scenario: Any
    space: SearchSpace
    best_values: dict[str, float]
    best_params: Any
    best: Score
    before: Score
    before_values: dict[str, float]
    history: list[dict[str, float]]
    settings: dict[str, Any]
    seconds: float
    batches: int = 0
    runs: list[Any] = field(default_factory=list, repr=False)


def prepare_runs(
    scenario: Any,
    study: Any = None,
    draws: int | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> tuple[Any, list[Any]]:
    """The scenario and the built runs each candidate is evaluated on.

    Parameters
    ----------
    scenario : Scenario, str or Path
        A scenario object, a built-in name or a TOML file.
    study : StudySpec, str or Path, optional
        A study whose fixed overrides and draws (seeded by its master seed) are applied to
        ``scenario`` (its own ``base`` is not used).
    draws : int, optional
        Use only the first ``draws`` runs of the study (default all).
    overrides : mapping, optional
        Dotted keys set on a scenario given by name.

    Returns
    -------
    scenario : Scenario
        The scenario, loaded when given by name or file.
    runs : list of BuiltScenario
        The built runs: the scenario alone without a study, else one per study draw (the
        first ``draws`` of them).

    Raises
    ------
    ParameterError
        For ``draws`` without a study (other than 1), not an integer >= 1, or more than the
        study's runs.
    ScenarioError
        For an invalid scenario, study or drawn run.
    """
    from ..scenarios import Scenario, load_scenario

    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, overrides)
    if study is None:
        if draws not in (None, 1):
            raise ParameterError("draws", "draws needs a study (one run without one)")
        return sc, [sc.build()]
    from ..scenarios.loader import scenario_from_dict
    from ..studies import load_study, plan_study
    from ..studies.plan import json_dump
    from ..studies.spec import StudySpec

    spec = study if isinstance(study, StudySpec) else load_study(study)
    if draws is not None:
        if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
            raise ParameterError("draws", f"must be an integer >= 1, got {draws!r}")
        if draws > spec.study.runs:
            raise ParameterError(
                "draws", f"the study {spec.study.name} has {spec.study.runs} runs, got {draws}"
            )
    plan = plan_study(spec, json_dump(sc))
    runs = []
    for r in plan.runs[: draws or len(plan.runs)]:
        try:
            runs.append(
                scenario_from_dict(plan.base, r.overrides, source=f"draw {r.index}").build()
            )
        except VfoadrError as exc:
            raise ScenarioError(f"study {spec.study.name}: {exc}") from None
    return sc, runs


class Evaluator:
    """Scores generations of candidates: one :func:`~vfoadr.engine.run_batch` per call.

    Parameters
    ----------
    space : SearchSpace
        How a candidate's values by name are set on each run's controller parameters.
    runs : list of BuiltScenario
        The runs of each candidate.
    objective : Objective
        How a candidate's runs are scored.
    """

    def __init__(self, space: SearchSpace, runs: Sequence[Any], objective: Objective) -> None:
        self.space, self.runs, self.objective = space, list(runs), objective
        self.batches = 0
        self.evaluations = 0

    def scores(self, candidates: Sequence[Mapping[str, float]]) -> list[Score]:
        """The scores of several candidates (values by name), as one batch.

        Parameters
        ----------
        candidates : sequence of mapping
            Per candidate, parameter name -> value (see :meth:`SearchSpace.apply`); an empty
            mapping is the runs' own setting.

        Returns
        -------
        list of Score
            One per candidate, in order; a candidate the controller's parameter checks refuse
            gets :meth:`Objective.refused`.
        """
        from ..engine import run_batch

        cases: list[Any] = []
        where: list[tuple[int, int] | None] = []
        for vals in candidates:
            try:
                ps = [self.space.apply(b.params, vals) for b in self.runs]
            except ParameterError:
                where.append(None)  # refused by the controller's own checks
                continue
            where.append((len(cases), len(ps)))
            cases += [b.case(p) for b, p in zip(self.runs, ps, strict=True)]
        self.evaluations += len(candidates)
        br = None
        if cases:
            br = run_batch(cases, log=False)
            self.batches += 1
        out = []
        for w in where:
            if w is None or br is None:
                out.append(self.objective.refused(len(self.runs)))
                continue
            a, n = w
            out.append(self.objective.score(br.metrics[a : a + n], br.status[a : a + n]))
        return out


def _check_int(name: str, v: Any, low: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < low:
        raise ParameterError(name, f"must be an integer >= {low}, got {v!r}")
    return int(v)


def tune(
    scenario: Any,
    *,
    params: Sequence[str | tuple[Any, ...]] | str | None = None,
    objective: Objective | PlainObjective | None = None,
    study: Any = None,
    draws: int | None = None,
    seed: int = 0,
    popsize: int | None = None,
    maxiter: int | None = None,
    budget: int | None = None,
    optimizer: str = "de",
    progress: Callable[[dict[str, float]], None] | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> TuneResult:
    """Search the controller's gains and filter settings for the best objective.

    Parameters
    ----------
    scenario : Scenario, str or Path
        The scenario (object, built-in name or TOML file); its controller settings are the
        starting point and the "before".
    params : str or sequence, optional
        The search space (:func:`~vfoadr.tune.space.make_space`): names, optionally with
        ranges; default :func:`~vfoadr.tune.space.default_space`.
    objective : Objective or callable, optional
        What is minimised (default ``Objective()``). A plain function ``f(values) -> float`` of
        the searched values by name replaces the simulation (to test the optimizer).
    study : StudySpec, str or Path, optional
        Evaluate each candidate on the study's draws applied to ``scenario``.
    draws : int, optional
        Only the first ``draws`` runs of the study.
    seed : int
        Seed of the optimizer (the runs' noise seeds come from the scenario or the study).
    popsize : int, optional
        Candidates per generation (default max(8, 4 n) for n parameters; at least 5).
    maxiter : int, optional
        Generations after the initial population (default 30; at least 1).
    budget : int, optional
        Total candidate evaluations instead of ``maxiter`` (at least 2 ``popsize``; not both):
        maxiter = budget // popsize - 1.
    optimizer : str
        ``de`` (default) or ``cma``.
    progress : callable, optional
        Called with each generation's history entry.
    overrides : mapping, optional
        Dotted keys set on a scenario given by name.

    Returns
    -------
    TuneResult
        The best candidate, the scenario's own setting evaluated on the same runs, and the
        history of the search.

    Raises
    ------
    ParameterError, ScenarioError
        For a bad argument, parameter name or range, or scenario; all checked before the search.
    """
    if optimizer not in OPTIMIZERS:
        raise ParameterError(
            "optimizer", f"must be one of {', '.join(OPTIMIZERS)}, got {optimizer!r}"
        )
    seed = _check_int("seed", seed, 0)
    sc, runs = prepare_runs(scenario, study, draws, overrides)
    base = runs[0].params
    space = make_space(base, params)
    n = len(space.params)
    pop = _check_int("popsize", popsize, 5) if popsize is not None else max(8, 4 * n)
    if budget is not None:
        if maxiter is not None:
            raise ParameterError("budget", "give budget or maxiter, not both")
        budget = _check_int("budget", budget, 2 * pop)
        gens = budget // pop - 1
    else:
        gens = _check_int("maxiter", maxiter, 1) if maxiter is not None else 30
    plain = callable(objective) and not isinstance(objective, Objective)
    obj = Objective() if objective is None or plain else objective
    assert isinstance(obj, Objective)
    if optimizer == "cma":
        _require_cma()
    ev = Evaluator(space, runs, obj)
    history: list[dict[str, float]] = []
    best: dict[str, Any] = {"value": math.inf, "x": None, "score": None}
    before_vals = space.current(base)
    before_holder: dict[str, Score] = {}

    def generation(X: np.ndarray) -> np.ndarray:
        # X: (n, S), one column per candidate; one batch for all of them
        cands = [space.values(X[:, j]) for j in range(X.shape[1])]
        first = not history
        if plain:
            assert callable(objective)
            extra = [before_vals] if first else []
            vals = [float(objective(c)) for c in [*cands, *extra]]
            scores = [Score(v, math.nan, math.nan, 0, 0) for v in vals]
            ev.evaluations += len(cands)
        else:
            # the scenario's own setting (no change: {}) rides along with the initial population
            scores = ev.scores([*cands, {}] if first else cands)
        if first:
            before_holder["score"] = scores.pop()
        J = np.array([s.value for s in scores])
        J = np.where(np.isfinite(J), J, 2.0 * obj.stop_penalty * max(len(runs), 1))
        j = int(np.argmin(J))
        if J[j] < best["value"]:
            best.update(value=float(J[j]), x=X[:, j].copy(), score=scores[j])
        entry = {
            "generation": float(len(history)),
            "evaluations": float(ev.evaluations),
            "best": best["value"],
            "min": float(J.min()),
            "median": float(np.median(J)),
        }
        history.append(entry)
        if progress is not None:
            progress(entry)
        return J

    t0 = time.perf_counter()
    x0 = space.unit_of(base)
    if optimizer == "de":
        _run_de(generation, space, x0, pop, gens, seed)
    else:
        _run_cma(generation, space, x0, pop, gens, seed)
    seconds = time.perf_counter() - t0
    best_vals = space.values(best["x"])
    best_params = None if plain else space.apply(base, best_vals)
    settings = {
        "optimizer": optimizer,
        "seed": seed,
        "popsize": pop,
        "maxiter": gens,
        "evaluations": ev.evaluations,
        "runs_per_candidate": 0 if plain else len(runs),
        "objective": "a plain Python function" if plain else obj.describe(len(runs)),
        "study": None
        if study is None
        else getattr(getattr(study, "study", None), "name", str(study)),
    }
    if optimizer == "de":
        settings.update(
            strategy="best1bin",
            mutation=(0.5, 1.0),
            recombination=0.7,
            init="latin hypercube from the seed, member 0 = the scenario's setting",
            updating="deferred (vectorized: one batch per generation)",
            tol=0.0,
            polish=False,
        )
    return TuneResult(
        sc,
        space,
        best_vals,
        best_params,
        best["score"],
        before_holder["score"],
        before_vals,
        history,
        settings,
        seconds,
        ev.batches,
        runs,
    )


def _run_de(
    fn: Callable[[np.ndarray], np.ndarray],
    space: SearchSpace,
    x0: np.ndarray,
    pop: int,
    gens: int,
    seed: int,
) -> None:
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    bounds = np.array(space.bounds())
    rng = np.random.default_rng(seed)
    unit = qmc.LatinHypercube(d=len(bounds), rng=rng).random(pop)
    init = qmc.scale(unit, bounds[:, 0], bounds[:, 1])
    init[0] = x0
    differential_evolution(
        fn,
        [tuple(b) for b in bounds],
        maxiter=gens,
        init=init,
        rng=rng,
        vectorized=True,
        updating="deferred",
        polish=False,
        tol=0.0,
        atol=0.0,
    )


def _require_cma() -> Any:
    try:
        import cma
    except ImportError:
        raise ParameterError(
            "optimizer", "cma needs the cma package: install with pip install cma"
        ) from None
    return cma


def _run_cma(
    fn: Callable[[np.ndarray], np.ndarray],
    space: SearchSpace,
    x0: np.ndarray,
    pop: int,
    gens: int,
    seed: int,
) -> None:
    cma = _require_cma()
    bounds = np.array(space.bounds())
    lo, span = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
    # CMA-ES on the unit cube: one step size for every parameter; cma's seed 0 means "random"
    opts = {
        "bounds": [0.0, 1.0],
        "popsize": pop,
        "seed": seed + 1,
        "maxiter": gens + 1,
        "verbose": -9,
        "tolfun": 0.0,
        "tolx": 0.0,
    }
    es = cma.CMAEvolutionStrategy(list((x0 - lo) / span), 0.3, opts)
    for _ in range(gens + 1):
        U = np.array(es.ask())
        J = fn((lo + U * span).T)
        es.tell(list(U), list(J))
