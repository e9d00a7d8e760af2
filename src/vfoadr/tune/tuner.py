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
``optimizer="cma"`` runs CMA-ES instead (needs ``pip install cma``), and
``optimizer="halving"`` successive halving over the draws (:func:`halving_schedule`: many
candidates on a few draws, the best third on three times as many, ..., the last rung on all),
with ``rounds`` > 1 iterated: each later round races the last round's elites, which keep their
runs, against new candidates drawn around them in a box that halves every round.

With ``validate = N`` the tuning draws are drawn from the study re-seeded (the master seed plus
:data:`TUNE_SEED_OFFSET`, or ``tune_seed``) and the best candidate and the scenario's own setting
are then run on the first N draws of the study as shipped, which the search never saw.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError, ScenarioError, VfoadrError
from .objective import Objective, RunPart, Score
from .space import SearchSpace, make_space

__all__ = [
    "OPTIMIZERS",
    "TUNE_SEED_OFFSET",
    "Evaluator",
    "TuneResult",
    "halving_schedule",
    "ideal_scenario",
    "prepare_runs",
    "resolve_tune_seed",
    "tune",
]

#: Optimizers :func:`tune` knows.
OPTIMIZERS = ("de", "cma", "halving")

#: The tuning draws' master seed is the study's plus this, when none is given (SPEC §17.1).
TUNE_SEED_OFFSET = 1_000_000

#: Successive halving's defaults: candidates n₀ and the factor η.
HALVING_CANDIDATES, HALVING_ETA = 27, 3
#: Iterated halving: the standard deviation of a new candidate around an elite in the second
#: round, as a fraction of each parameter's range (halved every round after).
HALVING_SPREAD = 0.2
#: The most rounds of iterated halving (the spread is then below 1e-6 of a range).
MAX_ROUNDS = 20

PlainObjective = Callable[..., float]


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
        ``best`` (so far), ``median`` and ``min`` (of this generation); with halving per rung
        (numbered on across rounds) ``best`` of the rung, and ``candidates``, ``draws``,
        ``runs`` (so far) and ``round``.
    settings : dict
        Optimizer, seed, popsize, maxiter, the objective's description, runs per candidate.
    seconds : float
        Wall time of the search.
    batches : int
        ``run_batch`` calls made (one per generation; 0 with a plain objective).
    runs : list of BuiltScenario
        The built runs each candidate was evaluated on (from :func:`prepare_runs`; not in the
        ``repr``).
    schedule : list of dict
        Successive halving's rungs as run (``rung``, ``candidates``, ``draws``, ``new_draws``,
        ``runs``); empty for the other optimizers.
    validation : dict or None
        With ``validate``: ``draws``, ``before`` and ``best`` (:class:`Score` on the unseen
        draws) and ``ratio_e_p``, ``ratio_tau`` (the best's unseen p95 over its tuning p95).
    validation_runs : list of BuiltScenario
        The unseen draws (not in the ``repr``).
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
    schedule: list[dict[str, int]] = field(default_factory=list)
    validation: dict[str, Any] | None = None
    validation_runs: list[Any] = field(default_factory=list, repr=False)


def prepare_runs(
    scenario: Any,
    study: Any = None,
    draws: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    tune_seed: int | None = None,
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
    tune_seed : int, optional
        Draw the runs from the study re-seeded with this master seed instead of its own (then
        ``draws`` may exceed the study's runs).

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
        if tune_seed is not None:
            raise ParameterError("tune_seed", "tune_seed needs a study")
        return sc, [sc.build()]
    spec = _load_spec(study)
    if draws is not None:
        draws = _check_int("draws", draws, 1)
        if tune_seed is None and draws > spec.study.runs:
            raise ParameterError(
                "draws", f"the study {spec.study.name} has {spec.study.runs} runs, got {draws}"
            )
    if tune_seed is not None:
        tune_seed = _check_int("tune_seed", tune_seed, 0)
        header = spec.study.model_copy(update={"seed": tune_seed, "runs": draws or spec.study.runs})
        spec = spec.model_copy(update={"study": header})
    return sc, _study_runs(sc, spec, draws or spec.study.runs)


def _load_spec(study: Any) -> Any:
    from ..studies import load_study
    from ..studies.spec import StudySpec

    return study if isinstance(study, StudySpec) else load_study(study)


def _study_runs(sc: Any, spec: Any, n: int) -> list[Any]:
    from ..scenarios.loader import scenario_from_dict
    from ..studies import plan_study
    from ..studies.plan import json_dump

    plan = plan_study(spec, json_dump(sc))
    runs = []
    for r in plan.runs[:n]:
        try:
            runs.append(
                scenario_from_dict(plan.base, r.overrides, source=f"draw {r.index}").build()
            )
        except VfoadrError as exc:
            raise ScenarioError(f"study {spec.study.name}: {exc}") from None
    return runs


def ideal_scenario(scenario: Any) -> Any:
    """The scenario with ideal sensing: the noise-off variant of the objective (SPEC §17.1).

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.

    Returns
    -------
    Scenario
        The same scenario (its nominal vehicle: no study draw) without ``[sensors]``,
        ``[navigation]`` and ``[disturbances.noise]``: the controller reads the true state.

    Raises
    ------
    ScenarioError
        When the variant is not a valid scenario.
    """
    from ..scenarios.loader import scenario_from_dict
    from ..studies.plan import json_dump

    data = json_dump(scenario)
    data.pop("sensors", None)
    data.pop("navigation", None)
    if isinstance(data.get("disturbances"), dict):
        data["disturbances"].pop("noise", None)
    return scenario_from_dict(data, {}, source=f"{scenario.name} with ideal sensing")


class Evaluator:
    """Scores candidates on runs: one :func:`~vfoadr.engine.run_batch` per call.

    Parameters
    ----------
    space : SearchSpace
        How a candidate's values by name are set on each run's controller parameters.
    runs : list of BuiltScenario
        The runs of each candidate.
    objective : Objective
        How a candidate's runs are scored.
    ideal : BuiltScenario, optional
        The noise-off run (:func:`ideal_scenario`), run once per candidate by :meth:`scores`.

    Attributes
    ----------
    batches, evaluations, runs_made : int
        ``run_batch`` calls, candidates and simulated runs so far.
    """

    def __init__(
        self, space: SearchSpace, runs: Sequence[Any], objective: Objective, ideal: Any = None
    ) -> None:
        self.space, self.runs, self.objective, self.ideal = space, list(runs), objective, ideal
        self.batches = 0
        self.evaluations = 0
        self.runs_made = 0

    def parts(
        self, requests: Sequence[tuple[Mapping[str, float], Sequence[int], bool]]
    ) -> list[tuple[list[RunPart], RunPart | bool] | None]:
        """Window means of candidates on chosen runs, all as one batch.

        Parameters
        ----------
        requests : sequence of tuple
            Per candidate ``(values, indices, with_ideal)``: parameter name -> value (see
            :meth:`SearchSpace.apply`; an empty mapping is the runs' own setting), the indices
            of the runs in ``runs`` to simulate, and whether to run the noise-off run too.

        Returns
        -------
        list
            Per request ``(parts, off)``: one :data:`RunPart` per index, and the noise-off
            run's (False when not asked for); None for a candidate the controller's own
            parameter checks refuse.
        """
        from ..engine import run_batch

        cases: list[Any] = []
        where: list[tuple[int, int, bool] | None] = []
        for vals, idx, with_ideal in requests:
            builts = [self.runs[i] for i in idx]
            if with_ideal:
                builts.append(self.ideal)
            try:
                ps = [self.space.apply(b.params, vals) for b in builts]
            except ParameterError:
                where.append(None)  # refused by the controller's own checks
                continue
            where.append((len(cases), len(idx), with_ideal))
            cases += [b.case(p) for b, p in zip(builts, ps, strict=True)]
        br = None
        if cases:
            br = run_batch(cases, log=False)
            self.batches += 1
            self.runs_made += len(cases)
        out: list[tuple[list[RunPart], RunPart | bool] | None] = []
        obj = self.objective
        for w in where:
            if w is None or br is None:
                out.append(None)
                continue
            a, n, with_ideal = w
            got = [obj.part(br.metrics[k], br.status[k]) for k in range(a, a + n)]
            off: RunPart | bool = (
                obj.part(br.metrics[a + n], br.status[a + n]) if with_ideal else False
            )
            out.append((got, off))
        return out

    def scores(self, candidates: Sequence[Mapping[str, float]]) -> list[Score]:
        """The scores of several candidates (values by name) on every run, as one batch.

        Parameters
        ----------
        candidates : sequence of mapping
            Per candidate, parameter name -> value (see :meth:`SearchSpace.apply`); an empty
            mapping is the runs' own setting.

        Returns
        -------
        list of Score
            One per candidate, in order; a candidate the controller's parameter checks refuse
            gets :meth:`Objective.refused`. With an ideal run its noise-off term is included.
        """
        every = range(len(self.runs))
        with_ideal = self.ideal is not None
        got = self.parts([(c, every, with_ideal) for c in candidates])
        self.evaluations += len(candidates)
        return [
            self.objective.refused(len(self.runs)) if g is None else self.objective.from_parts(*g)
            for g in got
        ]


def _check_int(name: str, v: Any, low: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < low:
        raise ParameterError(name, f"must be an integer >= {low}, got {v!r}")
    return int(v)


def resolve_tune_seed(spec: Any, validate: int | None, tune_seed: int | None) -> int | None:
    """The master seed of the tuning draws, with ``validate`` checked.

    Parameters
    ----------
    spec : StudySpec or None
        The study (None: no study).
    validate : int or None
        Unseen draws to validate on (the first of the study as shipped), or None.
    tune_seed : int or None
        The seed asked for, or None.

    Returns
    -------
    int or None
        ``tune_seed``; with ``validate`` and none asked for, the study's master seed plus
        :data:`TUNE_SEED_OFFSET`; None (the study's own draws) without either.

    Raises
    ------
    ParameterError
        For ``validate`` not an integer from 1 to the study's runs or without a study, or a
        ``tune_seed`` equal to the study's own seed with ``validate``.
    """
    if validate is None:
        return tune_seed
    validate = _check_int("validate", validate, 1)
    if spec is None:
        raise ParameterError("validate", "needs a study (its own draws are the unseen ones)")
    if validate > spec.study.runs:
        raise ParameterError(
            "validate", f"the study {spec.study.name} has {spec.study.runs} runs, got {validate}"
        )
    if tune_seed is None:
        return int(spec.study.seed) + TUNE_SEED_OFFSET
    if tune_seed == spec.study.seed:
        raise ParameterError(
            "tune_seed",
            f"must differ from the study's seed {spec.study.seed} (its draws are the "
            "validation draws)",
        )
    return tune_seed


def halving_schedule(
    candidates: int = HALVING_CANDIDATES,
    eta: int = HALVING_ETA,
    draws: int = 1,
    min_draws: int | None = None,
) -> list[dict[str, int]]:
    """Successive halving's rungs, known before the search starts (SPEC §17.1).

    Rung r evaluates ``n[r]`` candidates on the first ``D[r]`` tuning draws:
    ``n[0] = candidates``, ``n[r+1] = max(1, n[r] // eta)``, ``D[r+1] = min(eta * D[r], D)``
    until ``D[r] = D = draws``. The default ``D[0]`` is ``ceil(D / eta**k)`` with
    ``k = floor(log_eta(n[0]))``, so that the rung of one candidate uses all draws. A survivor
    was run on the first ``D[r-1]`` draws already, so rung r runs ``n[r] * (D[r] - D[r-1])``.

    Parameters
    ----------
    candidates : int
        n₀, the candidates of the first rung (at least 2).
    eta : int
        η, the factor (at least 2): the best 1/η survive a rung, on η times the draws.
    draws : int
        D, the tuning draws of the last rung (at least 1).
    min_draws : int, optional
        D₀, the draws of the first rung (1 to D; default above).

    Returns
    -------
    list of dict
        Per rung: ``rung``, ``candidates`` (``n[r]``), ``draws`` (``D[r]``), ``new_draws``
        (``D[r] - D[r-1]``) and ``runs`` (``n[r]`` times ``new_draws``).

    Raises
    ------
    ParameterError
        For an argument out of its range.
    """
    n0 = _check_int("candidates", candidates, 2)
    eta = _check_int("eta", eta, 2)
    total = _check_int("draws", draws, 1)
    if min_draws is None:
        k = 0
        while eta ** (k + 1) <= n0:
            k += 1
        d0 = max(1, -(-total // eta**k))
    else:
        d0 = _check_int("min_draws", min_draws, 1)
        if d0 > total:
            raise ParameterError(
                "min_draws",
                f"must be <= the tuning draws ({total}: the last rung uses them all), got {d0}",
            )
    rungs: list[dict[str, int]] = []
    n, d, prev = n0, d0, 0
    while True:
        rungs.append(
            {
                "rung": len(rungs),
                "candidates": n,
                "draws": d,
                "new_draws": d - prev,
                "runs": n * (d - prev),
            }
        )
        if d >= total:
            return rungs
        n, prev, d = max(1, n // eta), d, min(d * eta, total)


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
    candidates: int | None = None,
    eta: int | None = None,
    min_draws: int | None = None,
    validate: int | None = None,
    tune_seed: int | None = None,
    rounds: int | None = None,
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
        What is minimised (default ``Objective()``). A plain function replaces the simulation
        (to test the optimizers): ``f(values) -> float`` of the searched values by name, or
        with ``optimizer="halving"`` ``f(values, draw) -> float``, one run's cost on tuning
        draw ``draw`` (J: the objective's statistic over the draws).
    study : StudySpec, str or Path, optional
        Evaluate each candidate on the study's draws applied to ``scenario``.
    draws : int, optional
        Only the first ``draws`` runs of the study (with ``tune_seed`` or ``validate``, of the
        re-seeded study: any number; with a plain halving objective and no study, the draws).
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
        ``de`` (default), ``cma`` or ``halving`` (``popsize``, ``maxiter`` and ``budget`` are
        refused with it: :func:`halving_schedule` fixes its work).
    progress : callable, optional
        Called with each generation's (rung's) history entry.
    overrides : mapping, optional
        Dotted keys set on a scenario given by name.
    candidates : int, optional
        Halving's n₀ (default 27).
    eta : int, optional
        Halving's η (default 3).
    min_draws : int, optional
        Halving's D₀ (default in :func:`halving_schedule`).
    validate : int, optional
        After the search run the best candidate and the scenario's own setting on the first
        ``validate`` draws of the study as shipped; the tuning draws then come from the study
        re-seeded (``tune_seed``, default its master seed + :data:`TUNE_SEED_OFFSET`).
    tune_seed : int, optional
        The master seed of the tuning draws (default: the study's own, or with ``validate``
        the study's + :data:`TUNE_SEED_OFFSET`); with ``validate`` it must differ from the
        study's.
    rounds : int, optional
        Halving's rounds (default 1): each round after the first races the best of the last
        round (keeping their runs) and new candidates drawn around them, in a box that halves
        every round (SPEC §17.1).

    Returns
    -------
    TuneResult
        The best candidate, the scenario's own setting evaluated on the same runs, the history
        of the search and, with ``validate``, both on the unseen draws.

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
    halving = optimizer == "halving"
    mine = {"popsize": popsize, "maxiter": maxiter, "budget": budget}
    theirs = {"candidates": candidates, "eta": eta, "min_draws": min_draws, "rounds": rounds}
    for name, v in (mine if halving else theirs).items():
        if v is not None:
            why = (
                "not used by optimizer halving (its work is set by candidates, eta, min_draws, "
                "rounds and draws)"
                if halving
                else "only for optimizer halving"
            )
            raise ParameterError(name, why)
    plain = callable(objective) and not isinstance(objective, Objective)
    obj = Objective() if objective is None or plain else objective
    assert isinstance(obj, Objective)
    plain_fn = None if isinstance(objective, Objective) else objective
    spec = None if study is None else _load_spec(study)
    if validate is not None:
        if plain:
            raise ParameterError("validate", "needs a simulated objective, not a plain function")
        tune_seed = resolve_tune_seed(spec, validate, tune_seed)
    if plain and halving and spec is None:
        sc, runs = prepare_runs(scenario, None, None, overrides)
        n_draws = _check_int("draws", draws, 1) if draws is not None else 1
    else:
        sc, runs = prepare_runs(scenario, spec, draws, overrides, tune_seed)
        n_draws = len(runs)
    base = runs[0].params
    if not plain:
        # the speed floor, by default a fraction of the controller's desired speed
        obj = obj.with_speed_of(getattr(base, "u_d", 0.0))
    space = make_space(base, params)
    ideal = None
    if not plain and (obj.noise_off_weight > 0 or validate):
        ideal = ideal_scenario(sc).build()
    val_runs = _study_runs(sc, spec, validate) if validate else []
    schedule: list[dict[str, int]] = []
    if halving:
        n_rounds = _check_int("rounds", rounds, 1) if rounds is not None else 1
        if n_rounds > MAX_ROUNDS:
            raise ParameterError("rounds", f"must be <= {MAX_ROUNDS}, got {n_rounds}")
        schedule = halving_schedule(
            HALVING_CANDIDATES if candidates is None else candidates,
            HALVING_ETA if eta is None else eta,
            n_draws,
            min_draws,
        )
    elif optimizer == "cma":
        _require_cma()
    n = len(space.params)
    if not halving:
        pop = _check_int("popsize", popsize, 5) if popsize is not None else max(8, 4 * n)
        if budget is not None:
            if maxiter is not None:
                raise ParameterError("budget", "give budget or maxiter, not both")
            budget = _check_int("budget", budget, 2 * pop)
            gens = budget // pop - 1
        else:
            gens = _check_int("maxiter", maxiter, 1) if maxiter is not None else 30
    ev = Evaluator(space, runs, obj, ideal if obj.noise_off_weight > 0 else None)
    before_vals = space.current(base)
    x0 = space.unit_of(base)
    t0 = time.perf_counter()
    if halving:
        found = _run_halving(
            ev,
            space,
            x0,
            schedule,
            seed,
            plain_fn,
            before_vals,
            progress,
            n_rounds,
            HALVING_ETA if eta is None else eta,
        )
        best_vals, best_score, before_score, history, own = found
    else:
        best_vals, best_score, before_score, history = _run_population(
            ev,
            space,
            x0,
            optimizer,
            pop,
            gens,
            seed,
            plain_fn,
            before_vals,
            progress,
        )
        own = False
    seconds = time.perf_counter() - t0
    best_params = None if plain else (base if own else space.apply(base, best_vals))
    settings: dict[str, Any] = {"optimizer": optimizer, "seed": seed}
    if halving:
        settings.update(
            candidates=schedule[0]["candidates"],
            eta=HALVING_ETA if eta is None else eta,
            min_draws=schedule[0]["draws"],
            rounds=n_rounds,
            init="latin hypercube from the seed, member 0 = the scenario's setting",
            # at most: a later round's elites keep the runs they have
            runs_planned=n_rounds * sum(r["runs"] for r in schedule),
        )
    else:
        settings.update(popsize=pop, maxiter=gens)
    settings.update(
        evaluations=ev.evaluations,
        runs_per_candidate=n_draws if plain and halving else (0 if plain else len(runs)),
        runs_made=ev.runs_made,
        objective="a plain Python function" if plain else obj.describe(len(runs)),
        noise_off_weight=0.0 if plain else obj.noise_off_weight,
        study=None if spec is None else spec.study.name,
        tune_seed=tune_seed if spec is not None else None,
    )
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
    validation = None
    if validate:
        validation = _validate(
            space, val_runs, obj, ideal, best_vals if not own else {}, best_score
        )
        settings["validation_draws"] = (
            f"the first {validate} of {spec.study.name} as shipped (seed {spec.study.seed})"  # type: ignore[union-attr]
        )
    return TuneResult(
        sc,
        space,
        best_vals,
        best_params,
        best_score,
        before_score,
        before_vals,
        history,
        settings,
        seconds,
        ev.batches,
        runs,
        schedule,
        validation,
        val_runs,
    )


def _validate(
    space: SearchSpace,
    runs: list[Any],
    obj: Objective,
    ideal: Any,
    best_vals: Mapping[str, float],
    best: Score,
) -> dict[str, Any]:
    # the scenario's own setting and the best on the unseen draws (and ideal sensing): one batch
    vev = Evaluator(space, runs, obj, ideal)
    every = range(len(runs))
    got = vev.parts([({}, every, True), (best_vals, every, True)])
    before_s, best_s = (obj.refused(len(runs)) if g is None else obj.from_parts(*g) for g in got)

    def ratio(a: float, b: float) -> float:
        return a / b if math.isfinite(a) and math.isfinite(b) and b > 0 else math.nan

    return {
        "draws": len(runs),
        "runs_made": vev.runs_made,
        "before": before_s,
        "best": best_s,
        "ratio_e_p": ratio(best_s.e_p95, best.e_p95),
        "ratio_tau": ratio(best_s.tau_p95, best.tau_p95),
    }


def _run_population(
    ev: Evaluator,
    space: SearchSpace,
    x0: np.ndarray,
    optimizer: str,
    pop: int,
    gens: int,
    seed: int,
    plain_fn: PlainObjective | None,
    before_vals: dict[str, float],
    progress: Callable[[dict[str, float]], None] | None,
) -> tuple[dict[str, float], Score, Score, list[dict[str, float]]]:
    obj = ev.objective
    history: list[dict[str, float]] = []
    best: dict[str, Any] = {"value": math.inf, "x": None, "score": None}
    before_holder: dict[str, Score] = {}

    def generation(X: np.ndarray) -> np.ndarray:
        # X: (n, S), one column per candidate; one batch for all of them
        cands = [space.values(X[:, j]) for j in range(X.shape[1])]
        first = not history
        if plain_fn is not None:
            extra = [before_vals] if first else []
            vals = [float(plain_fn(c)) for c in [*cands, *extra]]
            scores = [Score(v, math.nan, math.nan, 0, 0) for v in vals]
            ev.evaluations += len(cands)
        else:
            # the scenario's own setting (no change: {}) rides along with the initial population
            scores = ev.scores([*cands, {}] if first else cands)
        if first:
            before_holder["score"] = scores.pop()
        J = np.array([s.value for s in scores])
        J = np.where(np.isfinite(J), J, 2.0 * obj.stop_penalty * max(len(ev.runs), 1))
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

    if optimizer == "de":
        _run_de(generation, space, x0, pop, gens, seed)
    else:
        _run_cma(generation, space, x0, pop, gens, seed)
    return space.values(best["x"]), best["score"], before_holder["score"], history


def _run_halving(
    ev: Evaluator,
    space: SearchSpace,
    x0: np.ndarray,
    schedule: list[dict[str, int]],
    seed: int,
    plain_fn: PlainObjective | None,
    before_vals: dict[str, float],
    progress: Callable[[dict[str, float]], None] | None,
    rounds: int = 1,
    eta: int = HALVING_ETA,
    spread: float = HALVING_SPREAD,
) -> tuple[dict[str, float], Score, Score, list[dict[str, float]], bool]:
    from scipy.stats import qmc

    obj = ev.objective
    n0 = schedule[0]["candidates"]
    bounds = np.array(space.bounds())
    lo, span = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
    rng = np.random.default_rng(seed)
    unit = qmc.LatinHypercube(d=len(bounds), rng=rng).random(n0)
    X = qmc.scale(unit, bounds[:, 0], bounds[:, 1])
    X[0] = x0
    # every candidate of every round, by index; member 0 is the scenario's own setting,
    # unchanged ({}), and the "before"
    xs: list[np.ndarray] = [X[i] for i in range(n0)]
    vals: list[dict[str, float]] = [{}] + [space.values(X[i]) for i in range(1, n0)]
    parts: list[list[RunPart]] = [[] for _ in range(n0)]
    off: list[RunPart | bool] = [False] * n0
    refused = [False] * n0

    def score(i: int, d: int) -> Score:
        if refused[i]:
            return obj.refused(d)
        return obj.from_parts(parts[i][:d], off[i])

    def add(x: np.ndarray) -> int:
        xs.append(x)
        vals.append(space.values(x))
        parts.append([])
        off.append(False)
        refused.append(False)
        return len(xs) - 1

    history: list[dict[str, float]] = []
    total = schedule[-1]["draws"]
    winners: list[int] = []
    members = list(range(n0))
    for rnd in range(rounds):
        alive = members
        elites: list[int] = []
        for r, rung in enumerate(schedule):
            d = rung["draws"]
            # the survivors on the new draws (common random numbers: the same draws for all,
            # and a candidate of an earlier round keeps its runs), and the before on them too
            # once it is out, so that it ends on every tuning draw
            todo = [i for i in (alive if 0 in alive else [*alive, 0]) if not refused[i]]
            no_off = [ev.ideal is not None and off[i] is False for i in range(len(xs))]
            todo = [i for i in todo if len(parts[i]) < d or no_off[i]]
            reqs = [(vals[i], range(len(parts[i]), d), no_off[i]) for i in todo]
            if plain_fn is not None:
                for i, (_, idx, _) in zip(todo, reqs, strict=True):
                    v = before_vals if i == 0 else vals[i]
                    parts[i] += [(float(plain_fn(v, k)), 0.0, math.nan) for k in idx]
                    ev.runs_made += len(idx)
            else:
                for i, g, req in zip(todo, ev.parts(reqs), reqs, strict=True):
                    if g is None:
                        refused[i] = True
                        continue
                    parts[i] += g[0]
                    if req[2]:
                        off[i] = g[1]
            ev.evaluations += len(alive)
            scores = [score(i, d) for i in alive]
            J = np.array([s.value for s in scores])
            order = np.argsort(J, kind="stable")  # ties: the earlier member
            keep = schedule[r + 1]["candidates"] if r + 1 < len(schedule) else 1
            entry = {
                "generation": float(len(history)),
                "round": float(rnd),
                "evaluations": float(ev.evaluations),
                "best": float(J.min()),
                "min": float(J.min()),
                "median": float(np.median(J)),
                "candidates": float(len(alive)),
                "draws": float(d),
                "runs": float(ev.runs_made),
            }
            history.append(entry)
            if progress is not None:
                progress(entry)
            ranked = [alive[int(k)] for k in order]
            if len(ranked) > 1 or not elites:
                elites = ranked  # the last rung with a choice: the next round's elites
            alive = ranked[:keep]
        winners.append(alive[0])
        if rnd + 1 == rounds:
            break
        # the next round: the elites (the round's winner first, then the others of the last
        # rung with a choice, as ranked there, at most n₀ // η) keep their runs; the rest are
        # new, each drawn around an elite chosen with weight m - rank (irace's), normal with a
        # standard deviation of spread / 2^rnd of each parameter's range, clipped to the range
        elites = [alive[0]] + [i for i in elites if i != alive[0]]
        elites = elites[: max(1, n0 // eta)]  # a one-rung schedule ranks all n₀
        m = len(elites)
        w = np.arange(m, 0, -1, dtype=float)
        sd = spread / 2.0**rnd * span
        new = []
        for _ in range(n0 - m):
            e = elites[int(rng.choice(m, p=w / w.sum()))]
            new.append(add(np.clip(xs[e] + sd * rng.standard_normal(len(lo)), lo, lo + span)))
        members = elites + new
    # the best of the rounds' winners, every one scored on all draws (ties: the earlier round)
    Jw = [score(i, total).value for i in winners]
    win = winners[int(np.argmin(Jw))]
    best_vals = before_vals if win == 0 else vals[win]
    return best_vals, score(win, total), score(0, total), history, win == 0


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
