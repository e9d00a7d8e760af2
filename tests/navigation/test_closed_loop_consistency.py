"""The filter in the closed loop, on the built-in suites: Bar-Shalom's χ² test over 50 runs.

The true state comes from the plant, the samples from the sensor suite, the estimate from the
filter with the settings :meth:`NavFilter.for_suite` gives (the recommended ones), all inside the
compiled loop; the test reconstructs the error state (δp, δv in NED, δθ in body axes) from the
logged truth and the logged estimate with its own rotations (scipy's), independently of the filter.
The inertial biases' truth (δb_a, δb_g) is replayed from the suite's settings here: the constant
bias plus the random walk, whose standard normals are the sensor's (``normal_pair_at`` of the walk
streams), accumulated by the test itself.

The suites' constant offsets of the acoustic fixes and of the DVL (a few cm, a few mm/s) are set to
0 here: they are unobservable from the other sensors, no filter removes them, and with them the
average NEES of ``auv-nav`` is 11.3 instead of 9 (SPEC §18.7). Everything else is the suite's.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from scipy.stats import chi2

from vfoadr.core.nav_eskf import CHANNEL_NIS
from vfoadr.core.sensor_suite import IMU_STREAM, normal_pair_at
from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario, parse_overrides

pytestmark = pytest.mark.slow  # closed-loop runs: CI's second step

RUNS = 50


def _rot(euler):
    # ZYX Euler angles (φ, θ, ψ) → body-to-NED rotations
    return Rotation.from_euler("ZYX", np.stack([euler[:, 2], euler[:, 1], euler[:, 0]], axis=1))


def _errors(res):
    eta, nu = res["eta"], res["nu"]
    eta_h = res["eta_view"]
    nu_h = nu + res["nav_error"][:, 6:]
    rt, rh = _rot(eta[:, 3:6]), _rot(eta_h[:, 3:6])
    dp = eta[:, :3] - eta_h[:, :3]
    dv = rt.apply(nu[:, :3]) - rh.apply(nu_h[:, :3])
    dth = (rh.inv() * rt).as_rotvec()  # true = estimate ∘ exp(δθ), δθ in body axes
    return np.hstack([dp, dv, dth])


def _cov(res):
    # nav_cov: the (δp, δv, δθ) block row by row; nav_cov_bias: columns 9 … 14, each down to its
    # diagonal
    c, cb = res["nav_cov"], res["nav_cov_bias"]
    out = np.zeros((c.shape[0], 15, 15))
    iu = np.triu_indices(9)
    out[:, iu[0], iu[1]] = c
    out[:, iu[1], iu[0]] = c
    n = 0
    for j in range(9, 15):
        out[:, : j + 1, j] = cb[:, n : n + j + 1]
        out[:, j, : j + 1] = cb[:, n : n + j + 1]
        n += j + 1
    return out


def _true_bias(suite, t):
    """(b_a, b_g) of the suite's IMU at the times t: constant bias + its random walk."""
    imu, h = suite.imu, suite.h
    every = int(imu.every)
    qg = np.asarray(imu.gyro_drift) * suite.scale
    qa = np.asarray(imu.accel_drift) * suite.scale
    walk_g, walk_a = np.zeros(3), np.zeros(3)
    out = np.zeros((t.size, 6))
    k_done = 0
    for row, k_end in enumerate(np.rint(t / h).astype(int)):
        for k in range(k_done + 1, k_end + 1):
            if k % every:
                continue
            for a in range(3):
                # the sensor's pair of normals of that step and axis: gyro, accelerometer
                zg, za = normal_pair_at(suite.seed, k, IMU_STREAM + 6 + a)
                walk_g[a] += qg[a] * np.sqrt(every * h) * zg
                walk_a[a] += qa[a] * np.sqrt(every * h) * za
        k_done = max(k_done, k_end)
        out[row, :3] = np.asarray(imu.accel_bias) + walk_a
        out[row, 3:] = np.asarray(imu.gyro_bias) + walk_g
    return out


def _bounds(dof):
    return chi2.ppf([0.025, 0.975], RUNS * dof) / RUNS


def _monte_carlo(name, sets, t_final, t_from):
    cases = []
    for i in range(RUNS):
        over = [*sets, f"simulation.t_final={t_final}", f"sensors.seed={100 + i}"]
        cases.append(load_scenario(name, parse_overrides(over)).build().case())
    br = run_batch(cases, log=True, decimation=50)
    assert br.status == ["completed"] * RUNS
    t = br.results[0].t
    sel = t > t_from
    nees, full = [], []
    for case, r in zip(cases, br.results, strict=True):
        db = _true_bias(case.measurement, t[sel]) - r["nav_bias"][sel]
        e, p = np.hstack([_errors(r)[sel], db]), _cov(r)[sel]
        nees.append(np.einsum("ki,kij,kj->k", e[:, :9], np.linalg.inv(p[:, :9, :9]), e[:, :9]))
        full.append(np.einsum("ki,kij,kj->k", e, np.linalg.inv(p), e))
    nis = np.array([r["nav_nis"][sel] for r in br.results])
    dof = br.results[0]["nav_nis_dof"][-1]
    return np.array(nees), nis, dof, np.array(full)


SUITES = {
    "auv-nav": (
        "remus-helix-nav",
        [
            "metrics.windows=[[10, 40]]",
            "metrics.sup=[10, 40]",
            "sensors.position.bias=[0, 0, 0]",
            "sensors.dvl.bias=[0, 0, 0]",
        ],
        40.0,
        8.0,
    ),
    "mocap-imu": ("paper-helix", ["sensors.suite=mocap-imu", "navigation.filter=eskf"], 8.0, 1.5),
}


@pytest.fixture(scope="module", params=list(SUITES))
def monte_carlo(request):
    return request.param, _monte_carlo(*SUITES[request.param])


def test_average_nees_inside_its_chi2_bounds(monte_carlo):
    name, (nees, _, _, _) = monte_carlo
    avg = nees.mean(axis=0)
    lo, hi = _bounds(9)
    inside = (avg >= lo) & (avg <= hi)
    # 95 % bounds at each logged time: a few of them may fall outside
    assert inside.mean() >= 0.75, (name, avg.round(2), (lo, hi))
    assert lo < avg.mean() < hi, (name, avg.mean())


def test_average_full_state_nees_inside_its_chi2_bounds(monte_carlo):
    """The whole error state, the inertial biases included (15 dof)."""
    name, (_, _, _, full) = monte_carlo
    avg = full.mean(axis=0)
    lo, hi = _bounds(15)
    assert ((avg >= lo) & (avg <= hi)).mean() >= 0.75, (name, avg.round(2), (lo, hi))
    assert lo < avg.mean() < hi, (name, avg.mean())


def test_average_nis_inside_its_chi2_bounds(monte_carlo):
    name, (_, nis, dof, _) = monte_carlo
    for c, ch in enumerate(CHANNEL_NIS):
        if dof[c] == 0:
            continue  # not in this suite
        # the NIS of the last update at each logged time, over the runs
        avg = nis[:, :, c].mean(axis=0)
        lo, hi = _bounds(dof[c])
        assert lo < avg.mean() < hi, (name, ch, avg.mean(), (lo, hi))
        assert ((avg >= lo) & (avg <= hi)).mean() >= 0.75, (name, ch)
