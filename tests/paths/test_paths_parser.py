"""The safe expression parser: what it accepts and what it refuses, with useful messages."""

from __future__ import annotations

import numpy as np
import pytest

from vfoadr.errors import PathError
from vfoadr.paths import ALLOWED_FUNCTIONS, ExpressionPath

REJECTED = [
    ("__import__('os')", "__import__"),
    ("x.__class__", "__class__"),
    ("(lambda: 1)()", "lambda"),
    ("[x for x in y]", "[x for x in y]"),
    ("foo(x)", "foo"),
    ("unknown + x", "unknown"),
    ('"abc"', "abc"),
    ("x[0]", "x[0]"),
    ("math.sin(x)", "math.sin"),
    ("sin(x, y)", "sin"),
    ("sin(x=1)", "x=1"),
    ("sin(*x)", "*x"),
    ("x ^ 2", "^"),
    ("x % 2", "%"),
    ("x if y else z", "x if y else z"),
    ("x < y", "x < y"),
    ("x and y", "x and y"),
    ("_secret + x", "_secret"),
    ("x(1)", "'x'"),
    ("sin + x", "sin"),
    ("True * x", "True"),
    ("1j * x", "1j"),
    ("1e999 * x", "1e999"),
    ("(x, y)", "(x, y)"),
    ("{x: 1}", "{x: 1}"),
    ("f'{x}'", "f-string"),
    ("(y := x)", "y := x"),
]


@pytest.mark.parametrize(("text", "token"), REJECTED)
@pytest.mark.parametrize("surface", ["s1", "s2"])
def test_rejected_expression_names_surface_and_token(surface: str, text: str, token: str) -> None:
    s1, s2 = (text, "y") if surface == "s1" else ("x", text)
    with pytest.raises(PathError) as info:
        ExpressionPath(s1, s2)
    message = str(info.value)
    assert message.startswith(f"{surface}: ")
    assert token in message
    # The message says what is allowed, so the user can fix the expression.
    assert "allowed" in message and "sin" in message


@pytest.mark.parametrize("text", ["x +* 2", "sin(x", "x y", "", "   "])
def test_invalid_syntax_is_a_path_error(text: str) -> None:
    with pytest.raises(PathError) as info:
        ExpressionPath("x", text)
    message = str(info.value)
    assert message.startswith("s2: ")
    assert ("syntax" in message and repr(text.strip()) in message) or "empty" in message


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("3 + pi", "does not depend"),
        ("1/0 * x", "infinite"),
        ("sqrt(-1) * x", "non-real"),
        ("+".join(["x"] * 2000), "nested"),
        ("x" * 6000, "longer"),
    ],
)
def test_degenerate_expressions_are_refused(text: str, problem: str) -> None:
    with pytest.raises(PathError, match=problem):
        ExpressionPath(text, "y")


def test_non_string_expression_is_refused() -> None:
    with pytest.raises(PathError, match="s1: the expression must be a string"):
        ExpressionPath(3.0, "y")  # type: ignore[arg-type]


def test_accepts_paper_helix_and_parameters() -> None:
    plain = ExpressionPath("-x + sin(4*z)", "-y + cos(4*z)")
    with_params = ExpressionPath("-x + sin(k*z)", "-y + cos(k*z)", params={"k": 4})
    p = np.array([0.3, -0.2, 0.45])
    for a, b in zip(plain.evaluate(p), with_params.evaluate(p), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-15, atol=1e-15)
    assert dict(with_params.params) == {"k": 4.0}
    assert isinstance(with_params.params["k"], float)


def test_accepts_every_allowed_function_and_constants() -> None:
    calls = " + ".join(
        f"{name}(0.3*x, 2 + y)" if name == "atan2" else f"{name}(0.1*x + 0.2)"
        for name in ALLOWED_FUNCTIONS
    )
    path = ExpressionPath(f"{calls} + pi*e*z - +x ** 2 / 3", "y")
    s, grad, hess = path.evaluate([0.5, 0.25, -1.0])
    assert np.all(np.isfinite(s)) and np.all(np.isfinite(grad)) and np.all(np.isfinite(hess))
    assert set(ALLOWED_FUNCTIONS) == {
        "sin", "cos", "tan", "asin", "acos", "atan", "atan2",
        "sinh", "cosh", "tanh", "exp", "log", "sqrt", "abs",
    }  # fmt: skip


def test_huge_integer_power_is_folded_not_expanded() -> None:
    # 9**9**9 as an exact integer would have ~370 million digits; it must not be built.
    path = ExpressionPath("9**9**9 * x + y", "z")
    assert path.sympy_expressions[0].free_symbols


@pytest.mark.parametrize(
    ("params", "problem"),
    [
        ({"x": 1.0}, "clashes"),
        ({"sin": 1.0}, "clashes"),
        ({"pi": 1.0}, "clashes"),
        ({"_k": 1.0}, "must not start with '_'"),
        ({"2k": 1.0}, "not a valid identifier"),
        ({"lambda": 1.0}, "not a valid identifier"),
        ({"k": float("nan")}, "finite"),
        ({"k": float("inf")}, "finite"),
        ({"k": "4"}, "real number"),
        ({"k": True}, "real number"),
        ({"k": 1j}, "real number"),
    ],
)
def test_invalid_parameters_are_refused(params: dict[str, object], problem: str) -> None:
    with pytest.raises(PathError, match=problem):
        ExpressionPath("k*x", "y", params=params)  # type: ignore[arg-type]


def test_params_must_be_a_mapping() -> None:
    with pytest.raises(PathError, match="mapping"):
        ExpressionPath("x", "y", params=[("k", 1.0)])  # type: ignore[arg-type]


def test_undefined_point_raises_path_error_in_evaluate_and_nan_in_many() -> None:
    path = ExpressionPath("sqrt(x) - 1", "log(y)")
    with pytest.raises(PathError, match="cannot be evaluated"):
        path.evaluate([-1.0, 1.0, 0.0])
    with pytest.raises(PathError, match="cannot be evaluated"):
        path.evaluate([1.0, 0.0, 0.0])
    s, _, _ = path.evaluate_many([[-1.0, 1.0, 0.0], [4.0, 1.0, 0.0]])
    assert np.isnan(s[0, 0]) and s[1, 0] == 1.0


@pytest.mark.parametrize("p", [[1.0, 2.0], [[1.0, 2.0, 3.0]], "abc", None])
def test_evaluate_rejects_malformed_points(p: object) -> None:
    path = ExpressionPath("x", "y")
    with pytest.raises(PathError):
        path.evaluate(p)  # type: ignore[arg-type]


def test_abs_has_zero_second_derivative_away_from_kink() -> None:
    path = ExpressionPath("abs(x) + z", "y")
    _, grad, hess = path.evaluate([-2.0, 0.0, 0.0])
    assert grad[0, 0] == -1.0
    np.testing.assert_array_equal(hess, 0.0)


def test_sigma_and_name_are_validated() -> None:
    assert ExpressionPath("x", "y", sigma=-1).sigma == -1
    with pytest.raises(PathError, match="sigma"):
        ExpressionPath("x", "y", sigma=2)
    with pytest.raises(PathError, match="name"):
        ExpressionPath("x", "y", name="")
