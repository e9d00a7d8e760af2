"""The settings tuned for ``paper-robustness-mocap-nav`` hold on its shipped draws (SPEC §17.1).

``paper-robustness-mocap-nav-tuned`` is the study with the settings iterated halving found on
other draws of it (re-seeded). On its first 40 draws (the study's own seed: none was a tuning
draw) the (90, 100] means of the true state meet the issue's targets with a margin, on a sample
small enough for CI: median ‖e_p‖ ≤ 0.02, median ‖Γτ‖ ≤ 0.6, no stop, at the path speed; its p95
over these 40 (the 200-draw p95, 0.029, is measured in docs/guide/tuning.md) ≤ 0.06. The same
settings with ideal sensing on the nominal airship are within 1.5 × the paper's Table 2.
"""

from __future__ import annotations

import numpy as np
import pytest

from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario, parse_overrides
from vfoadr.simulation.metrics import PAPER_TABLE2
from vfoadr.studies import load_study
from vfoadr.tune.tuner import prepare_runs

pytestmark = pytest.mark.slow  # 41 closed-loop runs of 100 s: CI's second step


def test_the_tuned_settings_meet_the_robust_targets_on_unseen_draws():
    spec = load_study("paper-robustness-mocap-nav-tuned")
    plain = load_study("paper-robustness-mocap-nav")
    # the same draws as the study without the tuned settings (its seed and [[vary]])
    assert spec.study.seed == plain.study.seed and spec.vary == plain.vary
    sc, runs = prepare_runs(load_scenario(spec.study.base), spec, 40)
    overrides = {k: v for k, v in spec.overrides.items() if k.startswith("controller.")}
    ideal = load_scenario(
        "paper-helix-mocap",
        {**overrides, **parse_overrides(["sensors.suite=ideal", "navigation.filter=none"])},
    ).build()
    br = run_batch([*(r.case() for r in runs), ideal.case()], log=False)
    assert br.status == ["completed"] * 41
    w = [m["window_means"]["(90, 100]"] for m in br.metrics]
    e = np.array([x["e_p"] for x in w[:-1]])
    u = np.array([x["tau"] for x in w[:-1]])
    v = np.array([x["v_path"] for x in w[:-1]])
    assert np.median(e) <= 0.02 and np.percentile(e, 95) <= 0.06
    assert np.median(u) <= 0.6
    assert np.median(v) >= 0.09  # at the path speed (u_d = 0.1 m/s), not a crawl
    paper = PAPER_TABLE2["window_means"]["(90, 100]"]
    assert w[-1]["e_p"] <= 1.5 * paper["e_p"] and w[-1]["tau"] <= 1.5 * paper["tau"]
