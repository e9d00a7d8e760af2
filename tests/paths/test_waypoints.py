"""Waypoint routes as two level surfaces with rounded kinks (:func:`vfoadr.paths.waypoint_path`)."""

import numpy as np
import pytest

from vfoadr.errors import PathError
from vfoadr.paths import check_point, waypoint_path

MSS = (
    [0.0, -20.0, -100.0, 0.0, 200.0, 200.0, 400.0],
    [0.0, 200.0, 600.0, 950.0, 1300.0, 1800.0, 2200.0],
    [0.0, 10.0, 100.0, 100.0, 50.0, 50.0, 50.0],
)


def _on_path(path, axis, t):
    # the point of the path at coordinate `axis` = t: solve s1 = s2 = 0 for the other two
    # (each surface is linear in one of them with unit coefficient, see the module docstring)
    p = np.zeros(3)
    p[axis] = t
    s, _, _ = path.evaluate(p)
    q = p.copy()
    a, b = (axis + 1) % 3, (axis + 2) % 3
    q[a] = s[0]  # s1 = -p_a + a(t) at p_a = 0
    q[b] = s[1]
    return q


def test_tiny_radius_gives_the_piecewise_linear_interpolant():
    path = waypoint_path(*MSS, radius=1e-6)
    x, y, z = (np.array(c) for c in MSS)
    for yy in np.linspace(-100.0, 2400.0, 57):
        q = _on_path(path, 1, yy)
        # np.interp holds the end values: compare inside, and the end slopes outside
        if 0.0 <= yy <= 2200.0:
            assert q[0] == pytest.approx(np.interp(yy, y, x), abs=1e-5)
            assert q[2] == pytest.approx(np.interp(yy, y, z), abs=1e-5)
    q = _on_path(path, 1, 2300.0)
    assert q[0] == pytest.approx(400.0 + 100.0 * (200.0 / 400.0), abs=1e-5)
    q = _on_path(path, 1, -100.0)
    assert q[0] == pytest.approx(0.0 + (-100.0) * (-20.0 / 200.0), abs=1e-5)


def test_rounded_kinks_miss_each_waypoint_by_half_the_slope_change_times_r():
    r = 30.0
    path = waypoint_path(*MSS, radius=r)
    x, y, z = (np.array(c) for c in MSS)
    mx, mz = np.diff(x) / np.diff(y), np.diff(z) / np.diff(y)
    s, _, _ = path.evaluate(np.array([x[0], y[0], z[0]]))
    np.testing.assert_allclose(s, 0.0, atol=1e-9)  # through the first waypoint
    for i in range(1, 6):
        q = _on_path(path, 1, y[i])
        # the miss at a kink: about Δm r / 2, to the inside of the turn (a little less, by the
        # anchoring at the first waypoint of order Δm r² / 4 |y_i − y_0|)
        for miss, dm in ((q[0] - x[i], mx[i] - mx[i - 1]), (q[2] - z[i], mz[i] - mz[i - 1])):
            if dm == 0.0:
                assert abs(miss) < 0.5
                continue
            assert 0.75 <= miss / (dm * r / 2) <= 1.0 + 0.5 / abs(dm * r / 2)
    # away from the kinks the slopes are the segments' (the derivative of the surfaces)
    for i in range(6):
        ym = 0.5 * (y[i] + y[i + 1])
        _, grad, _ = path.evaluate(_on_path(path, 1, ym))
        # y is the monotone axis: s1 = -z + g(y), s2 = -x + f(y)
        assert grad[0][1] == pytest.approx(mz[i], abs=0.02)
        assert grad[1][1] == pytest.approx(mx[i], abs=0.02)


def test_the_tangent_follows_the_waypoints_and_never_vanishes():
    path = waypoint_path(*MSS, radius=30.0)
    for yy in np.linspace(0.0, 2200.0, 23):
        q = _on_path(path, 1, yy)
        _, grad, _ = path.evaluate(q)
        t = path.sigma * np.cross(grad[0], grad[1])
        assert t[1] >= 1.0 - 1e-12  # (a', 1, b') up to the y-increasing order
        check_point(path, q)
    # reversed order: the same curve, travelled the other way
    back = waypoint_path(*(c[::-1] for c in MSS), radius=30.0)
    assert back.sigma == -path.sigma
    # a route monotone only in x picks x
    px = waypoint_path([0.0, 10.0, 20.0], [0.0, 5.0, 0.0], [1.0, 1.0, 2.0], radius=2.0)
    assert px.s1_text.startswith("-y + ") and px.s2_text.startswith("-z + ")


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (([0, 1, 0], [0, 1, 0], [0, 1, 0]), "no coordinate is strictly monotone"),
        (([0, 1, 1], [0, 1, 1], [0, 0, 0]), "no coordinate is strictly monotone"),
        (([0], [0], [0]), "at least two waypoints"),
        (([0, 1], [0, 1, 2], [0, 1]), "one length"),
        (([0, float("nan")], [0, 1], [0, 1]), "finite"),
    ],
)
def test_bad_routes_are_refused_with_one_line(args, match):
    with pytest.raises(PathError, match=match) as err:
        waypoint_path(*args)
    assert "\n" not in str(err.value)


def test_bad_radius_is_refused():
    with pytest.raises(PathError, match="radius"):
        waypoint_path(*MSS, radius=0.0)
