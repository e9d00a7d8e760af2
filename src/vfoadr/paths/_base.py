"""The abstract path: two level surfaces, their gradients and Hessians (paper (10)-(13))."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vfoadr.errors import PathError
from vfoadr.paths._geometry import project_points, tangent_at, trace_curve

if TYPE_CHECKING:
    import sympy

__all__ = ["Path", "as_point", "as_points"]

FloatArray = NDArray[np.float64]


def as_point(p: ArrayLike, what: str = "p") -> FloatArray:
    """Return ``p`` as a float array of shape (3,), or raise :class:`PathError`."""
    try:
        point = np.array(p, dtype=float)
    except (TypeError, ValueError):
        raise PathError(f"{what} must be a point of 3 numbers, got {p!r}") from None
    if point.shape != (3,):
        raise PathError(f"{what} must have shape (3,), got shape {point.shape}")
    return point


def as_points(points: ArrayLike, what: str = "P") -> FloatArray:
    """Return ``points`` as a float array of shape (N, 3), or raise :class:`PathError`."""
    try:
        array = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise PathError(f"{what} must be an array of points of shape (N, 3)") from None
    if array.ndim != 2 or array.shape[1] != 3:
        raise PathError(f"{what} must have shape (N, 3), got shape {array.shape}")
    return array


class Path(ABC):
    """A spatial path S_d = {p : s1(p) = s2(p) = 0} given by two level surfaces (paper (10)).

    Subclasses provide :meth:`evaluate` (and, where they can, a vectorized
    :meth:`evaluate_many`); the geometry built on it (tangent, projection, tracing) is shared.

    Parameters
    ----------
    name : str
        A short label for messages and plots.
    sigma : int
        Direction of motion along the path, +1 or -1 (paper (13)).

    Attributes
    ----------
    name : str
        The label.
    sigma : int
        +1 or -1; the tangent is ``sigma * w / |w|`` with ``w = grad s1 x grad s2``.
    end : (ndarray, ndarray) or None
        The goal of a path that ends (a waypoint route: its last waypoint) and the direction
        of its last leg; a run ends once it passes the plane through the goal normal to that
        direction (SPEC §6.2). None (default): the path goes on, the run to its horizon.
    """

    name: str
    sigma: int
    end: tuple[np.ndarray, np.ndarray] | None = None

    def __init__(self, name: str, sigma: int = 1) -> None:
        if not isinstance(name, str) or not name:
            raise PathError(f"a path name must be a non-empty string, got {name!r}")
        if isinstance(sigma, bool) or sigma not in (1, -1):
            raise PathError(f"sigma must be +1 or -1, got {sigma!r}")
        self.name = name
        self.sigma = int(sigma)

    @abstractmethod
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
            Row ``j`` is the gradient of ``s_j`` at ``p``.
        hess : ndarray, shape (2, 3, 3)
            ``hess[j]`` is the Hessian of ``s_j`` at ``p``.

        Raises
        ------
        PathError
            If ``p`` is not a point or the surfaces cannot be evaluated there.
        """

    def evaluate_many(self, points: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Evaluate at many points (this default loops over :meth:`evaluate`).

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
        s = np.empty((count, 2))
        grad = np.empty((count, 2, 3))
        hess = np.empty((count, 2, 3, 3))
        for i in range(count):
            s[i], grad[i], hess[i] = self.evaluate(array[i])
        return s, grad, hess

    @property
    def has_expressions(self) -> bool:
        """Whether the path has symbolic surfaces (its loop can then be compiled)."""
        return False

    @property
    def sympy_expressions(self) -> tuple[sympy.Expr, sympy.Expr] | None:
        """The surfaces ``(s1, s2)`` as sympy expressions in :data:`SYMBOLS`, or ``None``.

        Parameters are substituted by numbers; paths without a symbolic form give ``None``.
        """
        return None

    def tangent(self, p: ArrayLike) -> FloatArray:
        """The unit tangent ϑ⊥ = σ w/‖w‖, w = ∇s1 × ∇s2, at ``p`` (paper (13)).

        Parameters
        ----------
        p : array_like, shape (3,)
            The point (on the path or off it: the field is defined everywhere it is regular).

        Returns
        -------
        ndarray, shape (3,)
            The unit tangent.

        Raises
        ------
        PathError
            If a gradient vanishes or the gradients are collinear at ``p``.
        """
        return np.array(tangent_at(self, as_point(p)))

    def project(self, p: ArrayLike, max_iter: int = 50, tol: float = 1e-12) -> FloatArray:
        """The point of the curve nearest to ``p`` (locally, starting from ``p``).

        Gauss-Newton minimum-norm steps onto {s = 0} alternate with a step along the tangent that
        makes ``(p - q) · t = 0`` (a Newton step that uses the curvature of the path).

        Parameters
        ----------
        p : array_like, shape (3,)
            The point to project.
        max_iter : int, optional
            Most iterations before giving up.
        tol : float, optional
            Convergence tolerance on the step length, relative to ``1 + |q|``.

        Returns
        -------
        ndarray, shape (3,)
            The foot point ``q`` on the curve.

        Raises
        ------
        PathError
            If the iteration meets a singular point (vanishing or collinear gradients) or does
            not converge within ``max_iter`` iterations.

        Notes
        -----
        The result is a local minimum of the distance: for a point farther from the curve than
        its radius of curvature it need not be the global nearest point.
        """
        return self.project_many(as_point(p)[None, :], max_iter=max_iter, tol=tol)[0]

    def project_many(self, points: ArrayLike, max_iter: int = 50, tol: float = 1e-12) -> FloatArray:
        """Vectorized :meth:`project`: the foot point of each row of ``points``.

        Parameters
        ----------
        points : array_like, shape (N, 3)
            The points to project.
        max_iter, tol
            As for :meth:`project`; all rows iterate until every one has converged.

        Returns
        -------
        ndarray, shape (N, 3)
            The foot points.

        Raises
        ------
        PathError
            As for :meth:`project`; the message names the first offending point.
        """
        return project_points(self, as_points(points), max_iter=max_iter, tol=tol)

    def distance(self, p: ArrayLike) -> float:
        """Euclidean distance from ``p`` to the curve, ``|p - project(p)|``.

        Parameters
        ----------
        p : array_like, shape (3,)
            The point.

        Returns
        -------
        float
            The distance (m).
        """
        point = as_point(p)
        return float(np.linalg.norm(point - self.project(point)))

    def distance_many(self, points: ArrayLike) -> FloatArray:
        """Vectorized :meth:`distance`.

        Parameters
        ----------
        points : array_like, shape (N, 3)
            The points.

        Returns
        -------
        ndarray, shape (N,)
            Distance of each point to the curve (m).
        """
        array = as_points(points)
        return np.linalg.norm(array - self.project_many(array), axis=1)

    def trace(self, start: ArrayLike, length: float, step: float = 0.01) -> FloatArray:
        """Points of the curve from the projection of ``start``, along the tangent.

        Integrates dp/ds = ϑ⊥(p) with classic RK4 and re-projects each new point onto the curve
        (Gauss-Newton), so the points stay on the curve and are spaced by arc length.

        Parameters
        ----------
        start : array_like, shape (3,)
            Where to start; it is first projected onto the curve.
        length : float
            Arc length to follow (m); a negative length follows the tangent backwards.
        step : float, optional
            Largest arc-length step (m); the actual step divides ``|length|`` evenly.

        Returns
        -------
        ndarray, shape (N, 3)
            The points, the projected start first; ``N = ceil(|length| / step) + 1``.
        """
        return trace_curve(self, as_point(start, "start"), length, step)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, sigma={self.sigma})"
