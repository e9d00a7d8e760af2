"""Paths typed as expression strings, differentiated symbolically with sympy.

The symbolic work (parsing, 24 derivatives, code generation) is done once per distinct
``(s1, s2, params)`` in a process and shared by every path built from the same text (an LRU
cache of :data:`CACHE_SIZE` entries); name and sigma are not part of it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from functools import cached_property, lru_cache
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from vfoadr.errors import PathError
from vfoadr.paths import _numeric_cache
from vfoadr.paths._base import FloatArray, Path, as_points

if TYPE_CHECKING:
    import sympy

__all__ = ["ExpressionPath"]

# Layout of the flat tuple the generated functions return: s (2), grad (2x3), hess (2x3x3).
_N_VALUES = 2 + 6 + 18

#: Distinct expression paths whose symbolic derivatives and generated functions are kept.
CACHE_SIZE = 128


def _derivatives(
    expression: sympy.Expr,
) -> tuple[tuple[sympy.Expr, ...], tuple[tuple[sympy.Expr, ...], ...]]:
    import sympy

    from vfoadr.paths._parser import SYMBOLS

    gradient = tuple(sympy.diff(expression, symbol) for symbol in SYMBOLS)
    hessian = tuple(
        tuple(_drop_distributions(sympy.diff(component, symbol)) for symbol in SYMBOLS)
        for component in gradient
    )
    return gradient, hessian


def _drop_distributions(expression: sympy.Expr) -> sympy.Expr:
    import sympy

    # d²|u|/du² = 2 DiracDelta(u): zero wherever the Hessian exists at all, and not printable as
    # code, so it is dropped (abs() is only smooth away from its kink anyway).
    return expression.replace(sympy.DiracDelta, lambda *args: sympy.Integer(0))


class _Compiled:
    """The symbolic derivatives and generated functions of one ``(s1, s2, params)``."""

    def __init__(self, s1: str, s2: str, params: dict[str, float]) -> None:
        import sympy

        from vfoadr.paths._parser import SYMBOLS, parse_surface

        self.expressions = (parse_surface(s1, "s1", params), parse_surface(s2, "s2", params))
        derivatives = [_derivatives(expression) for expression in self.expressions]
        self.gradients = tuple(gradient for gradient, _ in derivatives)
        self.hessians = tuple(hessian for _, hessian in derivatives)
        flat: list[sympy.Expr] = list(self.expressions)
        flat += [component for gradient in self.gradients for component in gradient]
        flat += [entry for hessian in self.hessians for row in hessian for entry in row]
        assert len(flat) == _N_VALUES
        self.flat = flat
        # math (not numpy) for the scalar function: on Python floats it is several times faster.
        self.scalar: Callable[..., list[float]] = sympy.lambdify(
            SYMBOLS, flat, modules="math", cse=True
        )

    @cached_property
    def vectorized(self) -> Callable[..., list[FloatArray | float]]:
        import sympy

        from vfoadr.paths._parser import SYMBOLS

        fn: Callable[..., list[FloatArray | float]] = sympy.lambdify(
            SYMBOLS, self.flat, modules="numpy", cse=True
        )
        return fn


@lru_cache(maxsize=CACHE_SIZE)
def _compiled(s1: str, s2: str, params: tuple[tuple[str, float], ...]) -> _Compiled:
    # (0.0 and -0.0 are one entry: sympy has no signed zero, they give the same expressions)
    return _Compiled(s1, s2, dict(params))


class ExpressionPath(Path):
    """A path whose surfaces are typed as expression strings.

    The strings are parsed safely (a whitelist over the Python syntax tree, see
    :data:`ALLOWED_FUNCTIONS`), named parameters are substituted as numbers, and the gradients and
    Hessians are derived symbolically. One generated function returns all 26 values (common
    subexpressions shared), which keeps :meth:`evaluate` at a few microseconds.

    Parameters
    ----------
    s1, s2 : str
        The two surfaces in ``x``, ``y``, ``z``, the parameter names, ``pi`` and ``e``, for
        example ``"-x + sin(k*z)"``. Allowed: numbers, unary ``+ -``, binary ``+ - * / **`` and
        calls of sin, cos, tan, asin, acos, atan, atan2, sinh, cosh, tanh, exp, log, sqrt, abs.
    params : mapping of str to float, optional
        Named parameters, finite real numbers.
    name : str, optional
        A short label.
    sigma : int, optional
        Direction of motion along the path, +1 or -1.

    Raises
    ------
    PathError
        If an expression is not allowed (the message names the surface, the offending token and
        what is allowed) or a parameter is invalid.

    Notes
    -----
    :meth:`evaluate` uses Python's ``math`` module and raises :class:`PathError` where the
    surfaces are undefined (``sqrt`` or ``log`` of a negative number, division by zero);
    :meth:`evaluate_many` uses numpy and returns NaN or inf there instead. The second derivative
    of ``abs`` (a Dirac delta at the kink) is taken as 0.

    Examples
    --------
    >>> path = ExpressionPath("-x + sin(k*z)", "-y + cos(k*z)", params={"k": 4.0}, name="helix")
    >>> s, grad, hess = path.evaluate([0.0, 1.0, 0.0])
    >>> s.tolist()
    [0.0, 0.0]
    """

    def __init__(
        self,
        s1: str,
        s2: str,
        params: Mapping[str, float] | None = None,
        name: str = "custom",
        sigma: int = 1,
    ) -> None:
        super().__init__(name, sigma)
        self.s1_text = s1
        self.s2_text = s2
        # a path built before (same texts and parameters) has its numeric functions on disk:
        # no sympy at all then; the symbolic forms are rebuilt only when asked for
        key = _numeric_cache.key_of(s1, s2, params)
        found = None if key is None else _numeric_cache.load(key)
        self._compiled: _Compiled | None = None
        if found is not None:
            self.params: Mapping[str, float] = MappingProxyType(
                {k: float(v) for k, v in (params or {}).items()}
            )
            self._scalar: Callable[..., list[float]] = found.scalar
            self._vectorized_fn: Callable[..., list[FloatArray | float]] | None = found.vectorized
            return
        from vfoadr.paths._parser import validate_params

        checked = validate_params(params)
        self.params = MappingProxyType(checked)
        compiled = self._build(checked)
        self._compiled = compiled
        self._scalar = compiled.scalar
        self._vectorized_fn = None
        if key is not None:
            _numeric_cache.save(key, compiled.scalar, compiled.vectorized)

    def _build(self, checked: dict[str, float]) -> _Compiled:
        key = tuple(sorted(checked.items()))
        s1, s2 = self.s1_text, self.s2_text
        if isinstance(s1, str) and isinstance(s2, str):
            return _compiled(s1, s2, key)
        return _Compiled(s1, s2, checked)  # not text: let the parser give its message

    @property
    def _symbolic(self) -> _Compiled:
        if self._compiled is None:
            self._compiled = self._build(dict(self.params))
        return self._compiled

    @property
    def has_expressions(self) -> bool:
        """True: the path has symbolic surfaces (its loop can be compiled)."""
        return True

    @property
    def _vectorized(self) -> Callable[..., list[FloatArray | float]]:
        if self._vectorized_fn is None:
            self._vectorized_fn = self._symbolic.vectorized
        return self._vectorized_fn

    @property
    def sympy_expressions(self) -> tuple[sympy.Expr, sympy.Expr]:
        """The surfaces ``(s1, s2)`` as sympy expressions in :data:`SYMBOLS`, params as numbers."""
        return self._symbolic.expressions

    @property
    def sympy_derivatives(
        self,
    ) -> tuple[tuple[tuple[sympy.Expr, ...], ...], tuple[tuple[tuple[sympy.Expr, ...], ...], ...]]:
        """The symbolic gradients and Hessians that :meth:`evaluate` computes.

        Returns
        -------
        gradients : tuple
            ``gradients[j][a]`` is ∂s_j/∂a for ``a`` in ``(x, y, z)``.
        hessians : tuple
            ``hessians[j][a][b]`` is ∂²s_j/∂a∂b.
        """
        c = self._symbolic
        return c.gradients, c.hessians

    def evaluate(self, p: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Evaluate both surfaces, their gradients and Hessians at one point.

        Parameters
        ----------
        p : array_like, shape (3,)
            The point ``(x, y, z)``.

        Returns
        -------
        s : ndarray, shape (2,)
            ``[s1(p), s2(p)]``.
        grad : ndarray, shape (2, 3)
            Row ``j`` is ∇s_j.
        hess : ndarray, shape (2, 3, 3)
            ``hess[j]`` is the Hessian of ``s_j``.

        Raises
        ------
        PathError
            If ``p`` is not a point of 3 numbers or the surfaces are undefined at ``p``.
        """
        try:
            x, y, z = np.asarray(p, dtype=float).tolist()
        except (TypeError, ValueError):
            raise PathError(
                f"path {self.name!r}: p must be a point of shape (3,), got {p!r}"
            ) from None
        try:
            values = np.array(self._scalar(x, y, z), dtype=float)
        except (ArithmeticError, ValueError, TypeError) as exc:
            raise PathError(
                f"path {self.name!r} cannot be evaluated at ({x:.6g}, {y:.6g}, {z:.6g}): {exc}"
            ) from None
        return values[:2], values[2:8].reshape(2, 3), values[8:].reshape(2, 3, 3)

    def evaluate_many(self, points: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Vectorized :meth:`evaluate` (numpy); NaN or inf where the surfaces are undefined.

        Parameters
        ----------
        points : array_like, shape (N, 3)
            The points, one per row.

        Returns
        -------
        s : ndarray, shape (N, 2)
            ``[s1, s2]`` at each point.
        grad : ndarray, shape (N, 2, 3)
            ``grad[i, j]`` is the gradient of ``s_j`` at point ``i``.
        hess : ndarray, shape (N, 2, 3, 3)
            ``hess[i, j]`` is the Hessian of ``s_j`` at point ``i``.
        """
        array = as_points(points)
        count = array.shape[0]
        table = np.empty((_N_VALUES, count))
        with np.errstate(all="ignore"):
            values = self._vectorized(array[:, 0], array[:, 1], array[:, 2])
            for i, value in enumerate(values):
                # Constant entries come back as scalars and broadcast here.
                table[i] = value
        table = np.ascontiguousarray(table.T)
        return (
            table[:, :2],
            table[:, 2:8].reshape(count, 2, 3),
            table[:, 8:].reshape(count, 2, 3, 3),
        )

    def __reduce__(self) -> tuple[type[ExpressionPath], tuple[object, ...]]:
        # The generated functions cannot be pickled; rebuilding from the text can (process pools).
        return (
            type(self),
            (self.s1_text, self.s2_text, dict(self.params), self.name, self.sigma),
        )

    def __repr__(self) -> str:
        return (
            f"ExpressionPath(s1={self.s1_text!r}, s2={self.s2_text!r}, "
            f"params={dict(self.params)!r}, name={self.name!r}, sigma={self.sigma})"
        )
