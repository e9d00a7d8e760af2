"""Shared paths for the path tests (built once per session: sympy differentiation takes time)."""

from __future__ import annotations

import pytest

from vfoadr.paths import ExpressionPath, circle, helix, line

# Every whitelisted function once, with parameters, on a domain where all are smooth.
CUSTOM_S1 = "sqrt(x**2 + y**2 + c) * tanh(z / L) + atan2(y, x + 3) + a*x**2*y"
CUSTOM_S2 = (
    "cosh(x / L) - exp(-z) + asin(y / 5) + acos(x / 9) + atan(z) + tan(0.1*x)"
    " + log(2 + sin(y)) + abs(z + 10) + cos(pi*x/e)"
)
CUSTOM_PARAMS = {"a": 0.7, "c": 1.5, "L": 2.0}


@pytest.fixture(scope="session")
def helix_path() -> ExpressionPath:
    return helix()


@pytest.fixture(scope="session")
def circle_path() -> ExpressionPath:
    return circle(radius=5.0, depth=2.0, center=(1.0, -0.5))


@pytest.fixture(scope="session")
def line_path() -> ExpressionPath:
    return line(point=(1.0, 2.0, -1.0), direction=(2.0, -1.0, 0.5))


@pytest.fixture(scope="session")
def custom_path() -> ExpressionPath:
    return ExpressionPath(CUSTOM_S1, CUSTOM_S2, params=CUSTOM_PARAMS, name="custom")
