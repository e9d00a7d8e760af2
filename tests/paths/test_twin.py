"""The parametric twin: tracing against known parametrizations, projection, waypoints, bad input."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from vfoadr.errors import ParameterError, PathError
from vfoadr.paths import ExpressionPath, ParametricTwin, circle, helix, line, trace_twin

RNG = np.random.default_rng(11)
ROOT17 = math.sqrt(17.0)


def helix_at(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The paper helix x = sin 4z, y = cos 4z by arc length: λ = z = s / sqrt(17)."""
    lam = np.asarray(s) / ROOT17
    p = np.stack([np.sin(4 * lam), np.cos(4 * lam), lam], axis=-1)
    t = np.stack([4 * np.cos(4 * lam), -4 * np.sin(4 * lam), np.ones_like(lam)], axis=-1) / ROOT17
    return p, t


@pytest.fixture(scope="module")
def helix_twin() -> ParametricTwin:
    return trace_twin(helix(), [0.0, 1.0, 0.0], length=12.0, ds=0.02)


def test_traced_helix_matches_its_parametrization_at_and_between_knots(
    helix_twin: ParametricTwin,
) -> None:
    tw = helix_twin
    assert not tw.closed
    assert tw.length == pytest.approx(12.0, abs=1e-12)
    np.testing.assert_allclose(np.diff(tw.s), 0.02, atol=1e-12)
    p, t = helix_at(tw.s)
    np.testing.assert_allclose(tw.points, p, rtol=0, atol=1e-6)
    np.testing.assert_allclose(tw.tangents, t, rtol=0, atol=1e-6)
    # between the knots, after the Hermite fit (ds = 0.02)
    s = np.r_[RNG.uniform(0.0, tw.length, 2000), 0.5 * (tw.s[:-1] + tw.s[1:])]
    p, t = helix_at(s)
    np.testing.assert_allclose(tw.point(s), p, rtol=0, atol=1e-6)
    np.testing.assert_allclose(tw.tangent(s), t, rtol=0, atol=1e-6)
    # the knots lie on the curve: both surfaces vanish there
    values = np.array([helix().evaluate(q)[0] for q in tw.points[::50]])
    assert np.abs(values).max() < 1e-12


def test_scalar_and_array_evaluation_agree(helix_twin: ParametricTwin) -> None:
    s = np.array([[0.3, 1.7], [5.0, 11.9]])
    pts = helix_twin.point(s)
    assert pts.shape == (2, 2, 3)
    np.testing.assert_array_equal(pts[1, 0], helix_twin.point(5.0))
    assert helix_twin.tangent(0.3).shape == (3,)


def test_direction_and_hint_choose_the_orientation() -> None:
    path = helix()
    back = trace_twin(path, [0.0, 1.0, 0.0], length=1.0, ds=0.05, direction=-1)
    p, t = helix_at(-back.s)
    np.testing.assert_allclose(back.points, p, atol=1e-7)
    np.testing.assert_allclose(back.tangents, -t, atol=1e-7)
    hinted = trace_twin(path, [0.0, 1.0, 0.0], length=1.0, ds=0.05, hint=[0.0, 0.0, -1.0])
    np.testing.assert_allclose(hinted.points, back.points, atol=1e-15)
    forward = trace_twin(path, [0.0, 1.0, 0.0], length=1.0, ds=0.05, hint=[1.0, 0.0, 0.0])
    assert forward.points[-1, 2] > 0.2
    # sigma of the path is its direction of motion, and direction=+1 follows it
    flipped = trace_twin(helix(sigma=-1), [0.0, 1.0, 0.0], length=1.0, ds=0.05)
    np.testing.assert_allclose(flipped.points, back.points, atol=1e-15)


def test_circle_closes_with_its_circumference_and_wraps() -> None:
    radius = 5.0
    tw = trace_twin(circle(radius=radius, depth=2.0), [5.2, 0.3, 2.1], length=100.0, ds=0.1)
    assert tw.closed
    assert tw.length == pytest.approx(2 * math.pi * radius, abs=1e-6)
    np.testing.assert_array_equal(tw.points[-1], tw.points[0])
    assert np.diff(tw.s).min() > 0.025  # no sliver segment at the closure
    np.testing.assert_allclose(tw.point(tw.length + 1.0), tw.point(1.0), atol=1e-12)
    # start projected onto the circle: angle atan2(0.3, 5.2)
    angle0 = math.atan2(0.3, 5.2)
    np.testing.assert_allclose(
        tw.points[0], [radius * math.cos(angle0), radius * math.sin(angle0), 2.0], atol=1e-12
    )


def test_distance_on_a_circle_matches_the_closed_form() -> None:
    radius = 3.0
    tw = trace_twin(circle(radius=radius), [radius, 0.0, 0.0], length=50.0, ds=0.05)
    for p in RNG.normal(scale=3.0, size=(300, 3)):
        rho = math.hypot(p[0], p[1])
        if rho < 0.2:  # near the axis the nearest point is (almost) anywhere on the circle
            continue
        s_star, dist, q = tw.project(p)
        assert dist == pytest.approx(math.hypot(rho - radius, p[2]), abs=1e-8)
        assert dist == pytest.approx(float(np.linalg.norm(q - p)), abs=1e-12)
        np.testing.assert_array_equal(tw.point(s_star), q)
        np.testing.assert_allclose(q, [radius * p[0] / rho, radius * p[1] / rho, 0.0], atol=1e-6)


def test_windowed_projection_equals_global_with_a_right_guess_and_tracks(
    helix_twin: ParametricTwin,
) -> None:
    tw = helix_twin
    for s in RNG.uniform(0.5, 11.5, 20):
        p, _ = helix_at(s)
        p = p + RNG.normal(scale=0.1, size=3)
        s_g, d_g, _ = tw.project(p)
        s_w, d_w, _ = tw.project(p, s_guess=s_g + 0.03)
        assert s_w == pytest.approx(s_g, abs=1e-9)
        assert d_w == pytest.approx(d_g, abs=1e-12)
    # a point moving along the helix, 0.15 m off it radially
    s = np.linspace(0.2, 11.8, 600)
    lam = s / ROOT17
    P = np.c_[1.15 * np.sin(4 * lam), 1.15 * np.cos(4 * lam), lam]
    s_t, d_t = tw.track(P)
    direct = np.array([tw.project(p)[1] for p in P[::37]])
    np.testing.assert_allclose(d_t[::37], direct, atol=1e-12)
    assert np.all(np.diff(s_t) > 0.0)
    assert np.abs(d_t - 0.15).max() < 0.01  # radial offset, up to the helix's curvature effect


def test_bbox_stops_tracing_at_the_first_knot_outside() -> None:
    tw = trace_twin(helix(), [0.0, 1.0, 0.0], length=50.0, ds=0.05, bbox=([-2, -2, -1], [2, 2, 1]))
    assert tw.points[-1, 2] > 1.0
    assert np.all(tw.points[:-1, 2] <= 1.0)
    assert tw.length == pytest.approx(ROOT17, abs=0.06)


def test_line_twin_is_exact() -> None:
    d = np.array([2.0, -1.0, 0.5]) / np.linalg.norm([2.0, -1.0, 0.5])
    tw = trace_twin(line(point=(1.0, 2.0, -1.0), direction=d), [1, 2, -1], length=3.0, ds=0.5)
    s = np.linspace(-1.0, 4.0, 11)  # beyond the ends: the straight continuation
    np.testing.assert_allclose(tw.point(s), np.array([1.0, 2.0, -1.0]) + s[:, None] * d, atol=1e-12)


def polyline_distance(p: np.ndarray, way: np.ndarray) -> float:
    best = math.inf
    for a, b in itertools.pairwise(way):
        u = float(np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0))
        best = min(best, float(np.linalg.norm(p - a - u * (b - a))))
    return best


def test_waypoint_twin_distance_matches_brute_force() -> None:
    way = np.array([[0, 0, 0], [4, 0, 0], [4, 3, 1], [1, 3, 1], [1, 3, 1], [1, 0, 4]], dtype=float)
    tw = ParametricTwin.from_waypoints(way)
    distinct = np.delete(way, 4, axis=0)
    legs = np.linalg.norm(np.diff(distinct, axis=0), axis=1)
    assert tw.length == pytest.approx(legs.sum(), abs=1e-12)
    assert tw.table().shape == (2 * len(legs), 7)
    for p in RNG.uniform(-1, 5, size=(300, 3)):
        assert tw.project(p)[1] == pytest.approx(polyline_distance(p, distinct), abs=1e-12)
    # the legs are straight: their midpoints and directions
    s_mid = np.cumsum(legs) - 0.5 * legs
    np.testing.assert_allclose(tw.point(s_mid), 0.5 * (distinct[:-1] + distinct[1:]), atol=1e-14)
    np.testing.assert_allclose(
        tw.tangent(s_mid), np.diff(distinct, axis=0) / legs[:, None], atol=1e-14
    )


def test_closed_waypoint_twin_wraps() -> None:
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    tw = ParametricTwin.from_waypoints(square, closed=True)
    assert tw.closed
    assert tw.length == pytest.approx(4.0)
    np.testing.assert_allclose(tw.point(4.5), [0.5, 0.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(tw.point(-0.5), [0.0, 0.5, 0.0], atol=1e-14)
    for p in RNG.uniform(-0.5, 1.5, size=(100, 3)):
        assert tw.project(p)[1] == pytest.approx(
            polyline_distance(p, np.vstack([square, square[:1]])), abs=1e-12
        )


def test_bad_start_and_degenerate_paths_give_one_line_errors() -> None:
    cases = [
        (helix(), [np.nan, 0.0, 0.0], "start must be finite"),
        # no real curve at all: the projection cannot converge
        (ExpressionPath("x**2 + y**2 + 1", "z", name="empty"), [0.5, 0.5, 0.0], "converge"),
        # the gradients are collinear everywhere: ∇s₁ × ∇s₂ = 0
        (ExpressionPath("x", "2*x + y**2", name="flat"), [0.1, 0.0, 0.0], "collinear"),
        # on the circle's axis ∇s₁ = 0
        (circle(radius=2.0), [0.0, 0.0, 0.3], "gradient vanishes"),
    ]
    for path, start, match in cases:
        with pytest.raises(PathError, match=match) as info:
            trace_twin(path, start, length=1.0, ds=0.1)
        assert "\n" not in str(info.value)


def test_coarse_step_and_bad_arguments_are_refused() -> None:
    with pytest.raises(PathError, match="smaller ds"):
        trace_twin(circle(radius=0.5), [0.5, 0.0, 0.0], length=3.0, ds=0.3)
    with pytest.raises(ParameterError, match="direction"):
        trace_twin(helix(), [0, 1, 0], length=1.0, direction=2)
    with pytest.raises(ParameterError, match="direction or hint"):
        trace_twin(helix(), [0, 1, 0], length=1.0, direction=1, hint=[1, 0, 0])
    with pytest.raises(ParameterError, match="perpendicular"):
        trace_twin(helix(), [0, 1, 0], length=1.0, hint=[0, 1, 0])
    with pytest.raises(ParameterError, match="length"):
        trace_twin(helix(), [0, 1, 0], length=math.inf)
    with pytest.raises(ParameterError, match="ds"):
        trace_twin(helix(), [0, 1, 0], length=1.0, ds=-0.1)
    with pytest.raises(ParameterError, match="bbox"):
        trace_twin(helix(), [0, 1, 0], length=1.0, bbox=([0, 0, 0], [0, 1, 1]))


def test_invalid_twins_are_refused() -> None:
    with pytest.raises(ParameterError, match="at least two distinct"):
        ParametricTwin.from_waypoints([[1, 2, 3], [1, 2, 3]])
    with pytest.raises(ParameterError, match="finite"):
        ParametricTwin.from_waypoints([[0, 0, 0], [1, np.inf, 0]])
    t = np.tile([1.0, 0.0, 0.0], (3, 1))
    pts = np.c_[[0.0, 1.0, 2.0], np.zeros(3), np.zeros(3)]
    with pytest.raises(ParameterError, match="nondecreasing"):
        ParametricTwin(np.array([0.0, 2.0, 1.0]), pts, t)
    with pytest.raises(ParameterError, match="unit"):
        ParametricTwin(np.array([0.0, 1.0, 2.0]), pts, 2 * t)
    with pytest.raises(ParameterError, match="position"):
        ParametricTwin(
            np.array([0.0, 1.0, 1.0, 2.0]), np.vstack([pts, pts[:1]]), np.vstack([t, t[:1]])
        )
    with pytest.raises(ParameterError, match="repeat its first"):
        ParametricTwin(np.array([0.0, 1.0, 2.0]), pts, t, closed=True)
    tw = ParametricTwin(np.array([0.0, 1.0, 2.0]), pts, t)
    with pytest.raises(PathError, match="non-finite"):
        tw.project([np.nan, 0.0, 0.0])
    with pytest.raises(ParameterError, match="s_guess"):
        tw.project([0.0, 0.0, 0.0], window=1.0)
    with pytest.raises(ValueError, match="read-only"):
        tw.points[0, 0] = 5.0


def test_waypoint_twin_of_a_long_route_has_exact_corner_knots():
    # legs whose cumulative sums round (MSS's SIMremus100 route): corners share one arc length
    wp = np.column_stack(
        [
            [0.0, -20.0, -100.0, 0.0, 200.0, 200.0, 400.0],
            [0.0, 200.0, 600.0, 950.0, 1300.0, 1800.0, 2200.0],
            [0.0, 10.0, 100.0, 100.0, 50.0, 50.0, 50.0],
        ]
    )
    twin = ParametricTwin.from_waypoints(wp)
    assert np.all(np.diff(twin.s) >= 0.0)
    np.testing.assert_array_equal(twin.s[1:-1:2], twin.s[2::2])
    legs = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    assert twin.length == pytest.approx(legs.sum(), rel=1e-15)
