"""Checking a path against the paper's Assumptions 5-7 and Remark 3 on sample points.

Assumption 5: ‖∇s_j‖ bounded away from 0 (and finite). Assumption 6: Hessians bounded (reported,
not judged: any finite value passes). Assumption 7: ∇s1 and ∇s2 not collinear. Remark 3: the
tangent ϑ⊥ not vertical, so the desired pitch stays away from ±π/2.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vfoadr.errors import PathError
from vfoadr.paths._base import FloatArray, Path, as_point, as_points

__all__ = ["PathCheck", "check_path", "check_point"]

Point = tuple[float, float, float]
BoolArray = NDArray[np.bool_]

_DEFAULT_ALONG = 1001
_DEFAULT_REGION = 21


def _point(p: FloatArray) -> Point:
    x, y, z = (float(c) for c in p)
    return (x, y, z)


def _format(p: Point | None) -> str:
    if p is None:
        return "-"
    return "(" + ", ".join(f"{c:.4g}" for c in p) + ")"


@dataclass(frozen=True)
class PathCheck:
    """Result of :func:`check_path`: worst values over the sample points and where they occur.

    Attributes
    ----------
    path_name : str
        Name of the checked path.
    n_points : int
        Number of sample points.
    n_nonfinite : int
        Points where s, a gradient or a Hessian is not finite (left out of the statistics).
    min_grad_norm : tuple of 2 floats
        Smallest ‖∇s1‖ and ‖∇s2‖ (Assumption 5).
    min_grad_norm_at : tuple of 2 points
        Where each occurs.
    max_grad_norm : tuple of 2 floats
        Largest ‖∇s1‖, ‖∇s2‖ (Assumption 5's upper bound; informative).
    max_hessian_norm : tuple of 2 floats
        Largest spectral norms of H1, H2 (Assumption 6; informative).
    min_angle_deg : float
        Smallest angle between the lines of ∇s1 and ∇s2, in [0, 90] degrees (Assumption 7),
        over the points where both gradients pass; NaN if there is none.
    min_angle_at : point or None
        Where it occurs.
    max_inclination_deg : float
        Largest inclination of the tangent from the horizontal plane, asin|ϑ⊥z| in degrees
        (Remark 3), over the points where the tangent is defined; NaN if there is none.
    max_inclination_at : point or None
        Where it occurs.
    grad_norm_min, angle_min_deg, inclination_max_deg : float
        The limits the values were judged against.
    failures : tuple of str
        One readable message per violated condition; empty when the path passes.
    """

    path_name: str
    n_points: int
    n_nonfinite: int
    min_grad_norm: tuple[float, float]
    min_grad_norm_at: tuple[Point | None, Point | None]
    max_grad_norm: tuple[float, float]
    max_hessian_norm: tuple[float, float]
    min_angle_deg: float
    min_angle_at: Point | None
    max_inclination_deg: float
    max_inclination_at: Point | None
    grad_norm_min: float
    angle_min_deg: float
    inclination_max_deg: float
    failures: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """True when no condition is violated."""
        return not self.failures

    def summary(self) -> str:
        """A multi-line text table of the results (the library itself never prints).

        Returns
        -------
        str
            The table, then the failures, if any.
        """
        verdict = "OK" if self.ok else f"FAILED ({len(self.failures)})"
        rows = [
            ("min |grad s1|  (Assumption 5)", self.min_grad_norm[0], f"> {self.grad_norm_min:g}",
             self.min_grad_norm_at[0]),
            ("min |grad s2|  (Assumption 5)", self.min_grad_norm[1], f"> {self.grad_norm_min:g}",
             self.min_grad_norm_at[1]),
            ("min angle of gradients, deg  (Assumption 7)", self.min_angle_deg,
             f"> {self.angle_min_deg:g}", self.min_angle_at),
            ("max tangent inclination, deg  (Remark 3)", self.max_inclination_deg,
             f"< {self.inclination_max_deg:g}", self.max_inclination_at),
            ("max |grad s1|", self.max_grad_norm[0], "finite", None),
            ("max |grad s2|", self.max_grad_norm[1], "finite", None),
            ("max |H1|  (Assumption 6)", self.max_hessian_norm[0], "finite", None),
            ("max |H2|  (Assumption 6)", self.max_hessian_norm[1], "finite", None),
        ]  # fmt: skip
        width = max(len(row[0]) for row in rows)
        lines = [
            f"path check of {self.path_name!r} on {self.n_points} points: {verdict}",
            f"{'quantity':<{width}}  {'worst':>11}  {'limit':>9}  at (x, y, z)",
        ]
        for label, value, limit, where in rows:
            lines.append(f"{label:<{width}}  {value:>11.4g}  {limit:>9}  {_format(where)}")
        if self.n_nonfinite:
            lines.append(f"non-finite values at {self.n_nonfinite} points")
        lines.extend(f"FAIL: {message}" for message in self.failures)
        return "\n".join(lines)


def _sample_points(
    path: Path,
    points: ArrayLike | None,
    along: tuple[ArrayLike, float] | None,
    region: Sequence[tuple[float, float]] | None,
    n: int | None,
) -> FloatArray:
    given = [name for name, value in (("points", points), ("along", along), ("region", region))
             if value is not None]  # fmt: skip
    if len(given) != 1:
        raise PathError(
            "check_path needs exactly one of points, along=(start, length) or region=((xmin, "
            f"xmax), (ymin, ymax), (zmin, zmax)); got {', '.join(given) or 'none'}"
        )
    if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 2):
        raise PathError(f"n must be an integer >= 2, got {n!r}")
    if points is not None:
        array = as_points(points, "points")
        if array.shape[0] == 0:
            raise PathError("points must hold at least one point")
        return array
    if along is not None:
        try:
            start, length = along
        except (TypeError, ValueError):
            raise PathError("along must be a pair (start, length)") from None
        length = float(length)
        if not (math.isfinite(length) and length != 0.0):
            raise PathError(f"along: length must be finite and nonzero, got {length}")
        count = n or _DEFAULT_ALONG
        return path.trace(as_point(start, "along start"), length, step=abs(length) / (count - 1))
    axes = []
    try:
        bounds = [tuple(float(v) for v in pair) for pair in region]  # type: ignore[union-attr]
    except (TypeError, ValueError):
        bounds = []
    if len(bounds) != 3 or any(len(pair) != 2 for pair in bounds):
        raise PathError(
            f"region must be ((xmin, xmax), (ymin, ymax), (zmin, zmax)), got {region!r}"
        )
    for axis, (low, high) in zip("xyz", bounds, strict=True):
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise PathError(
                f"region: {axis} bounds must be finite with min <= max, got {(low, high)}"
            )
        axes.append(np.linspace(low, high, n or _DEFAULT_REGION) if high > low else np.array([low]))
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def check_path(
    path: Path,
    points: ArrayLike | None = None,
    *,
    along: tuple[ArrayLike, float] | None = None,
    region: Sequence[tuple[float, float]] | None = None,
    n: int | None = None,
    grad_norm_min: float = 1e-3,
    angle_min_deg: float = 1.0,
    inclination_max_deg: float = 89.0,
) -> PathCheck:
    """Check Assumptions 5-7 and Remark 3 of the paper on sample points.

    Give exactly one way of sampling: explicit ``points``, ``along`` the curve or a grid in a
    ``region``. Off-curve points are meaningful too: the controller evaluates the surfaces where
    the vehicle is, not only on the path.

    Parameters
    ----------
    path : Path
        The path to check.
    points : array_like, shape (N, 3), optional
        Explicit sample points.
    along : (start, length), optional
        Trace the curve from the projection of ``start`` for arc length ``length`` and check the
        ``n`` traced points (default 1001).
    region : ((xmin, xmax), (ymin, ymax), (zmin, zmax)), optional
        Check a grid of ``n`` points per axis (default 21, so 9261 points); an axis with
        ``min == max`` contributes one value.
    n : int, optional
        Number of points along the curve, or per axis of the region grid.
    grad_norm_min : float, optional
        Smallest acceptable ‖∇s_j‖ (Assumption 5).
    angle_min_deg : float, optional
        Smallest acceptable angle between the gradients' lines (Assumption 7).
    inclination_max_deg : float, optional
        Largest acceptable inclination of the tangent (Remark 3); 90 disables the test.

    Returns
    -------
    PathCheck
        Worst values, where they occur, and the failures.

    Raises
    ------
    PathError
        If the sampling arguments are invalid (or tracing the curve fails).
    """
    sample = _sample_points(path, points, along, region, n)
    s, grad, hess = path.evaluate_many(sample)
    finite = (
        np.all(np.isfinite(s), axis=1)
        & np.all(np.isfinite(grad), axis=(1, 2))
        & np.all(np.isfinite(hess), axis=(1, 2, 3))
    )
    failures: list[str] = []
    n_nonfinite = int(np.count_nonzero(~finite))
    if n_nonfinite:
        first = _point(sample[np.flatnonzero(~finite)[0]])
        failures.append(
            f"the surfaces, gradients or Hessians are not finite at {n_nonfinite} of "
            f"{len(sample)} points, first at {_format(first)}"
        )
    norms = np.linalg.norm(grad, axis=2)  # (N, 2)
    # Spectral norms; NaN rows are excluded below.
    hess_norms = np.linalg.norm(
        np.where(finite[:, None, None, None], hess, 0.0), ord=2, axis=(2, 3)
    )

    def worst(values: FloatArray, mask: BoolArray, largest: bool) -> tuple[float, Point | None]:
        if not np.any(mask):
            return math.nan, None
        candidates = np.where(mask, values, -np.inf if largest else np.inf)
        i = int(np.argmax(candidates) if largest else np.argmin(candidates))
        return float(values[i]), _point(sample[i])

    min_norm = [worst(norms[:, j], finite, largest=False) for j in range(2)]
    max_norm = [worst(norms[:, j], finite, largest=True)[0] for j in range(2)]
    max_hess = [worst(hess_norms[:, j], finite, largest=True)[0] for j in range(2)]
    for j, (value, where) in enumerate(min_norm):
        if where is not None and not value >= grad_norm_min:
            failures.append(
                f"Assumption 5: |grad s{j + 1}| = {value:.3g} < {grad_norm_min:g} at "
                f"{_format(where)} (the gradient of s{j + 1} vanishes)"
            )

    g1, g2 = grad[:, 0], grad[:, 1]
    w = np.cross(g1, g2)
    w_norm = np.linalg.norm(w, axis=1)
    regular = finite & np.all(norms >= grad_norm_min, axis=1)
    # Angle between the lines of the gradients: antiparallel counts as collinear too.
    angle = np.degrees(np.arctan2(w_norm, np.abs(np.sum(g1 * g2, axis=1))))
    min_angle, min_angle_at = worst(angle, regular, largest=False)
    if min_angle_at is not None and not min_angle >= angle_min_deg:
        failures.append(
            f"Assumption 7: the gradients of s1 and s2 are (nearly) collinear, angle "
            f"{min_angle:.3g} deg < {angle_min_deg:g} deg at {_format(min_angle_at)}"
        )

    has_tangent = regular & (w_norm > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_z = np.abs(w[:, 2]) / w_norm
    inclination = np.degrees(np.arcsin(np.clip(t_z, 0.0, 1.0)))
    max_incl, max_incl_at = worst(inclination, has_tangent, largest=True)
    if max_incl_at is not None and not max_incl <= inclination_max_deg:
        failures.append(
            f"Remark 3: the tangent is (nearly) vertical, inclination {max_incl:.3g} deg > "
            f"{inclination_max_deg:g} deg at {_format(max_incl_at)} (desired pitch near ±90 deg)"
        )

    return PathCheck(
        path_name=path.name,
        n_points=len(sample),
        n_nonfinite=n_nonfinite,
        min_grad_norm=(min_norm[0][0], min_norm[1][0]),
        min_grad_norm_at=(min_norm[0][1], min_norm[1][1]),
        max_grad_norm=(max_norm[0], max_norm[1]),
        max_hessian_norm=(max_hess[0], max_hess[1]),
        min_angle_deg=min_angle,
        min_angle_at=min_angle_at,
        max_inclination_deg=max_incl,
        max_inclination_at=max_incl_at,
        grad_norm_min=float(grad_norm_min),
        angle_min_deg=float(angle_min_deg),
        inclination_max_deg=float(inclination_max_deg),
        failures=tuple(failures),
    )


def check_point(
    path: Path,
    p: ArrayLike,
    *,
    grad_norm_min: float = 1e-3,
    angle_min_deg: float = 1.0,
    inclination_max_deg: float = 89.0,
) -> PathCheck:
    """Check that the path is usable at one point (for example the vehicle's start position).

    Parameters
    ----------
    path : Path
        The path.
    p : array_like, shape (3,)
        The point.
    grad_norm_min, angle_min_deg, inclination_max_deg : float, optional
        As for :func:`check_path`.

    Returns
    -------
    PathCheck
        The (passing) check at ``p``.

    Raises
    ------
    PathError
        If at ``p`` the surfaces are not finite, a gradient vanishes, the gradients are
        collinear or the tangent is vertical; the message says which and where.
    """
    point = as_point(p)
    result = check_path(
        path,
        point[None, :],
        grad_norm_min=grad_norm_min,
        angle_min_deg=angle_min_deg,
        inclination_max_deg=inclination_max_deg,
    )
    if not result.ok:
        raise PathError(
            f"path {path.name!r} is not usable at {_format(_point(point))}: "
            + "; ".join(result.failures)
        )
    return result
