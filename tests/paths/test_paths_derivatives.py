"""Symbolic gradients and Hessians against hand-written ones and finite differences."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from vfoadr.paths import CallablePath, ExpressionPath, Path, circle, helix, line

RNG_SEED = 20240611


def helix_exact(p: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x, y, z = p
    s = np.array([-x + np.sin(k * z), -y + np.cos(k * z)])
    grad = np.array([[-1.0, 0.0, k * np.cos(k * z)], [0.0, -1.0, -k * np.sin(k * z)]])
    hess = np.zeros((2, 3, 3))
    hess[0, 2, 2] = -(k**2) * np.sin(k * z)
    hess[1, 2, 2] = -(k**2) * np.cos(k * z)
    return s, grad, hess


def pair_exact(p: np.ndarray, a: float, b: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s1 = a x² y + sin(x z), s2 = exp(b y) cos(z) + log(1 + x²), differentiated by hand."""
    x, y, z = p
    sxz, cxz = np.sin(x * z), np.cos(x * z)
    eby = np.exp(b * y)
    s = np.array([a * x**2 * y + sxz, eby * np.cos(z) + np.log(1 + x**2)])
    grad = np.array(
        [
            [2 * a * x * y + z * cxz, a * x**2, x * cxz],
            [2 * x / (1 + x**2), b * eby * np.cos(z), -eby * np.sin(z)],
        ]
    )
    h1 = np.array(
        [
            [2 * a * y - z**2 * sxz, 2 * a * x, cxz - x * z * sxz],
            [2 * a * x, 0.0, 0.0],
            [cxz - x * z * sxz, 0.0, -(x**2) * sxz],
        ]
    )
    h2 = np.array(
        [
            [2 * (1 - x**2) / (1 + x**2) ** 2, 0.0, 0.0],
            [0.0, b**2 * eby * np.cos(z), -b * eby * np.sin(z)],
            [0.0, -b * eby * np.sin(z), -eby * np.cos(z)],
        ]
    )
    return s, grad, np.stack([h1, h2])


def random_points(n: int, scale: float = 2.0, seed: int = RNG_SEED) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-scale, scale, size=(n, 3))


@pytest.mark.parametrize("k", [4.0, -1.3])
def test_helix_matches_hand_written_derivatives(k: float) -> None:
    path = helix(k=k)
    for p in random_points(25):
        for got, expected in zip(path.evaluate(p), helix_exact(p, k), strict=True):
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_nontrivial_pair_matches_hand_written_derivatives() -> None:
    a, b = 0.7, -1.9
    path = ExpressionPath(
        "a*x**2*y + sin(x*z)", "exp(b*y)*cos(z) + log(1 + x**2)", params={"a": a, "b": b}
    )
    for p in random_points(25):
        for got, expected in zip(path.evaluate(p), pair_exact(p, a, b), strict=True):
            np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def finite_difference(path: Path, p: np.ndarray, h: float = 1e-5) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of s (→ gradient) and of the gradient (→ Hessian)."""
    grad = np.empty((2, 3))
    hess = np.empty((2, 3, 3))
    for i in range(3):
        step = np.zeros(3)
        step[i] = h
        s_plus, g_plus, _ = path.evaluate(p + step)
        s_minus, g_minus, _ = path.evaluate(p - step)
        grad[:, i] = (s_plus - s_minus) / (2 * h)
        hess[:, :, i] = (g_plus - g_minus) / (2 * h)
    return grad, hess


@pytest.mark.parametrize("which", ["helix", "circle", "line", "custom"])
def test_derivatives_match_finite_differences(which: str, request: pytest.FixtureRequest) -> None:
    path = request.getfixturevalue(f"{which}_path")
    for p in random_points(10, scale=1.5):
        _, grad, hess = path.evaluate(p)
        fd_grad, fd_hess = finite_difference(path, p)
        scale_g = 1.0 + np.max(np.abs(grad))
        scale_h = 1.0 + np.max(np.abs(hess))
        np.testing.assert_allclose(grad, fd_grad, rtol=0, atol=1e-6 * scale_g)
        np.testing.assert_allclose(hess, fd_hess, rtol=0, atol=1e-6 * scale_h)


@pytest.mark.parametrize("which", ["helix", "circle", "line", "custom"])
def test_hessians_are_symmetric(which: str, request: pytest.FixtureRequest) -> None:
    path = request.getfixturevalue(f"{which}_path")
    _, _, hess = path.evaluate_many(random_points(20, scale=1.5))
    np.testing.assert_allclose(hess, np.swapaxes(hess, 2, 3), rtol=0, atol=1e-14)


@pytest.mark.parametrize("which", ["helix", "circle", "line", "custom"])
def test_evaluate_many_equals_loop(which: str, request: pytest.FixtureRequest) -> None:
    path = request.getfixturevalue(f"{which}_path")
    points = random_points(17, scale=1.5)
    s, grad, hess = path.evaluate_many(points)
    assert s.shape == (17, 2) and grad.shape == (17, 2, 3) and hess.shape == (17, 2, 3, 3)
    for i, p in enumerate(points):
        s_i, grad_i, hess_i = path.evaluate(p)
        np.testing.assert_allclose(s[i], s_i, rtol=1e-13, atol=1e-14)
        np.testing.assert_allclose(grad[i], grad_i, rtol=1e-13, atol=1e-14)
        np.testing.assert_allclose(hess[i], hess_i, rtol=1e-13, atol=1e-14)


def test_evaluate_many_of_no_points(helix_path: ExpressionPath) -> None:
    s, grad, hess = helix_path.evaluate_many(np.empty((0, 3)))
    assert s.shape == (0, 2) and grad.shape == (0, 2, 3) and hess.shape == (0, 2, 3, 3)


def test_evaluate_returns_fresh_arrays(helix_path: ExpressionPath) -> None:
    s_a, grad_a, _ = helix_path.evaluate([0.1, 0.2, 0.3])
    kept = grad_a.copy()
    helix_path.evaluate([1.0, -2.0, 0.7])
    np.testing.assert_array_equal(grad_a, kept)
    assert s_a.dtype == np.float64 and grad_a.shape == (2, 3)


def hand_written_helix(k: float) -> CallablePath:
    return CallablePath(
        lambda p: helix_exact(p, k)[0],
        lambda p: helix_exact(p, k)[1],
        lambda p: helix_exact(p, k)[2],
        name="helix-callable",
    )


def test_callable_helix_equals_expression_helix(helix_path: ExpressionPath) -> None:
    callable_path = hand_written_helix(4.0)
    points = random_points(12)
    for mine, theirs in zip(
        callable_path.evaluate_many(points), helix_path.evaluate_many(points), strict=True
    ):
        np.testing.assert_allclose(mine, theirs, rtol=1e-13, atol=1e-14)
    p = points[0]
    np.testing.assert_allclose(callable_path.tangent(p), helix_path.tangent(p), atol=1e-14)
    assert callable_path.sympy_expressions is None


def test_sympy_expressions_have_numbers_for_params(helix_path: ExpressionPath) -> None:
    import sympy

    from vfoadr.paths import SYMBOLS

    x, y, z = SYMBOLS
    s1, s2 = helix_path.sympy_expressions
    assert s1.free_symbols == {x, z} and s2.free_symbols == {y, z}
    gradients, hessians = helix_path.sympy_derivatives
    checks = [
        (s1, -x + sympy.sin(4 * z)),
        (s2, -y + sympy.cos(4 * z)),
        (gradients[0][2], 4 * sympy.cos(4 * z)),
        (hessians[1][2][2], -16 * sympy.cos(4 * z)),
    ]
    for value in (-0.7, 0.0, 0.4, 1.9):
        point = {x: 0.3, y: -1.1, z: value}
        for got, expected in checks:
            assert abs(float((got - expected).subs(point))) < 1e-14


def test_parameters_keep_full_double_precision() -> None:
    value = 0.7071067811865476
    path = ExpressionPath("k*x", "y", params={"k": value})
    _, grad, _ = path.evaluate([1.0, 0.0, 0.0])
    assert grad[0, 0] == value


def test_line_and_circle_are_exact() -> None:
    # Closed forms: the line's gradients are constant, the circle's s1 is a scaled paraboloid.
    path = circle(radius=2.0, depth=1.0, center=(0.5, 0.0))
    s, grad, hess = path.evaluate([2.5, 0.0, 1.0])
    np.testing.assert_allclose(s, [0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(grad, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], atol=1e-15)
    np.testing.assert_allclose(hess[0], np.diag([0.5, 0.5, 0.0]), atol=1e-15)
    _, grad_line, hess_line = line(direction=(0, 1, 1)).evaluate([3.0, -1.0, 2.0])
    np.testing.assert_allclose(grad_line @ grad_line.T, np.eye(2), atol=1e-15)
    np.testing.assert_array_equal(hess_line, 0.0)


def test_expression_path_pickles(custom_path: ExpressionPath) -> None:
    copy = pickle.loads(pickle.dumps(custom_path))
    p = np.array([0.2, -0.4, 0.9])
    for a, b in zip(copy.evaluate(p), custom_path.evaluate(p), strict=True):
        np.testing.assert_array_equal(a, b)
    assert repr(copy) == repr(custom_path)
