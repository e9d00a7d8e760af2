"""The speed along the path v_path (``vfoadr.core.metrics.path_speed``, ``add_speed``).

Against closed forms at one sample, and against an independent computation from the logged
true state of whole runs (the path's own unit tangent, scipy's rotation), with ideal sensing and
under a sensor suite and the filter, where the controller reads an estimate but v_path is of
the truth.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from vfoadr.core import metrics as core_metrics
from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario, parse_overrides
from vfoadr.simulation.metrics import Windows


def _one_sample(g, x, sigma=1.0):
    windows = Windows(averages=((0.0, 1.0),), sup=(0.0, 1.0))
    P = core_metrics.pack(windows, 0.0, sigma)
    m = np.zeros(core_metrics.ACC.size)
    core_metrics.reset(m)
    out = np.zeros(64)
    core_metrics.add(P, 0.5, out, m)
    v = core_metrics.path_speed(P, np.asarray(g, float), np.asarray(x, float))
    core_metrics.add_speed(P, 0.5, v, m)
    return core_metrics.decode(m, windows)["window_means"]["(0, 1]"]["v_path"]


def test_closed_forms_at_one_sample():
    g = np.zeros(26)
    g[2:5] = (1.0, 0.0, 0.0)  # ∇s₁
    g[5:8] = (0.0, 1.0, 0.0)  # ∇s₂: the tangent ∇s₁ × ∇s₂ = +z (down)
    # pitched nose down by 90°: the surge runs along +z
    x = np.zeros(12)
    x[4] = -math.pi / 2
    x[6] = 0.7
    assert _one_sample(g, x) == pytest.approx(0.7, abs=1e-12)
    assert _one_sample(g, x, sigma=-1.0) == pytest.approx(-0.7, abs=1e-12)
    # level: the surge is horizontal, across the tangent; the heave w runs along it
    x[4] = 0.0
    assert _one_sample(g, x) == pytest.approx(0.0, abs=1e-12)
    x[8] = 0.3
    assert _one_sample(g, x) == pytest.approx(0.3, abs=1e-12)
    # the gradients' lengths do not matter, only the tangent's direction
    g[2:5] *= 5.0
    assert _one_sample(g, x) == pytest.approx(0.3, abs=1e-12)
    # parallel gradients: no tangent, no speed
    g[5:8] = g[2:5]
    assert _one_sample(g, x) == 0.0


def _oracle(res, path, window):
    t = res.t
    sel = (t > window[0]) & (t <= window[1])
    eta = np.asarray(res["eta"])[sel]
    nu = np.asarray(res["nu"])[sel]
    rot = Rotation.from_euler("ZYX", np.c_[eta[:, 5], eta[:, 4], eta[:, 3]])
    v_ned = rot.apply(nu[:, 0:3])
    tangents = np.array([path.tangent(p) for p in eta[:, 0:3]])
    return float(np.mean(np.sum(tangents * v_ned, axis=1)))


@pytest.mark.parametrize(
    "sets",
    [
        [],  # ideal sensing: the controller reads the true pose
        ["sensors.suite=mocap-imu", "navigation.filter=eskf", "sensors.seed=3"],
    ],
    ids=["ideal", "mocap-imu+eskf"],
)
def test_window_means_against_the_logged_truth(sets):
    sc = load_scenario(
        "paper-helix",
        parse_overrides([*sets, "simulation.t_final=3", "simulation.decimation=1"]),
    )
    b = sc.build()
    br = run_batch([b.case()], log=True, decimation=1)
    res = br.results[0]
    for label, vals in br.metrics[0]["window_means"].items():
        t1, t2 = (float(v) for v in label.strip("(]").split(","))
        assert vals["v_path"] == pytest.approx(_oracle(res, b.path, (t1, t2)), rel=1e-9, abs=1e-12)
    assert res.attrs["metrics"]["window_means"] == br.metrics[0]["window_means"]
