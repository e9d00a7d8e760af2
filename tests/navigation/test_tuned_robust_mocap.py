"""Settings tuned for the airship's robustness studies hold on their shipped draws (SPEC §18.8).

``paper-robustness-mocap-nav-tuned`` (motion capture and an IMU fused by the navigation filter)
and ``paper-robustness-mocap-tuned`` (raw motion-capture frames) are the studies with settings
iterated halving found on other draws of each (re-seeded, SPEC §17.1). On the first 40 draws of
each (the study's own seed: none was a tuning draw) the (90, 100] means of the true state meet
the issue's targets, on a sample small enough for CI: median ‖e_p‖ ≤ 0.02, p95 ≤ 0.06 (the
200-draw figures are measured in docs/guide/tuning.md), median ‖Γτ‖ ≤ 0.6, no stop, at the path
speed. The same settings with ideal sensing on the nominal airship are within 1.5 × Table 2.
"""

from __future__ import annotations

import numpy as np
import pytest

from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario
from vfoadr.simulation.metrics import PAPER_TABLE2
from vfoadr.studies import load_study
from vfoadr.tune.tuner import ideal_scenario, prepare_runs

pytestmark = pytest.mark.slow  # 41 closed-loop runs of 100 s each: CI's second step


@pytest.mark.parametrize(
    ("name", "plain"),
    [
        ("paper-robustness-mocap-nav-tuned", "paper-robustness-mocap-nav"),
        ("paper-robustness-mocap-tuned", "paper-robustness-mocap"),
    ],
)
def test_the_tuned_settings_meet_the_robust_targets_on_unseen_draws(name, plain):
    spec, untuned = load_study(name), load_study(plain)
    # the same draws as the study without the tuned settings: its seed, base and [[vary]]
    assert (spec.study.seed, spec.study.base) == (untuned.study.seed, untuned.study.base)
    assert spec.vary == untuned.vary
    tuned = {k: v for k, v in spec.overrides.items() if k.startswith("controller.")}
    assert {k: v for k, v in spec.overrides.items() if k not in tuned} == untuned.overrides
    _, runs = prepare_runs(load_scenario(spec.study.base), spec, 40)
    ideal = ideal_scenario(load_scenario(spec.study.base, tuned)).build()
    assert ideal.measurement is None and ideal.navigation is None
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
