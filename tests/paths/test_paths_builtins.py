"""Built-in paths: orientation, parameter validation and the catalogue."""

from __future__ import annotations

import numpy as np
import pytest

from vfoadr.errors import PathError
from vfoadr.paths import ExpressionPath, builtin_paths, circle, get_path, helix, line


@pytest.mark.parametrize(
    "direction", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1), (-2.0, 0.5, 3.0), (0, -1e-3, 0)]
)
def test_line_tangent_points_along_direction(direction: tuple[float, ...]) -> None:
    path = line(point=(0.5, -1.0, 2.0), direction=direction)
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    for p in np.random.default_rng(3).uniform(-5, 5, size=(4, 3)):
        np.testing.assert_allclose(path.tangent(p), d, atol=1e-15)
        _, grad, _ = path.evaluate(p)
        np.testing.assert_allclose(grad @ grad.T, np.eye(2), atol=1e-15)
        np.testing.assert_allclose(grad @ d, 0.0, atol=1e-15)
    np.testing.assert_allclose(path.evaluate([0.5, -1.0, 2.0])[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(line(direction=direction, sigma=-1).tangent([0, 0, 0]), -d)


def test_line_normals_are_deterministic() -> None:
    a = line(direction=(1.0, 2.0, 3.0)).evaluate([0.0, 0.0, 0.0])[1]
    b = line(direction=(2.0, 4.0, 6.0)).evaluate([0.0, 0.0, 0.0])[1]
    np.testing.assert_array_equal(a, b)
    # Direction x: the normals are the y and z axes.
    np.testing.assert_allclose(line().evaluate([0, 0, 0])[1], [[0, 1, 0], [0, 0, 1]], atol=0)


def test_circle_orientation_and_gradient_scale() -> None:
    path = circle(radius=3.0, depth=-1.0, center=(2.0, 1.0))
    on = [5.0, 1.0, -1.0]
    np.testing.assert_allclose(path.tangent(on), [0.0, -1.0, 0.0], atol=1e-15)
    _, grad, _ = path.evaluate(on)
    assert np.linalg.norm(grad[0]) == pytest.approx(1.0, abs=1e-15)


def test_helix_parameter_and_name() -> None:
    path = helix(k=2.0)
    assert path.name == "helix" and dict(path.params) == {"k": 2.0}
    np.testing.assert_allclose(path.evaluate([np.sin(1.0), np.cos(1.0), 0.5])[0], 0.0, atol=1e-15)


@pytest.mark.parametrize(
    ("factory", "kwargs", "parameter"),
    [
        (circle, {"radius": 0.0}, "radius"),
        (circle, {"radius": -2.0}, "radius"),
        (circle, {"radius": float("nan")}, "radius"),
        (circle, {"depth": float("inf")}, "depth"),
        (circle, {"center": (0.0,)}, "center"),
        (circle, {"center": (0.0, "a")}, "center[1]"),
        (line, {"direction": (0.0, 0.0, 0.0)}, "direction"),
        (line, {"direction": (1.0, float("nan"), 0.0)}, "direction[1]"),
        (line, {"point": (0.0, 0.0)}, "point"),
        (line, {"point": "abc"}, "point"),
        (helix, {"k": float("inf")}, "k"),
        (helix, {"k": "4"}, "k"),
        (helix, {"sigma": 0}, "sigma"),
    ],
)
def test_invalid_builtin_parameters(factory, kwargs: dict[str, object], parameter: str) -> None:
    with pytest.raises(PathError, match=parameter.replace("[", r"\[")):
        factory(**kwargs)


def test_catalogue() -> None:
    assert builtin_paths() == ("circle", "helix", "line")
    for name in builtin_paths():
        path = get_path(name)
        assert isinstance(path, ExpressionPath) and path.name == name
        assert path.sympy_expressions is not None
    assert get_path("circle", radius=2.0).params["R"] == 2.0


def test_catalogue_errors() -> None:
    with pytest.raises(PathError, match="circle, helix, line"):
        get_path("spiral")
    with pytest.raises(PathError, match=r"unknown parameter.*radius.*accepted: k, sigma"):
        get_path("helix", radius=1.0)
