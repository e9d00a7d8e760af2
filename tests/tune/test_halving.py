"""Successive halving over draws, validation on unseen draws and the noise-off term.

The optimizer is checked on plain objectives of (candidate, draw) against a brute-force
evaluation and by counting the runs it asks for; the seeds of the tuning and validation draws are
compared run by run; the noise-off term is recomputed here from independent runs.
"""

import math
from collections import Counter

import numpy as np
import pytest

import vfoadr.engine
from vfoadr.engine import run_batch
from vfoadr.errors import ParameterError
from vfoadr.scenarios import load_scenario
from vfoadr.scenarios.loader import scenario_from_dict
from vfoadr.studies import load_study
from vfoadr.studies.plan import json_dump
from vfoadr.tune import Objective, tune
from vfoadr.tune.tuner import (
    TUNE_SEED_OFFSET,
    halving_schedule,
    ideal_scenario,
    prepare_runs,
    resolve_tune_seed,
)

# member 0, the scenario's own setting in paper-helix: k_p = 2, T_eps = 0
BEFORE = {"k_p": 2.0, "T_eps": 0.0}
Z = np.random.default_rng(5).uniform(0.0, 1.0, 200)  # one fixed factor per draw


def _bowl(v):
    return (math.log10(v["k_p"]) - math.log10(0.7)) ** 2 + (v["T_eps"] - 0.4) ** 2 + 0.01


def _key(v):
    return (round(v["k_p"], 12), round(v["T_eps"], 12))


def _recording(cost):
    calls = []

    def f(v, d):
        calls.append((_key(v), d))
        return cost(v, d)

    return f, calls


def test_the_schedule_is_the_documented_one():
    # n₀ = 27, η = 3, D = 100: k = 3, D₀ = ceil(100 / 27) = 4; then 12, 36 and all 100
    s = halving_schedule(27, 3, 100)
    assert [(r["candidates"], r["draws"], r["new_draws"], r["runs"]) for r in s] == [
        (27, 4, 4, 108),
        (9, 12, 8, 72),
        (3, 36, 24, 72),
        (1, 100, 64, 64),
    ]
    # an explicit D₀; n_r stays at least 1 while the draws grow to D
    s = halving_schedule(10, 2, 20, min_draws=3)
    assert [(r["candidates"], r["draws"]) for r in s] == [(10, 3), (5, 6), (2, 12), (1, 20)]
    # the shipped study's 200 draws: 27 → 1 candidate, 8 → 200 draws
    s = halving_schedule(draws=200)
    assert [r["draws"] for r in s] == [8, 24, 72, 200] and s[-1]["candidates"] == 1


@pytest.mark.parametrize(
    ("kw", "needle"),
    [
        ({"eta": 1}, "eta"),
        ({"candidates": 0}, "candidates"),
        ({"candidates": 1}, "candidates"),
        ({"draws": 5, "min_draws": 6}, "min_draws"),
        ({"draws": 0}, "draws"),
    ],
)
def test_bad_schedules_are_refused(kw, needle):
    with pytest.raises(ParameterError, match=needle):
        halving_schedule(**{"candidates": 9, "eta": 3, "draws": 10, **kw})


def test_halving_finds_the_brute_force_winner():
    # a cost whose ranking is the same on every prefix of the draws (a common factor per
    # draw), so the best of all candidates on all draws must survive every rung
    f, calls = _recording(lambda v, d: _bowl(v) * (1.0 + Z[d]))
    r = tune("paper-helix", params="k_p,T_eps", objective=f, optimizer="halving", draws=90, seed=4)
    cands = sorted({k for k, d in calls if d == 0})
    assert len(cands) == 27 and _key(BEFORE) in cands  # member 0: the scenario's setting
    # brute force: every candidate on all 90 draws, J the 95th percentile
    brute = {
        c: float(
            np.percentile([_bowl({"k_p": c[0], "T_eps": c[1]}) * (1 + Z[d]) for d in range(90)], 95)
        )
        for c in cands
    }
    winner = min(brute, key=brute.get)
    assert _key(r.best_values) == winner
    assert r.best.value == pytest.approx(brute[winner], rel=1e-12)
    assert r.before.value == pytest.approx(brute[_key(BEFORE)], rel=1e-12)
    assert r.best.runs == r.before.runs == 90


@pytest.mark.parametrize("before_wins", [True, False])
def test_each_run_is_made_once_and_survivors_reuse_their_runs(before_wins):
    # the before either is the best (so it survives every rung) or the worst (out after rung 0)
    def cost(v, d):
        at_before = _key(v) == _key(BEFORE)
        return (0.0 if before_wins else 100.0) + Z[d] if at_before else 1.0 + _bowl(v) + Z[d]

    f, calls = _recording(cost)
    r = tune(
        "paper-helix",
        params="k_p,T_eps",
        objective=f,
        optimizer="halving",
        draws=50,
        candidates=9,
        eta=3,
        seed=1,
    )
    sched = halving_schedule(9, 3, 50)
    assert [(x["candidates"], x["draws"]) for x in sched] == [(9, 6), (3, 18), (1, 50)]
    n = Counter(calls)
    assert max(n.values()) == 1  # no (candidate, draw) is run twice
    planned = sum(x["runs"] for x in sched)
    tail = 0 if before_wins else 50 - 6  # the before finishes every draw once it is out
    assert len(calls) == planned + tail == r.settings["runs_made"]
    # every candidate ran a prefix of the draws: 0 .. D_r - 1 for the last rung it reached
    by = {}
    for k, d in calls:
        by.setdefault(k, []).append(d)
    lengths = sorted(len(ds) for ds in by.values())
    for ds in by.values():
        assert sorted(ds) == list(range(len(ds)))
    if before_wins:
        assert lengths == [6] * 6 + [18] * 2 + [50]
        assert r.best_values == BEFORE
    else:
        assert lengths == [6] * 5 + [18] * 2 + [50] * 2  # the winner and the before
        assert r.best.value < r.before.value
    assert [int(h["candidates"]) for h in r.history] == [9, 3, 1]


def test_halving_refuses_the_population_options():
    for kw in ({"budget": 100}, {"popsize": 8}, {"maxiter": 3}):
        with pytest.raises(ParameterError, match="not used by optimizer halving"):
            tune("paper-helix", params="k_p", objective=lambda v, d: 0.0, optimizer="halving", **kw)
    with pytest.raises(ParameterError, match="only for optimizer halving"):
        tune("paper-helix", params="k_p", objective=lambda v: 0.0, candidates=9)


def _seeds_and_draws(built):
    sc = built.scenario
    values = {
        "sensors.seed": sc.sensors.seed,
        "mass": sc.vehicle.mass_scale,
        "inertia": sc.vehicle.inertia_scale,
        "added_mass": sc.vehicle.added_mass_scale,
        "damping": sc.vehicle.damping_scale,
        "direction": sc.disturbances.current.direction,
    }
    if sc.disturbances.noise is not None:
        values["noise.seed"] = sc.disturbances.noise.seed
    return values


def test_tuning_and_validation_draws_are_disjoint_by_their_seeds():
    spec = load_study("paper-robustness-mocap")
    sc = load_scenario("paper-helix")
    seed = resolve_tune_seed(spec, 200, None)
    assert seed == spec.study.seed + TUNE_SEED_OFFSET
    _, tuning = prepare_runs(sc, spec, 150, tune_seed=seed)
    _, shipped = prepare_runs(sc, spec)  # the study as shipped: the validation draws
    assert len(tuning) == 150 and len(shipped) == 200
    t = [_seeds_and_draws(b) for b in tuning]
    v = [_seeds_and_draws(b) for b in shipped]
    for key in t[0]:
        seen = {x[key] for x in t}
        assert len(seen) == 150  # every tuning draw its own
        assert seen.isdisjoint({x[key] for x in v}), key
    # a re-seeded study may have more draws than the shipped one
    _, many = prepare_runs(sc, spec, 300, tune_seed=seed)
    assert len(many) == 300
    with pytest.raises(ParameterError, match="must differ"):
        resolve_tune_seed(spec, 10, spec.study.seed)
    with pytest.raises(ParameterError, match="has 200 runs"):
        resolve_tune_seed(spec, 201, None)


# a tiny real tuning: paper-helix with the mocap suite, 2 s, two draws of the robustness study
SHORT = {"simulation.t_final": 2.0, "sensors.suite": "mocap"}
MU, LAMBDA = 3.0, 0.01


@pytest.fixture(scope="module")
def real():
    calls = []
    real_batch = vfoadr.engine.run_batch

    def counting(cases, *a, **k):
        calls.append(len(cases))
        return real_batch(cases, *a, **k)

    mp = pytest.MonkeyPatch()
    mp.setattr(vfoadr.engine, "run_batch", counting)
    try:
        r = tune(
            "paper-helix",
            overrides=SHORT,
            study="paper-robustness-mocap",
            optimizer="halving",
            params="k_p",
            candidates=3,
            eta=3,
            draws=3,
            min_draws=1,
            validate=2,
            objective=Objective(effort_weight=LAMBDA, noise_off_weight=MU, min_speed=0.0),
            seed=2,
        )
    finally:
        mp.undo()
    return r, calls


def test_real_halving_runs_one_batch_a_rung_and_validates_on_the_shipped_draws(real):
    r, calls = real
    assert [(x["candidates"], x["draws"]) for x in r.schedule] == [(3, 1), (1, 3)]
    # rung 0: 3 candidates × 1 draw + 3 noise-off runs; rung 1: the survivor's 2 new draws and
    # the before's 2 when it is out; then the validation: 2 settings × (2 draws + noise off)
    tail = 0 if r.best_values == r.before_values else 2
    assert calls == [3 + 3, 2 + tail, 2 * 3]
    assert r.batches == 2
    shipped = prepare_runs(
        load_scenario("paper-helix", SHORT), load_study("paper-robustness-mocap"), 2
    )[1]
    assert [_seeds_and_draws(b) for b in r.validation_runs] == [
        _seeds_and_draws(b) for b in shipped
    ]
    t = [_seeds_and_draws(b) for b in r.runs]
    for key in t[0]:
        assert {x[key] for x in t}.isdisjoint({_seeds_and_draws(b)[key] for b in shipped})
    v = r.validation
    assert v["ratio_e_p"] == pytest.approx(v["best"].e_p95 / r.best.e_p95, rel=1e-12)
    assert v["ratio_tau"] == pytest.approx(v["best"].tau_p95 / r.best.tau_p95, rel=1e-12)


def test_noise_off_term_is_mu_times_the_ideal_runs_figures(real):
    r, _ = real
    sc = load_scenario("paper-helix", SHORT)
    # the ideal variant, built here from the tables: no sensors, no filter, no η noise
    data = json_dump(sc)
    data.pop("sensors")
    data.pop("navigation", None)
    data["disturbances"]["noise"] = None
    mine = scenario_from_dict(data, {}).build()
    built = ideal_scenario(sc).build()
    assert built.sensors is None and built.navigation is None and built.measurement is None
    for label, score, params in (
        ("before", r.before, mine.params),
        ("best", r.best, r.best_params),
    ):
        br = run_batch([mine.case(params)], log=False)
        w = list(br.metrics[0]["window_means"].values())[-1]
        assert br.status[0] == "completed"
        assert (score.e_off, score.tau_off) == pytest.approx((w["e_p"], w["tau"]), rel=1e-12)
        # J without the term, from the candidate's own tuning runs, recomputed here
        tb = run_batch([b.case(b.params.with_(k_p=params.k_p)) for b in r.runs], log=False)
        done = [
            list(m["window_means"].values())[-1]
            for m, st in zip(tb.metrics, tb.status, strict=True)
            if st == "completed"
        ]
        assert done  # at least one completed run (a draw may stop: 10 per stop)
        e, u = [x["e_p"] for x in done], [x["tau"] for x in done]
        stops = len(r.runs) - len(done)
        plain = float(np.percentile(e, 95) + LAMBDA * np.percentile(u, 95) + 10.0 * stops)
        assert score.value == pytest.approx(
            plain + MU * (w["e_p"] + LAMBDA * w["tau"]), rel=1e-9
        ), label


def test_differential_evolution_validates_on_the_shipped_draws_too():
    r = tune(
        "paper-helix",
        overrides=SHORT,
        study="paper-robustness-mocap",
        params="k_p",
        draws=2,
        validate=2,
        popsize=5,
        maxiter=1,
        seed=0,
    )
    assert r.settings["tune_seed"] == 2024 + TUNE_SEED_OFFSET and not r.schedule
    v = r.validation
    assert v["draws"] == 2 and v["best"].runs == v["before"].runs == 2
    assert v["runs_made"] == 2 * (2 + 1)  # both settings on the 2 draws and ideal sensing
    assert math.isfinite(v["before"].e_off)  # the noise-off figures come from the validation
    t = [_seeds_and_draws(b) for b in r.runs]
    u = [_seeds_and_draws(b) for b in r.validation_runs]
    for key in t[0]:
        assert {x[key] for x in t}.isdisjoint({x[key] for x in u}), key


def test_the_speed_floor_adds_the_shortfall_of_each_slow_run():
    obj = Objective(effort_weight=0.01, stop_penalty=10.0, min_speed=0.1)
    # three runs: at speed, at half of it, stopped; J = mean… p95 of e and u + ρ (stops + slow)
    parts = [(0.01, 1.0, 0.12), (0.02, 2.0, 0.05), None]
    s = obj.from_parts(parts)
    e, u = np.array([0.01, 0.02]), np.array([1.0, 2.0])
    want = np.percentile(e, 95) + 0.01 * np.percentile(u, 95) + 10.0 * (1 + 0.5)
    assert s.value == pytest.approx(want, rel=1e-12)
    assert s.slow == pytest.approx(0.5) and s.v_median == pytest.approx(0.085)
    # a speed that is not finite is no progress; without a floor there is no term
    assert obj.from_parts([(0.01, 1.0, math.nan)]).slow == 1.0
    assert Objective(min_speed=0.0).from_parts(parts).slow == 0.0
    # the noise-off run is held to the same floor
    ob = Objective(noise_off_weight=2.0, min_speed=0.1)
    off = ob.from_parts([(0.01, 1.0, 0.2)], (0.0, 0.0, 0.0))
    assert off.value == pytest.approx(0.01 + 0.01 * 1.0 + 10.0 * 1.0, rel=1e-12)


def test_tune_sets_the_speed_floor_from_the_controllers_desired_speed(monkeypatch):
    seen = []
    real_from_parts = Objective.from_parts

    def spy(self, parts, off=False):
        seen.append(self.min_speed)
        return real_from_parts(self, parts, off)

    monkeypatch.setattr(Objective, "from_parts", spy)
    tune("paper-helix", overrides=SHORT, params="k_p", popsize=5, maxiter=1)
    assert seen and all(v == pytest.approx(0.9 * 0.1) for v in seen)  # u_d = 0.1 m/s (Table 1)
    with pytest.raises(ParameterError, match="min_speed"):
        Objective(min_speed=-1.0)
    with pytest.raises(ParameterError, match="min_speed"):
        Objective(min_speed=math.inf)


def _rounds_run(rounds, seed=4, cost=None):
    f, calls = _recording(cost or (lambda v, d: _bowl(v) * (1.0 + Z[d])))
    marks = []  # (round, calls so far) after each rung
    r = tune(
        "paper-helix",
        params="k_p,T_eps",
        objective=f,
        optimizer="halving",
        draws=27,
        candidates=9,
        eta=3,
        rounds=rounds,
        seed=seed,
        progress=lambda e: marks.append((int(e["round"]), len(calls))),
    )
    return r, calls, marks


def test_later_rounds_refine_around_the_best_and_keep_its_runs():
    one, calls1, _ = _rounds_run(1)
    r, calls, _ = _rounds_run(4)
    # round 0 is the one-round search itself
    assert calls[: len(calls1)] == calls1
    assert [h["best"] for h in r.history[:3]] == [h["best"] for h in one.history]
    assert [int(h["round"]) for h in r.history] == [0] * 3 + [1] * 3 + [2] * 3 + [3] * 3
    # no (candidate, draw) is run twice: the elites of a round keep their runs
    assert max(Counter(calls).values()) == 1
    assert len(calls) == r.settings["runs_made"] <= r.settings["runs_planned"] + 27
    assert r.settings["rounds"] == 4
    # the result is the best of every candidate that ran all draws, by brute force
    done = Counter(k for k, _ in calls)
    full = [k for k, n in done.items() if n == 27]
    brute = {
        c: float(np.percentile([_bowl({"k_p": a, "T_eps": b}) * (1 + Z[d]) for d in range(27)], 95))
        for c in full
        for a, b in [c]
    }
    assert _key(r.best_values) == min(brute, key=brute.get)
    assert r.best.value == pytest.approx(min(brute.values()), rel=1e-12)
    assert r.best.value < one.best.value  # the bowl's minimum (0.7, 0.4) is found closer
    # the new candidates of each round are drawn closer and closer to the elites, the
    # candidates that reached the last rung with a choice (9 draws) in the rounds before
    shrink = [_shrink(*_rounds_run(4, seed)[1:]) for seed in range(4)]
    assert max(shrink) < 0.6  # about 1/4; a box that does not shrink gives 1.1 to 1.5 here


def _unit(k):
    # a candidate in the unit square of the search (k_p on [0.2, 10], log; T_eps on [0, 1])
    return np.array([math.log10(k[0] / 0.2) / math.log10(50.0), k[1]])


def _shrink(calls, marks):
    # median distance (max over the axes) of round 3's new candidates from the nearest elite,
    # over round 1's: the box halves every round, so about 1/4
    ends = dict(marks)
    seen, n, start, med = set(), Counter(), 0, {}
    for rnd in sorted(ends):
        block = calls[start : ends[rnd]]
        if rnd > 0:
            elites = [k for k, c in n.items() if c >= 9]
            new = [k for k in dict.fromkeys(k for k, _ in block) if k not in seen]
            med[rnd] = np.median(
                [min(np.abs(_unit(a) - _unit(b)).max() for b in elites) for a in new]
            )
        for k, _ in block:
            seen.add(k)
            n[k] += 1
        start = ends[rnd]
    return med[3] / med[1]


def test_the_result_is_the_best_round_winner_not_the_last():
    # a noisy cost (its own value per candidate and draw), so that a later round may end on a
    # worse winner than an earlier one: the result is the best on all draws of all rounds
    def cost(v, d):
        k = _key(v)
        u = np.random.default_rng([d, *np.frombuffer(np.array(k), np.uint32)]).uniform()
        return _bowl(v) + 0.5 * u

    last_is_worse = []
    for seed in range(4):
        r, calls, _ = _rounds_run(4, seed, cost)
        full = list(dict.fromkeys(k for k, d in calls if d == 26))  # the before and winners
        brute = {
            c: float(np.percentile([cost({"k_p": c[0], "T_eps": c[1]}, d) for d in range(27)], 95))
            for c in full
        }
        assert _key(r.best_values) == min(brute, key=brute.get)
        assert r.best.value == pytest.approx(min(brute.values()), rel=1e-12)
        last_is_worse.append(brute[full[-1]] > min(brute.values()))
    assert any(last_is_worse)  # the case this test is for did occur


@pytest.mark.parametrize(
    ("kw", "needle"),
    [
        ({"rounds": 0}, "rounds"),
        ({"rounds": True}, "rounds"),
        ({"rounds": 21}, "rounds"),
        ({"rounds": 2.0}, "rounds"),
    ],
)
def test_bad_rounds_are_refused(kw, needle):
    with pytest.raises(ParameterError, match=needle):
        tune("paper-helix", params="k_p", objective=lambda v, d: 0.0, optimizer="halving", **kw)
    with pytest.raises(ParameterError, match="only for optimizer halving"):
        tune("paper-helix", params="k_p", objective=lambda v: 0.0, rounds=2)


def test_a_one_rung_schedule_keeps_a_third_as_elites():
    # D₀ = D: the one rung ranks all n₀ = 9; the next rounds keep the best 9 // 3 = 3 and
    # draw 6 new candidates each (not 1)
    f, calls = _recording(lambda v, d: _bowl(v) + Z[d])
    tune(
        "paper-helix",
        params="k_p,T_eps",
        objective=f,
        optimizer="halving",
        draws=3,
        candidates=9,
        min_draws=3,
        rounds=3,
        seed=2,
    )
    assert len({k for k, _ in calls}) == 9 + 2 * 6
    assert max(Counter(calls).values()) == 1
