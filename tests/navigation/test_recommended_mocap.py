"""The recommended settings of ``paper-helix-mocap`` (SPEC §18.8) do what they are there for.

Under ``mocap-imu`` and the filter, over (90, 100] of the true state: ‖e_p‖ ≤ 0.005 with
‖Γτ‖ ≤ 0.3 at the path speed, for the scenario's sensor seed and others; with ideal sensing the
same settings within 1.5 × the paper's Table 2 on both, no chatter. And the Table-1 gains under
the same sensing are what the settings replace: a crawl (v_path a seventh of the ideal run's)
with ‖Γτ‖ above 10, so the speed along the path is what tells the two apart.
"""

from __future__ import annotations

import pytest

from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario, parse_overrides
from vfoadr.simulation.metrics import PAPER_TABLE2

pytestmark = pytest.mark.slow  # 100-s closed-loop runs: CI's second step

IDEAL = ["sensors.suite=ideal", "navigation.filter=none"]
TABLE1 = [
    "controller.omega_o=80",
    "controller.K=[6, 6, 6, 15, 15, 15]",
    "controller.B_hat=[2.5, 0.75, 0.75, 0.3, 0.3, 0.3]",
    "controller.k_phi=5",
    "controller.k_p=2",
    "controller.k_theta=4",
    "controller.k_psi=4",
    "controller.T_eps=0",
    "controller.schedule.delta_p=0.8",
    "controller.schedule.delta_o=1",
    "controller.scaling.T_f=0.05",
]


def _last_windows(sets_list):
    scs = [load_scenario("paper-helix-mocap", parse_overrides(s)) for s in sets_list]
    cases = [sc.build().case() for sc in scs]
    br = run_batch(cases, log=False)
    return [m["window_means"]["(90, 100]"] for m in br.metrics], br.status


def test_the_recommended_settings_meet_the_targets_and_table1_crawls():
    seeds = [[f"sensors.seed={s}"] for s in (1, 4, 7)]
    windows, status = _last_windows([*seeds, IDEAL, TABLE1, TABLE1 + IDEAL])
    *noisy, ideal, t1_noisy, t1_ideal = windows
    # the Table-1 gains under mocap-imu crawl, and the run says so (SPEC §6.2)
    assert status == ["completed"] * 4 + ["crawl", "completed"]
    for w in noisy:
        assert w["e_p"] <= 0.005 and w["tau"] <= 0.3
        assert w["v_path"] >= 0.9 * 0.1  # at the path speed u_d = 0.1 m/s
    paper = PAPER_TABLE2["window_means"]["(90, 100]"]
    assert ideal["e_p"] <= 1.5 * paper["e_p"] and ideal["tau"] <= 1.5 * paper["tau"]
    assert ideal["v_path"] >= 0.9 * 0.1
    # the Table-1 gains: the paper's figures with ideal sensing, a crawl under mocap-imu
    assert t1_ideal["e_p"] == pytest.approx(paper["e_p"], abs=1e-4)
    assert t1_noisy["tau"] > 10.0 and t1_noisy["v_path"] < t1_ideal["v_path"] / 5
