"""Per-channel raw blocks of the measured vector: ON, FRESH, AGE and the held sample Y.

Each channel is driven at its own rate, latency and dropout on a known trajectory (entry i of
step k is 100 i + k, so a held value tells the step whose true state it carries). The blocks are
checked against the rule of the measured-vector layout (vfoadr.core.measured): FRESH = 1 only at
a due step whose sample was not lost, AGE = (k − k_s) h with k_s the step the held sample carries,
Y = that sample; the head (the first 16 entries) is checked against the blocks and against a run
that writes no blocks.
"""

import math

import numpy as np
import pytest
from _drive import drive, ramp

from vfoadr.core import sensor_suite as sm
from vfoadr.core.measured import AGE, FRESH, N_MEASURED, ON, RAW_CHANNELS, RAW_SIZE, Y, raw_block
from vfoadr.sensors import ImuChannel, SensorChannel, SensorSuite, suite

H = 1e-3
#: channel → (first entry of the true state it reads, number of axes)
READS = {"position": (0, 3), "attitude": (3, 3), "depth": (2, 1), "dvl": (6, 3), "gyro": (9, 3)}


def block(m, name):
    b = raw_block(name)
    return m[:, b + ON], m[:, b + FRESH], m[:, b + AGE], m[:, b + Y : b + Y + 6]


def check_rule(m, name, every, delay, p_drop, n):
    """The block of one channel against the rule; returns the FRESH flags."""
    on, fresh, age, y = block(m, name)
    first, nax = READS[name]
    k = np.arange(n)
    np.testing.assert_array_equal(on, 1.0)
    due = k % every == 0
    assert fresh[0] == 1.0  # the first sample is never lost
    assert not np.any((fresh == 1.0) & ~due)  # nothing arrives between due steps
    lost = due & (fresh == 0.0)
    if p_drop == 0.0:
        assert not lost.any()
    else:
        frac = lost[1:].sum() / due[1:].sum()
        assert abs(frac - p_drop) < 4 * math.sqrt(p_drop * (1 - p_drop) / due[1:].sum())
    # the held sample is the true state of k_s = (last arrival) − delay (the initial one before 0)
    arrivals = np.flatnonzero(fresh == 1.0)
    last = arrivals[np.searchsorted(arrivals, k, side="right") - 1]
    k_s = last - delay
    ramp_of = np.maximum(k_s, 0)
    expect = 100.0 * np.arange(first, first + nax)[None, :] + ramp_of[:, None]
    np.testing.assert_array_equal(y[:, :nax], expect)
    np.testing.assert_array_equal(y[:, nax:], 0.0)
    np.testing.assert_allclose(age, (k - k_s) * H, rtol=0, atol=1e-12)
    return fresh


@pytest.mark.parametrize("name", list(READS))
@pytest.mark.parametrize(
    ("every", "delay", "p_drop"), [(1, 0, 0.0), (7, 0, 0.0), (5, 3, 0.0), (4, 11, 0.3)]
)
def test_each_channels_block_follows_its_own_rate_latency_and_dropouts(name, every, delay, p_drop):
    n = 4000 if p_drop else 200
    s = SensorSuite(h=H, seed=3, **{name: SensorChannel(every=every, delay=delay, dropout=p_drop)})
    m = drive(s, ramp(n))
    check_rule(m, name, every, delay, p_drop, n)
    # the other channels' blocks stay 0 (off)
    for other in RAW_CHANNELS:
        if other != name:
            b = raw_block(other)
            np.testing.assert_array_equal(m[:, b : b + RAW_SIZE], 0.0)


def test_all_channels_at_their_own_rates_and_the_head_flags_they_give():
    rates = {
        "position": (1000, 200, 0.1),
        "attitude": (10, 0, 0.0),
        "depth": (100, 0, 0.0),
        "dvl": (200, 5, 0.2),
        "gyro": (10, 0, 0.0),
    }
    s = SensorSuite(
        h=H,
        seed=8,
        **{c: SensorChannel(every=e, delay=d, dropout=p) for c, (e, d, p) in rates.items()},
    )
    n = 6000
    m = drive(s, ramp(n))
    fresh = {c: check_rule(m, c, *rates[c], n) for c in rates}
    ages = {c: block(m, c)[2] for c in rates}
    # the head: eta[12] any η channel fresh, eta[13] the oldest η age, eta[14] any ν channel fresh
    eta_fresh = (fresh["position"] + fresh["attitude"] + fresh["depth"]) > 0
    np.testing.assert_array_equal(m[:, 12], eta_fresh.astype(float))
    oldest = np.maximum(np.maximum(ages["position"], ages["attitude"]), ages["depth"])
    np.testing.assert_array_equal(m[:, 13], oldest)
    np.testing.assert_array_equal(m[:, 14], ((fresh["dvl"] + fresh["gyro"]) > 0).astype(float))
    # the head's η and ν are the blocks' held samples (depth replacing the position's z)
    np.testing.assert_array_equal(m[:, 0:2], block(m, "position")[3][:, 0:2])
    np.testing.assert_array_equal(m[:, 2], block(m, "depth")[3][:, 0])
    np.testing.assert_array_equal(m[:, 3:6], block(m, "attitude")[3][:, 0:3])
    np.testing.assert_array_equal(m[:, 6:9], block(m, "dvl")[3][:, 0:3])
    np.testing.assert_array_equal(m[:, 9:12], block(m, "gyro")[3][:, 0:3])


def drive_head(s, xs):
    """The same run with a 16-entry measured vector (a face that passes only the head)."""
    P = sm.pack(s)
    ss = np.zeros(sm.STATE.size)
    sm.init(P, xs[0], ss)
    out = np.zeros((len(xs), 16))
    eta = np.zeros(16)
    for k, x in enumerate(xs):
        eta[6:12] = x[6:12]
        eta[12], eta[13], eta[14], eta[15] = 1.0, 0.0, 1.0, 0.0
        sm.measure(P, k, k * s.h, x, ss, eta)
        out[k] = eta
    return out


@pytest.mark.parametrize("name", ["mocap", "auv-nav", "mocap-imu"])
def test_the_blocks_leave_the_head_as_a_head_only_run_gives_it(name):
    xs = ramp(3000) * 1e-3
    s = suite(name, H, seed=4, wrap_yaw=True)
    full = drive(s, xs)
    np.testing.assert_array_equal(full[:, :16], drive_head(s, xs))
    assert full.shape[1] == N_MEASURED


def test_ideal_writes_no_block_and_wrapped_yaw_reaches_the_attitude_block():
    m = drive(suite("ideal", H), ramp(50))
    np.testing.assert_array_equal(m[:, 16:], 0.0)
    xs = np.zeros((20, 12))
    xs[:, 5] = 4.0
    s = SensorSuite(h=H, wrap_yaw=True, attitude=SensorChannel(every=3))
    m = drive(s, xs)
    np.testing.assert_allclose(block(m, "attitude")[3][:, 2], 4.0 - 2 * math.pi, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(m[:, 5], block(m, "attitude")[3][:, 2])


@pytest.mark.parametrize(
    ("every", "delay", "p_drop"), [(1, 0, 0.0), (4, 0, 0.0), (5, 7, 0.0), (3, 2, 0.25)]
)
def test_the_imu_block_follows_its_rate_latency_and_dropouts(every, delay, p_drop):
    n = 4000 if p_drop else 300
    s = SensorSuite(h=H, seed=2, imu=ImuChannel(every=every, delay=delay, dropout=p_drop))
    xs = np.zeros((n, 12))
    xs[:, 9] = 1e-3 * np.arange(n)  # p tells the step
    m = drive(s, xs)
    on, fresh, age, y = block(m, "imu")
    k = np.arange(n)
    np.testing.assert_array_equal(on, 1.0)
    due = k % every == 0
    assert fresh[0] == 1.0 and not np.any((fresh == 1.0) & ~due)
    lost = due & (fresh == 0.0)
    if p_drop:
        frac = lost[1:].sum() / due[1:].sum()
        assert abs(frac - p_drop) < 4 * math.sqrt(p_drop * (1 - p_drop) / due[1:].sum())
    else:
        assert not lost.any()
    arrivals = np.flatnonzero(fresh == 1.0)
    k_s = arrivals[np.searchsorted(arrivals, k, side="right") - 1] - delay
    # the rate is the mean over the step that ends at the sample's state (k_s − 1 → k_s)
    mean_p = 0.5e-3 * (np.maximum(k_s, 0) + np.maximum(k_s - 1, 0))
    np.testing.assert_allclose(y[:, 0], mean_p, rtol=0, atol=1e-15)
    np.testing.assert_allclose(age, (k - k_s) * H, rtol=0, atol=1e-12)
    # the IMU writes only its block: no ν in the head (0, never the true ν the loop handed in:
    # the IMU measures rates and specific force, a filter's input), η exact, no ν sample
    assert np.any(xs[:, 6:12] != 0.0)
    np.testing.assert_array_equal(m[:, 6:12], 0.0)
    np.testing.assert_array_equal(m[:, 12:16], np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)))
