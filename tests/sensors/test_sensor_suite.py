"""The multi-channel sensor, channel by channel: rate, latency, noise, drift, dropouts, seeds.

The sensor's ``measure`` is driven here step by step on known true trajectories, as the loop
drives it (the measured vector arrives with the true ν and the flags 1, 0, 1, 0). Expected values
come from the trajectories and from the channel settings, never from the sensor itself; the
statistical checks use tolerances of four standard errors.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _drive import drive, ramp

from vfoadr.core import sensor_suite as sm
from vfoadr.errors import ParameterError
from vfoadr.sensors import SensorChannel, SensorSuite, channel_from_physical, suite

H = 1e-3
#: channel → (first entry of the measured vector it writes, number of axes, fresh flag index)
WRITES = {
    "position": (0, 3, 12),
    "attitude": (3, 3, 12),
    "depth": (2, 1, 12),
    "dvl": (6, 3, 14),
    "gyro": (9, 3, 14),
}


@pytest.mark.parametrize("name", list(WRITES))
def test_each_channel_samples_every_n_steps_and_flags_its_arrivals(name):
    n_every = 7
    s = SensorSuite(h=H, **{name: SensorChannel(every=n_every)})
    xs = ramp(60)
    m = drive(s, xs)
    first, nax, flag = WRITES[name]
    k = np.arange(60)
    last = (k // n_every) * n_every  # the step of the last sample
    np.testing.assert_array_equal(m[:, first : first + nax], xs[last, first : first + nax])
    np.testing.assert_array_equal(m[:, flag], (k % n_every == 0).astype(float))
    if flag == 12:
        # no ν channel: no ν sample ever arrives (the flag 0, never the loop's default 1)
        np.testing.assert_array_equal(m[:, 14], 0.0)
        np.testing.assert_allclose(m[:, 13], (k - last) * H, rtol=0, atol=1e-15)
    else:
        np.testing.assert_array_equal(m[:, 12], 1.0)  # η exact: a new η at every step
    # η entries no channel writes are exact; ν entries no channel measured are 0, never the
    # true ν the loop handed in (SPEC §19.1)
    rest = [i for i in range(6) if not first <= i < first + nax]
    np.testing.assert_array_equal(m[:, rest], xs[:, rest])
    unmeasured = [i for i in range(6, 12) if not first <= i < first + nax]
    np.testing.assert_array_equal(m[:, unmeasured], 0.0)
    assert np.all(xs[:, unmeasured] != 0.0)  # the ramp's true ν: a leak would show


@pytest.mark.parametrize("name", list(WRITES))
def test_each_channel_gives_the_true_state_delay_steps_earlier(name):
    d = 9
    s = SensorSuite(h=H, **{name: SensorChannel(delay=d)})
    xs = ramp(80)
    m = drive(s, xs)
    first, nax, flag = WRITES[name]
    k = np.arange(80)
    src = np.maximum(k - d, 0)  # before t = 0 the true state is the initial one
    np.testing.assert_array_equal(m[:, first : first + nax], xs[src, first : first + nax])
    np.testing.assert_array_equal(m[:, flag], 1.0)
    if flag == 12:
        np.testing.assert_allclose(m[:, 13], d * H, rtol=0, atol=1e-15)


def test_rate_and_latency_together_give_the_age_of_the_held_value():
    every, d = 5, 3
    s = SensorSuite(h=H, position=SensorChannel(every=every, delay=d))
    xs = ramp(50)
    m = drive(s, xs)
    k = np.arange(50)
    arrived = (k // every) * every
    src = np.maximum(arrived - d, 0)
    np.testing.assert_array_equal(m[:, :3], xs[src, :3])
    # the age of the value given: latency plus the steps since it arrived
    np.testing.assert_allclose(m[:, 13], (k - (arrived - d)) * H, rtol=0, atol=1e-15)


def test_the_age_is_that_of_the_oldest_eta_channel():
    s = SensorSuite(h=H, position=SensorChannel(every=10, delay=4), attitude=SensorChannel(every=2))
    m = drive(s, ramp(40))
    k = np.arange(40)
    age_p = (k - ((k // 10) * 10 - 4)) * H
    age_a = (k - (k // 2) * 2) * H
    np.testing.assert_allclose(m[:, 13], np.maximum(age_p, age_a), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(m[:, 12], ((k % 10 == 0) | (k % 2 == 0)).astype(float))


def test_depth_overrides_the_position_channels_z():
    s = SensorSuite(h=H, position=SensorChannel(every=10), depth=SensorChannel(every=3))
    xs = ramp(30)
    m = drive(s, xs)
    k = np.arange(30)
    np.testing.assert_array_equal(m[:, :2], xs[(k // 10) * 10, :2])
    np.testing.assert_array_equal(m[:, 2], xs[(k // 3) * 3, 2])


@pytest.mark.parametrize("name", list(WRITES))
def test_white_noise_and_bias_have_their_mean_and_standard_deviation(name):
    n = 20_000
    std = np.array([0.3, 0.02, 1.5])
    bias = np.array([0.1, -0.2, 0.05])
    s = SensorSuite(h=H, seed=11, **{name: SensorChannel(std=std, bias=bias)})
    xs = np.zeros((n, 12))
    first, nax, _ = WRITES[name]
    e = drive(s, xs)[:, first : first + nax]
    sd, b = std[:nax], bias[:nax]
    np.testing.assert_array_less(np.abs(e.mean(axis=0) - b), 4 * sd / math.sqrt(n))
    np.testing.assert_array_less(np.abs(e.std(axis=0, ddof=1) - sd), 4 * sd / math.sqrt(2 * n))
    if nax > 1:  # the axes draw independent streams
        r = np.corrcoef(e.T)
        assert np.abs(r[np.triu_indices(nax, 1)]).max() < 4 / math.sqrt(n)
    # successive samples are independent (white)
    z = (e[:, 0] - b[0]) / sd[0]
    assert abs(np.mean(z[1:] * z[:-1])) < 4 / math.sqrt(n)


def test_the_noise_scale_multiplies_every_draw_and_leaves_the_bias():
    ch = SensorChannel(std=0.01, bias=0.5, drift=0.02)
    xs = np.zeros((300, 12))
    one = drive(SensorSuite(h=H, seed=4, position=ch), xs)[:, :3]
    two = drive(SensorSuite(h=H, seed=4, position=ch, scale=2.5), xs)[:, :3]
    np.testing.assert_allclose(two - 0.5, 2.5 * (one - 0.5), rtol=1e-12, atol=1e-15)
    zero = drive(SensorSuite(h=H, seed=4, position=ch, scale=0.0), xs)[:, :3]
    np.testing.assert_array_equal(zero, 0.5)


def test_random_walk_drift_variance_grows_as_q_squared_t():
    q, h, n, seeds = 0.3, 0.01, 101, 2000
    ch = SensorChannel(drift=(q, 0.0, 2 * q))
    xs = np.zeros((n, 12))
    b = np.array(
        [drive(SensorSuite(h=h, seed=s, position=ch), xs)[:, [0, 2]] for s in range(seeds)]
    )
    np.testing.assert_array_equal(b[:, 0], 0.0)  # no drift at t = 0
    for k in (10, 50, 100):
        for j, qq in enumerate((q, 2 * q)):
            var = qq**2 * k * h
            est = b[:, k, j].var(ddof=1)
            assert abs(est - var) < 4 * var * math.sqrt(2 / (seeds - 1)), (k, j, est, var)
            assert abs(b[:, k, j].mean()) < 4 * math.sqrt(var / seeds)
    # independent increments: Var(b(100) - b(50)) = q² 50 h, uncorrelated with b(50)
    inc = b[:, 100, 0] - b[:, 50, 0]
    var = q**2 * 50 * h
    assert abs(inc.var(ddof=1) - var) < 4 * var * math.sqrt(2 / (seeds - 1))
    assert abs(np.corrcoef(inc, b[:, 50, 0])[0, 1]) < 4 / math.sqrt(seeds)
    # the y axis (q = 0) does not drift
    y = np.array([drive(SensorSuite(h=h, seed=s, position=ch), xs)[-1, 1] for s in range(5)])
    np.testing.assert_array_equal(y, 0.0)


def test_dropouts_lose_that_fraction_of_samples_and_hold_with_flag_zero():
    p, every, n = 0.3, 2, 40_000
    s = SensorSuite(h=H, seed=5, position=SensorChannel(every=every, std=1.0, dropout=p))
    xs = ramp(n)
    m = drive(s, xs)
    k = np.arange(n)
    due = (k % every == 0) & (k > 0)
    fresh = m[:, 12] == 1.0
    assert not np.any(fresh & ~(k % every == 0))  # nothing arrives between due steps
    lost = due & ~fresh
    frac = lost.sum() / due.sum()
    assert abs(frac - p) < 4 * math.sqrt(p * (1 - p) / due.sum())
    assert fresh[0]  # the first sample is never lost
    # a lost sample holds the previous value, and its age keeps growing
    idx = np.flatnonzero(lost)
    np.testing.assert_array_equal(m[idx, :3], m[idx - 1, :3])
    np.testing.assert_allclose(m[idx, 13], m[idx - 1, 13] + H, rtol=0, atol=1e-12)
    # an arrived sample is the true value of its step plus noise (not a stale one)
    got = np.flatnonzero(fresh)
    assert (m[got, 0] - xs[got, 0]).std() == pytest.approx(1.0, rel=0.05)


def test_same_seed_same_samples_another_seed_others():
    xs = ramp(3000) * 1e-3
    a = drive(suite("auv-nav", H, seed=9), xs)
    np.testing.assert_array_equal(a, drive(suite("auv-nav", H, seed=9), xs))
    b = drive(suite("auv-nav", H, seed=10), xs)
    assert np.abs(a[:, :12] - b[:, :12]).max() > 0


SCRIPT = """
import sys
import numpy as np
sys.path.insert(0, {tests!r})
from _drive import drive, ramp
from vfoadr.sensors import suite
from vfoadr.core._jit import JIT
np.save(sys.argv[1], drive(suite("auv-nav", 1e-3, seed=9), ramp(3000) * 1e-3))
print(JIT)
"""


def test_plain_python_draws_the_same_samples_as_the_compiled_sensor(tmp_path):
    import os

    out = tmp_path / "m.npy"
    code = SCRIPT.format(tests=str(Path(__file__).parent))
    env = dict(os.environ, VFOADR_JIT="0")
    src = str(Path(sm.__file__).parents[2])
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    r = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code, str(out)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"  # it really ran as Python
    compiled = drive(suite("auv-nav", H, seed=9), ramp(3000) * 1e-3)
    np.testing.assert_array_equal(np.load(out), compiled)


def test_suites_turn_rates_and_latencies_into_steps():
    m = suite("mocap", 1e-3)
    assert (m.position.every, m.position.delay) == (8.0, 6.0)  # 125 Hz frames, 6 ms late
    assert (m.attitude.every, m.attitude.delay) == (8.0, 6.0)
    np.testing.assert_array_equal(m.position.std, 1.5e-4)
    np.testing.assert_array_equal(m.attitude.std, 5e-4)
    assert m.dvl is None and m.gyro is None and m.depth is None
    m2 = suite("mocap", 2e-3)
    assert (m2.position.every, m2.position.delay) == (4.0, 3.0)
    a = suite("auv-nav", 1e-3)
    assert (a.position.every, a.position.delay, a.position.dropout) == (1000.0, 200.0, 0.1)
    np.testing.assert_allclose(a.attitude.std, np.radians([0.5, 0.5, 1.0]))
    assert (a.depth.every, a.dvl.every, a.gyro.every) == (100.0, 200.0, 10.0)
    # the position channel is the acoustic fix: white error and a small bias, no drift on it;
    # the drift is in the DVL's and the gyros' biases
    np.testing.assert_array_equal(a.position.std, 0.5)
    np.testing.assert_array_equal(a.position.bias, [0.05, -0.05, 0.0])
    np.testing.assert_array_equal(a.position.drift, 0.0)
    np.testing.assert_array_equal(a.dvl.bias, [0.002, -0.002, 0.0])
    np.testing.assert_array_equal(a.dvl.drift, 0.0)
    np.testing.assert_allclose(a.gyro.bias, np.radians([10, -10, 10]) / 3600, rtol=1e-12)
    np.testing.assert_array_equal(a.gyro.drift, 2e-6)
    assert a.imu is not None and a.imu.every == 4.0  # a tactical IMU at 250 Hz
    assert suite("ideal").channels() == {}
    c = channel_from_physical(1e-3, rate=3.0, latency=0.0104)
    assert (c.every, c.delay) == (333.0, 10.0)


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: SensorChannel(every=0), "every"),
        (lambda: SensorChannel(every=2.5), "every"),
        (lambda: SensorChannel(delay=513), "delay"),
        (lambda: SensorChannel(delay=-1), "delay"),
        (lambda: SensorChannel(std=(0.1, -0.1, 0.0)), "std[1]"),
        (lambda: SensorChannel(std=(0.1, 0.2)), "std"),
        (lambda: SensorChannel(drift=float("nan")), "drift[0]"),
        (lambda: SensorChannel(dropout=1.0), "dropout"),
        (lambda: SensorSuite(seed=1.5), "seed"),
        (lambda: SensorSuite(h=0.0), "h"),
        (lambda: SensorSuite(position="mocap"), "position"),
        (lambda: SensorSuite(scale=-1.0), "scale"),
        (lambda: suite("vicon"), "sensors.suite"),
        (lambda: suite("auv-nav", 1e-4), "sensors.position.latency"),
        (lambda: channel_from_physical(1e-3, rate=0.0), "rate"),
        (lambda: sm.pack(object()), "measurement"),
    ],
)
def test_bad_settings_are_refused_naming_the_field(make, field):
    with pytest.raises(ParameterError) as exc:
        make()
    assert exc.value.name == field
    assert "\n" not in str(exc.value)
