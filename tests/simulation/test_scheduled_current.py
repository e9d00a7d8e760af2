"""The first-order current schedule of MSS SIMremus100 (:mod:`vfoadr.scheduled_current`)."""

import math

import numpy as np
import pytest

from vfoadr.errors import ParameterError
from vfoadr.scheduled_current import FirstOrderStep, ScheduledCurrent

MSS = ScheduledCurrent(
    0.5,
    math.radians(150),
    0.1,
    FirstOrderStep(800.0, 0.65, 0.05),
    FirstOrderStep(500.0, math.radians(160), 0.1),
)


def test_mss_discrete_recursion_samples_the_curve():
    # SIMremus100.m: Vc = exp(-h w) Vc + (1 - exp(-h w)) Vc_d for t > 800, Vc = 0.5 before
    h = 0.05
    Vc, beta = 0.5, math.radians(150)
    for i in range(int(1400 / h) + 1):
        t = i * h
        if i % 2000 == 0 or t in (500.0, 800.0):
            v, _ = MSS(t)
            assert math.hypot(v[0], v[1]) == pytest.approx(Vc, abs=2e-3)
            assert math.atan2(v[1], v[0]) == pytest.approx(beta, abs=3e-3)
            assert v[2] == 0.1
        # the MSS update of this step (its random walks left out)
        if t > 800:
            Vc = math.exp(-h * 0.05) * Vc + (1 - math.exp(-h * 0.05)) * 0.65
        if t > 500:
            beta = math.exp(-h * 0.1) * beta + (1 - math.exp(-h * 0.1)) * math.radians(160)


def test_acceleration_is_the_exact_derivative():
    for t in (100.0, 600.0, 801.0, 1000.0, 1399.0):
        _, a = MSS(t)
        e = 1e-5
        fd = (MSS(t + e)[0] - MSS(t - e)[0]) / (2 * e)
        np.testing.assert_allclose(a, fd, atol=1e-9)
    assert np.all(MSS(100.0)[1] == 0.0)


def test_bad_steps_are_refused():
    with pytest.raises(ParameterError, match="omega"):
        FirstOrderStep(1.0, 0.5, 0.0)
    with pytest.raises(ParameterError, match="t_switch"):
        FirstOrderStep(-1.0, 0.5, 0.1)
    with pytest.raises(ParameterError, match="speed"):
        ScheduledCurrent(float("nan"))
