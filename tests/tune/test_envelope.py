"""The noise-envelope studies draw their grid; the reduction per level is the table's."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from vfoadr.studies import builtin_studies, load_study, plan_study
from vfoadr.tune.envelope import NOISE_COLUMN, envelope_rows, plot_noise_envelope

LEVELS = [0.0, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3]


@pytest.mark.parametrize("name", ["noise-envelope", "noise-envelope-tuned"])
def test_the_study_draws_the_grid_with_attitude_in_proportion(name):
    assert name in builtin_studies()
    plan = plan_study(load_study(name))
    got = [r.inputs[NOISE_COLUMN[3:]] for r in plan.runs]
    assert len(got) == 160  # 20 noise seeds per level
    for i, std in enumerate(got):
        assert std[:3] == pytest.approx([LEVELS[i % 8]] * 3, rel=1e-12, abs=0)
        assert std[3:] == pytest.approx([LEVELS[i % 8] * 3.3333] * 3, rel=1e-12, abs=0)
    seeds = {r.overrides["disturbances.noise.seed"] for r in plan.runs}
    assert len(seeds) == 160  # every run its own noise


def test_tuned_study_differs_from_the_paper_gains_only_in_the_controller():
    a, b = load_study("noise-envelope"), load_study("noise-envelope-tuned")
    extra = {k: v for k, v in b.overrides.items() if k not in a.overrides}
    assert extra and all(k.startswith("controller.") for k in extra)
    assert a.vary == b.vary and a.study.seed == b.study.seed


def test_envelope_rows_reduce_each_level():
    rng = np.random.default_rng(0)
    rows = []
    for i in range(30):
        s = LEVELS[i % 3]
        rows.append(
            {
                NOISE_COLUMN: json.dumps([s] * 3 + [3 * s] * 3),
                "status": "diverged" if i == 4 else "crawl" if i == 7 else "completed",
                "e_p_40_50": 9.0,
                "e_p_90_100": float(rng.uniform()),
                "tau_90_100": float(rng.uniform()),
            }
        )
    table = pd.DataFrame(rows)
    got = envelope_rows(table)
    assert [r["sigma"] for r in got] == LEVELS[:3]
    one = got[1]  # runs 1, 4, 7, ...; run 4 stopped, run 7 crawled (in the statistics)
    idx = [i for i in range(30) if i % 3 == 1 and i != 4]
    e = table["e_p_90_100"].to_numpy()[idx]
    u = table["tau_90_100"].to_numpy()[idx]
    assert one["runs"] == 10 and one["stopped"] == 1 and one["lost"] == 1
    assert one["e_p_p50"] == pytest.approx(float(np.median(e)))
    assert one["e_p_p95"] == pytest.approx(float(np.percentile(e, 95)))
    assert one["e_p_max"] == float(e.max()) and one["tau_max"] == float(u.max())
    assert got[0]["lost"] == 0
    assert not math.isnan(got[0]["tau_p95"])
    fig = plot_noise_envelope({"a": got, "b": got})
    assert len(fig.axes) == 2
    # the metrics are of the true state (SPEC §19), and the figure says so
    assert "true state" in fig.get_suptitle()
    assert "(true)" in fig.axes[0].get_ylabel()
