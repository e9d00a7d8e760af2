"""What a run with sensors writes about its navigation: the figure, the true and view metrics."""

import json

import numpy as np
import pytest

from vfoadr.cli import main
from vfoadr.plots_navigation import has_navigation_error, plot_navigation_error
from vfoadr.scenarios import load_scenario, parse_overrides, run_scenario

SHORT = ["--set", "simulation.t_final=1", "--set", "simulation.decimation=20"]


@pytest.mark.slow
def test_a_filter_run_writes_its_navigation_figure_and_both_metrics(tmp_path, capsys):
    out = tmp_path / "nav"
    assert main(["run", "paper-helix-mocap", *SHORT, "-o", str(out)]) == 0
    assert (out / "navigation_error.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    m = json.loads((out / "metrics.json").read_text("utf-8"))
    assert m["metrics_of"] == "true state"
    assert m["metrics"] != m["metrics_view"]  # the controller read the filter's estimate
    assert "controller's view" in capsys.readouterr().out


def test_an_ideal_run_writes_no_navigation_figure(tmp_path):
    out = tmp_path / "ideal"
    assert main(["run", "paper-helix", *SHORT, "-o", str(out)]) == 0
    assert not (out / "navigation_error.png").exists()
    m = json.loads((out / "metrics.json").read_text("utf-8"))
    assert m["metrics"] == m["metrics_view"]


def test_the_figure_draws_the_error_and_the_filters_three_sigma():
    over = parse_overrides(["simulation.t_final=1", "simulation.decimation=20"])
    res = run_scenario(load_scenario("paper-helix-mocap", over)).result
    assert has_navigation_error(res)
    fig = plot_navigation_error(res)
    ax = fig.axes[0]
    # x, y, z and their ±3σ (two lines each)
    assert len(ax.lines) == 9
    sigma = ax.lines[1].get_ydata()
    var_x = res["nav_cov"][:, 0]
    assert np.isclose(np.max(sigma), 3 * np.sqrt(var_x).max(), rtol=1e-9)
