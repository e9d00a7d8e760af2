"""Paths given by user Python functions for s, its gradient and its Hessian."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from vfoadr.errors import PathError
from vfoadr.paths._base import FloatArray, Path, as_point

__all__ = ["CallablePath"]

_SHAPES = {"s": (2,), "grad": (2, 3), "hess": (2, 3, 3)}


class CallablePath(Path):
    """A path given by three Python callables.

    The derivatives are the user's responsibility: they must be exact (hand-written or from
    automatic differentiation), never finite differences. A callable path has no symbolic form,
    so a compiled engine cannot use it.

    Parameters
    ----------
    s : callable
        ``s(p) -> array_like, shape (2,)``: the values ``[s1(p), s2(p)]``.
    grad : callable
        ``grad(p) -> array_like, shape (2, 3)``: row ``j`` is ∇s_j(p).
    hess : callable
        ``hess(p) -> array_like, shape (2, 3, 3)``: ``hess[j]`` is the Hessian of ``s_j``.
    name : str, optional
        A short label.
    sigma : int, optional
        Direction of motion along the path, +1 or -1.

    Raises
    ------
    PathError
        If an argument is not callable. Output shapes are checked on every call and, on the
        first call, the outputs must be finite and the Hessians symmetric.

    Notes
    -----
    Each callable receives a fresh float array of shape (3,). :meth:`evaluate_many` loops over
    :meth:`evaluate`.
    """

    def __init__(
        self,
        s: Callable[[FloatArray], ArrayLike],
        grad: Callable[[FloatArray], ArrayLike],
        hess: Callable[[FloatArray], ArrayLike],
        name: str = "callable",
        sigma: int = 1,
    ) -> None:
        super().__init__(name, sigma)
        for label, function in (("s", s), ("grad", grad), ("hess", hess)):
            if not callable(function):
                raise PathError(f"path {name!r}: {label} must be callable, got {function!r}")
        self._s = s
        self._grad = grad
        self._hess = hess
        self._first_call_checked = False

    def _output(
        self, label: str, function: Callable[[FloatArray], ArrayLike], p: FloatArray
    ) -> FloatArray:
        # The user's own exceptions propagate unchanged; only the conversion is ours.
        raw = function(p.copy())
        try:
            value = np.asarray(raw, dtype=float)
        except (TypeError, ValueError) as exc:
            raise PathError(
                f"path {self.name!r}: {label}(p) must return numbers of shape "
                f"{_SHAPES[label]}: {exc}"
            ) from None
        if value.shape != _SHAPES[label]:
            raise PathError(
                f"path {self.name!r}: {label}(p) must return shape {_SHAPES[label]}, "
                f"got shape {value.shape}"
            )
        return value

    def evaluate(self, p: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Call the three functions at one point and check what they return.

        Parameters
        ----------
        p : array_like, shape (3,)
            The point ``(x, y, z)``.

        Returns
        -------
        s : ndarray, shape (2,)
            ``[s1(p), s2(p)]``.
        grad : ndarray, shape (2, 3)
            Row ``j`` is the gradient of ``s_j`` at ``p``.
        hess : ndarray, shape (2, 3, 3)
            ``hess[j]`` is the Hessian of ``s_j`` at ``p``.

        Raises
        ------
        PathError
            If ``p`` is not a point or an output has the wrong shape (and, on the first call, if
            an output is not finite or a Hessian is not symmetric).
        """
        point = as_point(p)
        s = self._output("s", self._s, point)
        grad = self._output("grad", self._grad, point)
        hess = self._output("hess", self._hess, point)
        if not self._first_call_checked:
            self._check_first(point, s, grad, hess)
        return s, grad, hess

    def _check_first(
        self, p: FloatArray, s: FloatArray, grad: FloatArray, hess: FloatArray
    ) -> None:
        for label, value in (("s", s), ("grad", grad), ("hess", hess)):
            if not np.all(np.isfinite(value)):
                raise PathError(f"path {self.name!r}: {label}(p) is not finite at p = {p.tolist()}")
        asymmetry = np.max(np.abs(hess - np.swapaxes(hess, 1, 2)))
        if asymmetry > 1e-8 * (1.0 + np.max(np.abs(hess))):
            raise PathError(
                f"path {self.name!r}: hess(p) must return symmetric matrices, the asymmetry is "
                f"{asymmetry:.3g} at p = {p.tolist()}"
            )
        self._first_call_checked = True
