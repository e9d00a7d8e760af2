"""The filter's parameters: ranges refused in one line, the settings taken from a suite, the
suites refused for what they lack, the contract's names and the logged layout."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from nav_synth import set_cov

from vfoadr.core import nav_eskf as nav
from vfoadr.core import nav_none
from vfoadr.core.nav_eskf_params import NavFilter, check_suite
from vfoadr.errors import ParameterError
from vfoadr.sensors import suite

H = 1e-3


def _imu(**kw: object) -> SimpleNamespace:
    """An IMU channel with the fields the sensor side defines (NAV17)."""
    base = dict(
        every=5.0,
        delay=0.0,
        dropout=0.0,
        gyro_std=np.full(3, 2e-3),
        accel_std=np.full(3, 3e-2),
        gyro_bias=np.array([1e-3, -2e-3, 0.0]),
        accel_bias=np.array([0.05, 0.0, -0.02]),
        gyro_drift=np.full(3, 1e-5),
        accel_drift=np.full(3, 2e-4),
        g=9.81,
    )
    base.update(kw)
    return SimpleNamespace(**base)


def _with_imu(s: object, imu: object) -> SimpleNamespace:
    d = {k: getattr(s, k) for k in ("h", "position", "attitude", "depth", "dvl", "gyro", "scale")}
    return SimpleNamespace(imu=imu, **d)


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [
        ("h", 0.0, "h: must be > 0"),
        ("cov_every", 1.5, "cov_every: must be an integer"),
        ("cov_every", 0.0, "cov_every: must be >= 1"),
        ("cov_every", 1e6, "cov_every: must be an integer >= 1 and <= 10000"),
        ("position_std", 0.0, "position_std[0]: must be > 0"),
        ("attitude_std", (0.1, -1.0, 0.1), "attitude_std[1]: must be > 0"),
        ("gyro_std", math.nan, "gyro_std[0]: must be a finite number"),
        ("accel_drift", math.inf, "accel_drift[0]: must be a finite number"),
        ("depth_std", "1", "depth_std: must be a finite number"),
        ("init_velocity_std", (1.0, 2.0), "init_velocity_std: must be 3 numbers"),
        ("g", -9.81, "g: must be >= 0"),
        ("imu_period", 0.0, "imu_period: must be > 0"),
    ],
)
def test_bad_settings_are_refused_in_one_line(field: str, value: object, needle: str) -> None:
    with pytest.raises(ParameterError) as exc:
        NavFilter(**{field: value})  # type: ignore[arg-type]
    msg = str(exc.value)
    assert needle in msg and "\n" not in msg


def test_pack_takes_a_navfilter() -> None:
    P = nav.pack(NavFilter(position_std=(1.0, 2.0, 3.0), cov_every=7))
    np.testing.assert_array_equal(P[nav.ROW.slice("POSITION_STD")], [1.0, 2.0, 3.0])
    assert P[nav.R.COV_EVERY] == 7.0
    np.testing.assert_array_equal(nav.pack(None), nav.pack(NavFilter()))
    with pytest.raises(ParameterError, match="takes a NavFilter, got dict"):
        nav.pack({"h": 1e-3})


def test_contract_names_and_logged_layout() -> None:
    for name in ("ROW", "STATE", "LOGGED", "SIGNALS", "init", "step", "log", "pack"):
        assert hasattr(nav, name), name
        assert hasattr(nav_none, name)
    # what the run builder looks for: the module the settings select, the suite check
    assert NavFilter.navigation_module == nav.__name__
    assert nav.check_suite is check_suite
    import dataclasses

    assert "navigation_module" not in {f.name for f in dataclasses.fields(NavFilter)}
    assert sum(len(s[1]) for s in nav.SIGNALS) == nav.LOGGED
    for name, comps, units, doc in nav.SIGNALS:
        assert len(comps) == len(units) and doc and name.startswith("nav_")
    # the logged covariance is the (δp, δv, δθ) block, upper triangle, row by row
    ns = np.zeros(nav.STATE.size)
    A = np.arange(225.0).reshape(15, 15)
    set_cov(ns, A + A.T)
    ns[nav.S.NIS : nav.S.NIS + 12] = np.arange(12.0) + 0.5
    lg = np.zeros(nav.LOGGED)
    nav.log(nav.pack(None), ns, lg)
    iu = np.triu_indices(9)
    np.testing.assert_array_equal(lg[:45], (A + A.T)[:9, :9][iu])
    # the state keeps (NIS, dof, count) per channel; the log groups them as SIGNALS names them
    rec = np.arange(12.0).reshape(4, 3) + 0.5
    signals = {name: lg[45 + 4 * i : 49 + 4 * i] for i, (name, *_) in enumerate(nav.SIGNALS[1:4])}
    np.testing.assert_array_equal(signals["nav_nis"], rec[:, 0])
    np.testing.assert_array_equal(signals["nav_nis_dof"], rec[:, 1])
    np.testing.assert_array_equal(signals["nav_nis_count"], rec[:, 2])
    assert nav.SIGNALS[0][1][1] == "px_py" and nav.SIGNALS[0][1][9] == "py_py"


def test_the_log_holds_the_whole_error_states_covariance_and_the_biases() -> None:
    """nav_cov and nav_cov_bias rebuild the 15 × 15 upper triangle; nav_bias is (b̂_a, b̂_g)."""
    ns = np.zeros(nav.STATE.size)
    A = np.arange(225.0).reshape(15, 15)
    set_cov(ns, A + A.T)
    ns[nav.S.BA : nav.S.BA + 3] = (1.0, 2.0, 3.0)
    ns[nav.S.BG : nav.S.BG + 3] = (4.0, 5.0, 6.0)
    lg = np.zeros(nav.LOGGED)
    nav.log(nav.pack(None), ns, lg)
    names = [s[0] for s in nav.SIGNALS]
    widths = [len(s[1]) for s in nav.SIGNALS]
    at = dict(zip(names, np.cumsum([0, *widths[:-1]]), strict=True))
    width = dict(zip(names, widths, strict=True))
    bias = lg[at["nav_bias"] : at["nav_bias"] + width["nav_bias"]]
    np.testing.assert_array_equal(bias, [1, 2, 3, 4, 5, 6])
    assert nav.SIGNALS[names.index("nav_bias")][1] == ("bax", "bay", "baz", "bgx", "bgy", "bgz")
    # an independent rebuild from the components' names: "a_b" is the entry (a, b)
    ax = ["px", "py", "pz", "vx", "vy", "vz", "thx", "thy", "thz"]
    ax += ["bax", "bay", "baz", "bgx", "bgy", "bgz"]
    full = np.full((15, 15), np.nan)
    for name in ("nav_cov", "nav_cov_bias"):
        comps = nav.SIGNALS[names.index(name)][1]
        vals = lg[at[name] : at[name] + width[name]]
        for c, v in zip(comps, vals, strict=True):
            i, j = (ax.index(x) for x in c.split("_"))
            assert i <= j
            full[i, j] = full[j, i] = v
    np.testing.assert_array_equal(full, A + A.T)


def test_for_suite_takes_the_figures() -> None:
    auv = suite("auv-nav", H, scale=2.0).with_(imu=None)  # the kinematic mode's channels
    f = NavFilter.for_suite(auv)
    assert f.h == H
    np.testing.assert_allclose(f.position_std, 2 * 0.5)
    np.testing.assert_allclose(f.attitude_std, 2 * np.radians([0.5, 0.5, 1.0]))
    assert f.depth_std == pytest.approx(2 * 0.02)
    np.testing.assert_allclose(f.dvl_std, 2 * 0.01)
    assert f.dvl_period == pytest.approx(0.2)
    # kinematic mode: the gyro channel is the rate source (100 Hz)
    np.testing.assert_allclose(f.gyro_std, 2e-3)
    np.testing.assert_allclose(f.gyro_drift, 4e-6)
    assert f.imu_period == pytest.approx(0.01) and f.cov_every == 10
    # with an IMU: its figures, its rate, its biases as the priors
    fi = NavFilter.for_suite(_with_imu(auv, _imu()), cov_every=20)
    np.testing.assert_allclose(fi.gyro_std, 4e-3)
    np.testing.assert_allclose(fi.accel_drift, 4e-4)
    assert fi.imu_period == pytest.approx(5e-3) and fi.cov_every == 20
    np.testing.assert_allclose(fi.init_gyro_bias_std, [1e-3, 2e-3, 1e-4])
    np.testing.assert_allclose(fi.init_accel_bias_std, [0.05, 1e-3, 0.02])
    # a noise-free channel still gets a measurement variance
    mocap = suite("mocap", H, scale=0.0)
    assert NavFilter.for_suite(mocap).position_std.min() > 0
    with pytest.raises(ParameterError, match="cov_every"):
        NavFilter.for_suite(auv, cov_every=0.5)


def test_check_suite_refuses_what_the_filter_cannot_use() -> None:
    f = NavFilter(h=H)
    auv = suite("auv-nav", H).with_(imu=None)
    check_suite(f, auv)  # DVL + gyro: the kinematic mode
    check_suite(f, suite("auv-nav", H))  # its IMU
    check_suite(f, _with_imu(suite("mocap", H), _imu()))
    cases = [
        (None, "needs a sensor suite"),
        (suite("ideal", H), "no position channel"),
        (auv.with_(attitude=None), "no attitude channel"),
        (auv.with_(gyro=None), "neither an imu nor a dvl and a gyro"),
        (suite("mocap", H), "neither an imu nor a dvl and a gyro"),
        (suite("auv-nav", 2e-3), "the filter's step 0.001 s is not the suite's 0.002 s"),
        (_with_imu(suite("mocap", H), _imu(g=9.8)), "gravity"),
        (_with_imu(suite("mocap", H), _imu(delay=2.0)), "an IMU latency (imu.delay = 2.0 steps)"),
    ]
    for s, needle in cases:
        with pytest.raises(ParameterError) as exc:
            check_suite(f, s)
        assert needle in str(exc.value) and "\n" not in str(exc.value)
