"""Filter consistency over Monte Carlo runs (Bar-Shalom, Li & Kirubarajan 2001, §5.4).

Sensors whose noise is what the filter is told: a 100 Hz IMU with white noise and random-walk
biases drawn from the filter's prior, 1 Hz position fixes 0.2 s late with dropouts, depth,
attitude (AHRS) and DVL at their own rates, on a turning, climbing path. Over N runs the
average normalised estimation error squared (NEES) of (δp, δv, δθ), at each check time, and the
average normalised innovation squared (NIS) of each aiding channel, at each update, must lie
inside the two-sided 95 % χ² bounds of N·dof degrees of freedom divided by N; as the bounds are
95 % ones, a few of the many check times may fall outside (at most 10 %).
"""

import numpy as np
import pytest
from nav_synth import Channel, Imu, errors, gentle, measured, run
from scipy.stats import chi2

from vfoadr.core import nav_eskf as nav
from vfoadr.core.nav_eskf_params import NavFilter

H = 0.01
STEPS = 2000
RUNS = 50
SIG = dict(
    gyro=2e-3,
    accel=0.03,
    gdrift=1e-4,
    adrift=1e-3,
    gbias=2e-3,
    abias=0.02,
    pos=0.3,
    depth=0.02,
    att=np.array([0.005, 0.005, 0.01]),
    dvl=0.02,
)


def _filter() -> NavFilter:
    return NavFilter(
        h=H,
        cov_every=5,
        imu_period=H,
        gyro_std=SIG["gyro"],
        accel_std=SIG["accel"],
        gyro_drift=SIG["gdrift"],
        accel_drift=SIG["adrift"],
        position_std=SIG["pos"],
        depth_std=SIG["depth"],
        attitude_std=SIG["att"],
        dvl_std=SIG["dvl"],
        # the first samples' own noise is the initial error
        init_position_std=(SIG["pos"], SIG["pos"], SIG["depth"]),
        init_velocity_std=SIG["dvl"],
        init_attitude_std=SIG["att"],
        init_accel_bias_std=SIG["abias"],
        init_gyro_bias_std=SIG["gbias"],
    )


def _inside(avg: np.ndarray, dof: float, n: int) -> np.ndarray:
    lo, hi = chi2.ppf([0.025, 0.975], n * dof) / n
    return (avg >= lo) & (avg <= hi)


@pytest.fixture(scope="module")
def monte_carlo() -> dict[str, np.ndarray]:
    P = nav.pack(_filter())
    ch = {
        "position": Channel(every=100, delay=20, std=SIG["pos"], dropout=0.1),
        "depth": Channel(every=10, std=SIG["depth"]),
        "attitude": Channel(every=10, std=SIG["att"]),
        "dvl": Channel(every=20, std=SIG["dvl"]),
    }
    checks = np.arange(100, STEPS + 1, 100)
    nees = np.zeros((RUNS, len(checks)))
    nis: dict[int, list[np.ndarray]] = {c: [] for c in range(4)}
    rng = np.random.default_rng(2026)
    for i in range(RUNS):
        imu = Imu(
            gyro_std=SIG["gyro"],
            accel_std=SIG["accel"],
            gyro_drift=SIG["gdrift"],
            accel_drift=SIG["adrift"],
            gyro_bias=SIG["gbias"] * rng.standard_normal(3),
            accel_bias=SIG["abias"] * rng.standard_normal(3),
        )
        M, tr = measured(gentle(), STEPS, H, ch, imu, seed=1000 + i)
        r = run(P, M, tr, H)
        e = errors(r)[checks]
        Pk = r.cov[checks][:, :9, :9]
        nees[i] = np.einsum("ki,kij,kj->k", e, np.linalg.inv(Pk), e)
        for c in range(4):
            cnt = r.logged[:, nav.N_COV_LOG + 2 * len(nav.CHANNEL_NIS) + c]
            new = np.flatnonzero(np.diff(cnt) > 0) + 1
            nis[c].append(r.logged[new, nav.N_COV_LOG + c])
    out = {"nees": nees}
    for c in range(4):
        m = min(len(a) for a in nis[c])  # dropouts: runs have different numbers of fixes
        out[f"nis{c}"] = np.array([a[:m] for a in nis[c]])
    return out


@pytest.mark.slow
def test_average_nees_inside_the_chi2_bounds(monte_carlo: dict[str, np.ndarray]) -> None:
    avg = monte_carlo["nees"].mean(axis=0)
    ok = _inside(avg, 9, RUNS)
    assert ok.mean() >= 0.9, (avg, ok)
    # and over all check times together, in the middle of the band
    assert 0.8 * 9 < avg.mean() < 1.2 * 9


@pytest.mark.parametrize(("c", "dof"), [(0, 3), (1, 1), (2, 3), (3, 3)])
def test_average_nis_inside_the_chi2_bounds(
    monte_carlo: dict[str, np.ndarray], c: int, dof: int
) -> None:
    nis = monte_carlo[f"nis{c}"]
    assert nis.shape[1] >= 10
    avg = nis.mean(axis=0)
    ok = _inside(avg, dof, RUNS)
    assert ok.mean() >= 0.9, (nav.CHANNEL_NIS[c], avg, ok)
    assert 0.8 * dof < avg.mean() < 1.2 * dof


def test_kinematic_mode_nees_inside_the_chi2_bounds() -> None:
    """No IMU: 5 Hz DVL samples (held) and 100 Hz gyros with constant biases drawn from the
    prior drive the filter; NEES of (δp, δθ), 6 dof."""
    f = _filter().with_(dvl_period=20 * H, gyro_drift=0.0)
    P = nav.pack(f)
    checks = np.arange(100, STEPS + 1, 100)
    idx = [0, 1, 2, 6, 7, 8]
    rng = np.random.default_rng(7)
    nees = np.zeros((RUNS, len(checks)))
    for i in range(RUNS):
        ch = {
            "position": Channel(every=100, delay=20, std=SIG["pos"], dropout=0.1),
            "depth": Channel(every=10, std=SIG["depth"]),
            "attitude": Channel(every=10, std=SIG["att"]),
            "dvl": Channel(every=20, std=SIG["dvl"]),
            "gyro": Channel(std=SIG["gyro"], bias=SIG["gbias"] * rng.standard_normal(3)),
        }
        M, tr = measured(gentle(), STEPS, H, ch, None, seed=5000 + i)
        r = run(P, M, tr, H)
        e = errors(r)[checks][:, idx]
        Pk = r.cov[checks][:, idx][:, :, idx]
        nees[i] = np.einsum("ki,kij,kj->k", e, np.linalg.inv(Pk), e)
    avg = nees.mean(axis=0)
    assert _inside(avg, 6, RUNS).mean() >= 0.9, avg
    assert 0.8 * 6 < avg.mean() < 1.2 * 6
