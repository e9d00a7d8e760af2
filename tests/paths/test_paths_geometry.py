"""Tangent, projection, distance and tracing on paths with known geometry."""

from __future__ import annotations

import numpy as np
import pytest

from vfoadr.errors import PathError
from vfoadr.paths import ExpressionPath, helix

RNG = np.random.default_rng(7)
R, DEPTH, CX, CY = 5.0, 2.0, 1.0, -0.5  # the circle_path fixture


def helix_point(t: float, k: float = 4.0) -> np.ndarray:
    return np.array([np.sin(k * t), np.cos(k * t), t])


def test_helix_tangent_is_unit_and_orthogonal_to_gradients(helix_path: ExpressionPath) -> None:
    k = 4.0
    p = helix_point(0.0)
    # w = (-1, 0, k) x (0, -1, 0) = (k, 0, 1) at z = 0.
    np.testing.assert_allclose(helix_path.tangent(p), np.array([k, 0.0, 1.0]) / np.hypot(k, 1))
    for q in RNG.uniform(-1, 1, size=(5, 3)):
        t = helix_path.tangent(q)
        _, grad, _ = helix_path.evaluate(q)
        assert abs(np.linalg.norm(t) - 1.0) < 1e-15
        np.testing.assert_allclose(grad @ t, 0.0, atol=1e-14)


def test_sigma_reverses_tangent() -> None:
    p = [0.2, 0.3, 0.1]
    np.testing.assert_allclose(helix(sigma=-1).tangent(p), -helix().tangent(p), atol=0)


def test_tangent_undefined_on_circle_axis(circle_path: ExpressionPath) -> None:
    with pytest.raises(PathError, match="tangent is undefined"):
        circle_path.tangent([CX, CY, 0.0])


def test_circle_distance_is_analytic(circle_path: ExpressionPath) -> None:
    n = 40
    rho = RNG.uniform(0.4 * R, 1.8 * R, n)
    phi = RNG.uniform(-np.pi, np.pi, n)
    dz = RNG.uniform(-3.0, 3.0, n)
    points = np.stack([CX + rho * np.cos(phi), CY + rho * np.sin(phi), DEPTH + dz], axis=1)
    expected = np.hypot(rho - R, dz)
    np.testing.assert_allclose(circle_path.distance_many(points), expected, rtol=0, atol=1e-10)
    feet = circle_path.project_many(points)
    s, _, _ = circle_path.evaluate_many(feet)
    assert np.max(np.abs(s)) < 1e-10
    # The foot lies on the same meridian as the point.
    np.testing.assert_allclose(np.arctan2(feet[:, 1] - CY, feet[:, 0] - CX), phi, atol=1e-10)
    assert circle_path.distance(points[0]) == pytest.approx(expected[0], abs=1e-10)


def test_line_distance_is_analytic(line_path: ExpressionPath) -> None:
    p0 = np.array([1.0, 2.0, -1.0])
    d = np.array([2.0, -1.0, 0.5]) / np.linalg.norm([2.0, -1.0, 0.5])
    points = p0 + RNG.uniform(-20.0, 20.0, size=(30, 3))
    expected = np.linalg.norm(np.cross(points - p0, d), axis=1)
    np.testing.assert_allclose(line_path.distance_many(points), expected, rtol=0, atol=1e-10)
    feet = line_path.project_many(points)
    s, _, _ = line_path.evaluate_many(feet)
    assert np.max(np.abs(s)) < 1e-10
    np.testing.assert_allclose(np.cross(feet - p0, d), 0.0, atol=1e-10)


def test_helix_points_on_curve_have_zero_distance(helix_path: ExpressionPath) -> None:
    points = np.array([helix_point(t) for t in np.linspace(-2.0, 2.0, 21)])
    assert np.max(helix_path.distance_many(points)) < 1e-12
    np.testing.assert_allclose(helix_path.project_many(points), points, atol=1e-12)


def test_helix_point_displaced_along_a_normal(helix_path: ExpressionPath) -> None:
    for t in np.linspace(-1.5, 1.5, 7):
        on_curve = helix_point(t)
        _, grad, _ = helix_path.evaluate(on_curve)
        tangent = helix_path.tangent(on_curve)
        normals = [grad[0] / np.linalg.norm(grad[0]), grad[1] / np.linalg.norm(grad[1])]
        random = RNG.normal(size=3)
        normals.append(random - (random @ tangent) * tangent)
        for normal in normals:
            normal = normal / np.linalg.norm(normal)
            for sign in (1.0, -1.0):
                displaced = on_curve + sign * 0.05 * normal
                assert helix_path.distance(displaced) == pytest.approx(0.05, abs=1e-6)
                np.testing.assert_allclose(helix_path.project(displaced), on_curve, atol=1e-6)


def test_project_many_equals_project(helix_path: ExpressionPath) -> None:
    points = np.array([helix_point(t) for t in (0.1, 0.7, -0.4)]) + RNG.normal(0, 0.1, (3, 3))
    many = helix_path.project_many(points)
    for p, q in zip(points, many, strict=True):
        np.testing.assert_allclose(helix_path.project(p), q, atol=1e-12)


def test_projection_from_the_circle_axis_fails(circle_path: ExpressionPath) -> None:
    with pytest.raises(PathError, match="cannot project"):
        circle_path.project([CX, CY, DEPTH + 1.0])


def test_projection_needs_enough_iterations(helix_path: ExpressionPath) -> None:
    with pytest.raises(PathError, match="did not converge"):
        helix_path.project([0.5, 0.5, 0.3], max_iter=1)


def test_circle_trace_stays_on_circle_with_right_arc_length(circle_path: ExpressionPath) -> None:
    length = 0.5 * np.pi * R
    points = circle_path.trace([CX + R + 1.0, CY, DEPTH + 0.3], length, step=0.01)
    assert points.shape == (787, 3)  # ceil(785.4) steps + the start
    np.testing.assert_allclose(points[0], [CX + R, CY, DEPTH], atol=1e-12)
    np.testing.assert_allclose(np.hypot(points[:, 0] - CX, points[:, 1] - CY), R, atol=1e-10)
    np.testing.assert_allclose(points[:, 2], DEPTH, atol=1e-12)
    # A quarter turn; with sigma = +1 the tangent at (cx + R, cy) is -y.
    np.testing.assert_allclose(points[-1], [CX, CY - R, DEPTH], atol=1e-8)
    spacing = np.linalg.norm(np.diff(points, axis=0), axis=1)
    chord = 2 * R * np.sin(length / (len(points) - 1) / (2 * R))
    np.testing.assert_allclose(spacing, chord, rtol=1e-8)


def test_helix_trace_stays_on_curve(helix_path: ExpressionPath) -> None:
    length = 3.0
    points = helix_path.trace(helix_point(0.0), length, step=0.02)
    s, _, _ = helix_path.evaluate_many(points)
    assert np.max(np.abs(s)) < 1e-12
    # Arc length per unit depth is sqrt(1 + k²) = sqrt(17); sigma = +1 goes down (+z).
    assert points[-1, 2] == pytest.approx(length / np.sqrt(17.0), abs=1e-9)
    backwards = helix_path.trace(helix_point(0.0), -length, step=0.02)
    assert backwards[-1, 2] == pytest.approx(-length / np.sqrt(17.0), abs=1e-9)


def test_trace_of_zero_length_is_the_projected_start(circle_path: ExpressionPath) -> None:
    points = circle_path.trace([CX + 7.0, CY, DEPTH], 0.0)
    np.testing.assert_allclose(points, [[CX + R, CY, DEPTH]], atol=1e-12)


@pytest.mark.parametrize(("length", "step"), [(np.inf, 0.1), (1.0, 0.0), (1.0, -0.1)])
def test_trace_rejects_bad_arguments(
    circle_path: ExpressionPath, length: float, step: float
) -> None:
    with pytest.raises(PathError):
        circle_path.trace([CX + R, CY, DEPTH], length, step=step)


def test_distance_rejects_malformed_points(circle_path: ExpressionPath) -> None:
    with pytest.raises(PathError, match=r"shape \(N, 3\)"):
        circle_path.distance_many([1.0, 2.0, 3.0])
    with pytest.raises(PathError, match=r"shape \(3,\)"):
        circle_path.distance([1.0, 2.0])
    with pytest.raises(PathError, match="non-finite"):
        circle_path.project([np.nan, 0.0, 0.0])
