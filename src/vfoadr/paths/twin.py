"""The parametric twin of a path: the curve s₁ = s₂ = 0 traced and fitted by arc length.

Parametric baselines (3-D ALOS) and path metrics need what a level-surface path does not give
directly: a point and tangent as functions of arc length, and the distance to the curve.
:func:`trace_twin` traces the curve from a start point (projection, then RK4 along the unit
tangent in arc length with a Gauss-Newton return to the curve after every step) and keeps the
knots; :meth:`ParametricTwin.from_waypoints` builds the twin of a polyline. Both are
:class:`ParametricTwin` objects: knots ``(s, p, t)`` joined by cubic Hermite segments, evaluated
and projected by the compiled kernels of :mod:`vfoadr.core.curve_table` (the one implementation;
plain Python under ``VFOADR_JIT=0``). SPEC: "Parametric twin and distance to the path".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vfoadr.core import curve_table as ct
from vfoadr.errors import ParameterError, PathError
from vfoadr.paths._base import as_point
from vfoadr.paths._geometry import _newton_onto_curve, tangent_at

if TYPE_CHECKING:
    from vfoadr.paths._base import Path

__all__ = ["ParametricTwin", "trace_twin"]

FloatArray = NDArray[np.float64]

#: Largest turn of the tangent over one tracing step (rad): beyond it ``ds`` is too coarse for
#: the curvature (and a step could jump to another branch of the curve).
MAX_TURN = 0.35


def _finite_array(value: ArrayLike, name: str, shape: tuple[int | None, ...]) -> FloatArray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, f"must be an array of numbers, got {value!r}") from None
    if array.ndim != len(shape) or any(
        want is not None and got != want for got, want in zip(array.shape, shape, strict=True)
    ):
        want_text = "(" + ", ".join("N" if w is None else str(w) for w in shape) + ")"
        raise ParameterError(name, f"must have shape {want_text}, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ParameterError(name, "must be finite (got NaN or inf)")
    return array


def _positive(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ParameterError(name, f"must be a positive number, got {value!r}")
    number = float(value)
    if not (math.isfinite(number) and number > 0.0):
        raise ParameterError(name, f"must be a finite positive number, got {number!r}")
    return number


@dataclass(frozen=True, eq=False)
class ParametricTwin:
    """A curve by arc length: knots joined by cubic Hermite segments (SPEC, parametric twin).

    Parameters
    ----------
    s : array_like, shape (N,)
        Arc length of each knot (m), nondecreasing, N >= 2; a repeated value (with a repeated
        point) is a corner: the knot before it carries the incoming tangent, the knot after it
        the outgoing one.
    points : array_like, shape (N, 3)
        Knot positions (m).
    tangents : array_like, shape (N, 3)
        Unit tangents at the knots (the derivative dp/ds of the Hermite segments there).
    closed : bool, optional
        Whether the curve is closed: the last knot then repeats the first point, and arc
        lengths wrap modulo :attr:`length`.

    Attributes
    ----------
    length : float
        ``s[-1] - s[0]`` (m).

    Notes
    -----
    :meth:`table` gives the ``(N, 7)`` table ``[s, x, y, z, tx, ty, tz]`` that the kernels of
    :mod:`vfoadr.core.curve_table` read (flattened row-major, with the ``closed`` flag);
    corners are repeated knots there too, so polylines need no extra column. The arrays are
    read-only copies.
    """

    s: FloatArray
    points: FloatArray
    tangents: FloatArray
    closed: bool = False
    length: float = field(init=False)
    _flat: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        s = _finite_array(self.s, "s", (None,))
        points = _finite_array(self.points, "points", (None, 3))
        tangents = _finite_array(self.tangents, "tangents", (None, 3))
        n = s.shape[0]
        if n < 2:
            raise ParameterError("s", f"a twin needs at least 2 knots, got {n}")
        if points.shape[0] != n or tangents.shape[0] != n:
            raise ParameterError(
                "points",
                f"s, points and tangents need one row per knot, got {n}, {points.shape[0]} "
                f"and {tangents.shape[0]}",
            )
        h = np.diff(s)
        if np.any(h < 0.0):
            raise ParameterError(
                "s",
                f"must be nondecreasing; it decreases after knot {int(np.flatnonzero(h < 0.0)[0])}",
            )
        length = float(s[-1] - s[0])
        if not length > 0.0:
            raise ParameterError("s", "the knots must span a positive arc length")
        norms = np.linalg.norm(tangents, axis=1)
        if np.any(np.abs(norms - 1.0) > 1e-9):
            i = int(np.flatnonzero(np.abs(norms - 1.0) > 1e-9)[0])
            raise ParameterError(f"tangents[{i}]", f"must be a unit vector, has norm {norms[i]}")
        scale = 1.0 + float(np.abs(points).max())
        corner = np.flatnonzero(h == 0.0)
        moved = np.linalg.norm(points[corner + 1] - points[corner], axis=1) > 1e-12 * scale
        if np.any(moved):
            i = int(corner[np.flatnonzero(moved)[0]])
            raise ParameterError(
                "points", f"knots {i} and {i + 1} share s = {s[i]:g} but not their position"
            )
        if np.all(h[:1] == 0.0) or h[-1] == 0.0:
            raise ParameterError("s", "the first and last segments must have positive length")
        closed = bool(self.closed)
        if closed and np.linalg.norm(points[-1] - points[0]) > 1e-9 * scale:
            raise ParameterError("points", "a closed twin's last knot must repeat its first")
        for name, array in (("s", s), ("points", points), ("tangents", tangents)):
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        object.__setattr__(self, "closed", closed)
        object.__setattr__(self, "length", length)
        flat = ct.flat(np.column_stack([s, points, tangents]))
        flat.setflags(write=False)
        object.__setattr__(self, "_flat", flat)

    # -- construction ------------------------------------------------------------------------

    @classmethod
    def from_waypoints(cls, points: ArrayLike, closed: bool = False) -> ParametricTwin:
        """The piecewise-linear twin of a waypoint list.

        Each leg is one knot pair with the leg's direction as both tangents (the Hermite segment
        is then exactly the straight leg); interior waypoints are corners (repeated knots).

        Parameters
        ----------
        points : array_like, shape (M, 3)
            The waypoints, M >= 2; consecutive repeats are dropped.
        closed : bool, optional
            Close the polygon: a leg from the last waypoint back to the first is added (unless
            the list already ends where it starts).

        Returns
        -------
        ParametricTwin

        Raises
        ------
        ParameterError
            If the points are not finite (M, 3) or fewer than two distinct ones remain.
        """
        way = _finite_array(points, "points", (None, 3))
        if way.shape[0] >= 1:
            scale = 1.0 + float(np.abs(way).max())
            keep = np.r_[True, np.linalg.norm(np.diff(way, axis=0), axis=1) > 1e-12 * scale]
            way = way[keep]
            if closed and way.shape[0] >= 2 and np.linalg.norm(way[-1] - way[0]) > 1e-12 * scale:
                way = np.vstack([way, way[:1]])
            elif closed and way.shape[0] >= 2:
                way[-1] = way[0]
        if way.shape[0] < 2:
            raise ParameterError("points", "need at least two distinct waypoints")
        legs = np.diff(way, axis=0)
        lengths = np.linalg.norm(legs, axis=1)
        directions = legs / lengths[:, None]
        s_end = np.cumsum(lengths)
        # a corner's two knots share one arc length exactly (s_end - length may round below it)
        s_start = np.r_[0.0, s_end[:-1]]
        s = np.column_stack([s_start, s_end]).reshape(-1)
        knots = np.column_stack([way[:-1], way[1:]]).reshape(-1, 3)
        tangents = np.repeat(directions, 2, axis=0)
        return cls(s, knots, tangents, closed=closed)

    # -- evaluation --------------------------------------------------------------------------

    @property
    def n_knots(self) -> int:
        """Number of knots N."""
        return int(self.s.shape[0])

    @property
    def max_spacing(self) -> float:
        """Longest segment (m): the scale of the default projection window."""
        return float(np.max(np.diff(self.s)))

    @property
    def flat(self) -> FloatArray:
        """The table flattened row-major (read-only), as :mod:`vfoadr.core.curve_table` reads it."""
        return self._flat

    def table(self) -> FloatArray:
        """The knot table for compiled code.

        Returns
        -------
        ndarray, shape (N, 7)
            Rows ``[s, x, y, z, tx, ty, tz]`` (a copy); with :attr:`closed` it is all
            :func:`vfoadr.core.curve_table.table_eval` needs.
        """
        return self._flat.reshape(-1, ct.KNOT).copy()

    def _evaluate(self, s: ArrayLike) -> tuple[FloatArray, bool]:
        values = np.asarray(s, dtype=float)
        scalar = values.ndim == 0
        flat_s = np.ascontiguousarray(values.reshape(-1))
        out = np.empty((flat_s.shape[0], 6))
        ct.table_eval_many(self._flat, 0, self.n_knots, float(self.closed), flat_s, out)
        return (out[0] if scalar else out.reshape(*values.shape, 6)), scalar

    def point(self, s: ArrayLike) -> FloatArray:
        """Position at arc length ``s`` (wrapped if closed; straight beyond an open end).

        Parameters
        ----------
        s : float or array_like
            Arc length(s) (m).

        Returns
        -------
        ndarray, shape (3,) or s.shape + (3,)
            Position(s) in {G} (m): on the curve, or on its straight extension past an open end.
        """
        out, _ = self._evaluate(s)
        return np.array(out[..., :3])

    def tangent(self, s: ArrayLike) -> FloatArray:
        """Unit tangent at arc length ``s`` (the normalised derivative of the Hermite fit).

        Parameters
        ----------
        s : float or array_like
            Arc length(s) (m).

        Returns
        -------
        ndarray, shape (3,) or s.shape + (3,)
            Unit tangent(s), along increasing s.
        """
        out, _ = self._evaluate(s)
        return np.array(out[..., 3:])

    def project(
        self, p: ArrayLike, s_guess: float | None = None, window: float | None = None
    ) -> tuple[float, float, FloatArray]:
        """Nearest point of the curve to ``p``: whole curve, or in a window around a guess.

        Parameters
        ----------
        p : array_like, shape (3,)
            The point (m).
        s_guess : float, optional
            Arc length near which to search; without it the whole curve is searched.
        window : float, optional
            Half-width of the search window (m), with ``s_guess``; default four times
            :attr:`max_spacing`.

        Returns
        -------
        s_star : float
            Arc length of the nearest point (see :func:`vfoadr.core.curve_table.table_locate`
            for its range: unwrapped near ``s_guess`` on a closed curve).
        distance : float
            Distance from ``p`` to the curve (m).
        closest_point : ndarray, shape (3,)
            The nearest point of the curve in {G} (m).

        Raises
        ------
        PathError
            If ``p`` is not a finite point.
        ParameterError
            If ``window`` is given without ``s_guess`` or is not positive, or ``s_guess`` is
            not finite.
        """
        point = as_point(p)
        if not np.all(np.isfinite(point)):
            raise PathError(f"cannot project a non-finite point {tuple(point.tolist())}")
        if s_guess is None:
            if window is not None:
                raise ParameterError("window", "needs s_guess (the window's centre)")
            guess, half = 0.0, -1.0
        else:
            guess = float(s_guess)
            if not math.isfinite(guess):
                raise ParameterError("s_guess", f"must be finite, got {guess!r}")
            half = 4.0 * self.max_spacing if window is None else _positive(window, "window")
        px, py, pz = (float(c) for c in point)
        s_star, dist = ct.table_locate(
            self._flat, 0, self.n_knots, float(self.closed), px, py, pz, guess, half
        )
        return float(s_star), float(dist), self.point(s_star)

    def track(
        self, points: ArrayLike, window: float | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Project a trajectory: the first point on the whole curve, then each near the last.

        Parameters
        ----------
        points : array_like, shape (K, 3)
            The trajectory (m).
        window : float, optional
            Base half-width of the windows (m), default four times :attr:`max_spacing`; each
            window is widened by twice the step between consecutive points.

        Returns
        -------
        s_star : ndarray, shape (K,)
            Arc lengths (unwrapped over laps of a closed curve).
        distance : ndarray, shape (K,)
            Distances to the curve (m).
        """
        P = np.ascontiguousarray(_finite_array(points, "points", (None, 3)))
        half = 4.0 * self.max_spacing if window is None else _positive(window, "window")
        s_out = np.empty(P.shape[0])
        d_out = np.empty(P.shape[0])
        if P.shape[0]:
            ct.table_track(self._flat, 0, self.n_knots, float(self.closed), P, half, s_out, d_out)
        return s_out, d_out


# -- tracing a level-surface path -----------------------------------------------------------


def _direction(path: Path, q: FloatArray, sign: float) -> FloatArray:
    return sign * np.array(tangent_at(path, q))


def _step(path: Path, q: FloatArray, h: float, sign: float) -> FloatArray:
    """One RK4 step of dp/ds = sign·t(p), then Gauss-Newton back onto the curve."""
    k1 = _direction(path, q, sign)
    k2 = _direction(path, q + 0.5 * h * k1, sign)
    k3 = _direction(path, q + 0.5 * h * k2, sign)
    k4 = _direction(path, q + h * k3, sign)
    return _newton_onto_curve(path, q + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4))


def _close(
    path: Path, q: FloatArray, q0: FloatArray, sign: float, scale: float
) -> tuple[float, FloatArray] | None:
    """Arc length δ from ``q`` to the start ``q0`` along the curve (Newton on the step length)."""
    delta = float((q0 - q) @ _direction(path, q, sign))
    for _ in range(12):
        qe = _step(path, q, delta, sign)
        r = float((q0 - qe) @ _direction(path, qe, sign))
        delta += r
        if abs(r) <= 1e-14 * scale:
            break
    qe = _step(path, q, delta, sign)
    if not (delta > 0.0 and np.linalg.norm(qe - q0) <= 1e-9 * scale):
        return None
    return delta, qe


def trace_twin(
    path: Path,
    start: ArrayLike,
    *,
    length: float,
    ds: float = 0.05,
    direction: int | None = None,
    hint: ArrayLike | None = None,
    bbox: tuple[ArrayLike, ArrayLike] | None = None,
    closure: bool = True,
) -> ParametricTwin:
    """Trace the curve s₁ = s₂ = 0 of ``path`` and fit its arc-length twin.

    The start is projected onto the curve (:meth:`Path.project`); from there dp/ds = d·ϑ⊥(p)
    (ϑ⊥ = σ ∇s₁×∇s₂/‖∇s₁×∇s₂‖, d = ``direction``) is integrated with classic RK4 in arc length,
    and every new point is returned onto the curve by Gauss-Newton minimum-norm steps (to
    ``|s| ~ 1e-13``), so the knots lie on the curve, spaced by ``ds``. Knot tangents are the exact
    d·ϑ⊥ there.

    Parameters
    ----------
    path : Path
        The level-surface path.
    start : array_like, shape (3,)
        Where to start (projected onto the curve: the twin's ``s = 0``).
    length : float
        Arc length to trace (m); tracing stops earlier at a closure or outside ``bbox``.
    ds : float, optional
        Knot spacing (m), made to divide ``length`` evenly; keep it well below the radius of
        curvature (the Hermite fit's error is about ds⁴κ³/384).
    direction : {+1, -1}, optional
        +1 traces along the path's own tangent ϑ⊥ (its direction of motion σ), -1 against it.
        Default: from ``hint``, else +1.
    hint : array_like, shape (3,), optional
        A direction the traced curve should start along (for example the vehicle's initial
        velocity): ``direction`` is the sign of ``hint · ϑ⊥`` at the start. Not with
        ``direction``.
    bbox : (array_like, array_like), optional
        Lower and upper corners of a box; tracing stops at the first knot outside it (kept, so
        the twin covers the box).
    closure : bool, optional
        Stop when the curve returns to its start, and return a closed twin (default).

    Returns
    -------
    ParametricTwin
        The twin: knots ``ds`` apart from the projection of ``start`` (s = 0), closed when
        the curve closed.

    Raises
    ------
    PathError
        If the start is not finite, its projection fails (far from the curve, singular
        surfaces), the tangent is undefined on the way (∇s₁ × ∇s₂ = 0), or ``ds`` is too
        coarse for the curvature.
    ParameterError
        If ``length``, ``ds``, ``direction``, ``hint`` or ``bbox`` is invalid.
    """
    point = as_point(start, "start")
    if not np.all(np.isfinite(point)):
        raise PathError(f"trace_twin: start must be finite, got {tuple(point.tolist())}")
    length = _positive(length, "length")
    ds = _positive(ds, "ds")
    steps = max(1, math.ceil(length / ds - 1e-9))
    if steps > 10_000_000:
        raise ParameterError("ds", f"gives {steps} knots for length {length:g}; use a larger ds")
    h = length / steps
    if direction is not None and hint is not None:
        raise ParameterError("direction", "give direction or hint, not both")
    if direction is not None and (isinstance(direction, bool) or direction not in (1, -1)):
        raise ParameterError("direction", f"must be +1 or -1, got {direction!r}")
    lo = hi = None
    if bbox is not None:
        try:
            lo_raw, hi_raw = bbox
        except (TypeError, ValueError):
            raise ParameterError("bbox", "must be a pair (lower corner, upper corner)") from None
        lo = _finite_array(lo_raw, "bbox[0]", (3,))
        hi = _finite_array(hi_raw, "bbox[1]", (3,))
        if not np.all(lo < hi):
            raise ParameterError("bbox", "the lower corner must be below the upper one")

    q0 = path.project(point)
    t0 = np.array(tangent_at(path, q0))
    sign = 1.0 if direction is None else float(direction)
    if hint is not None:
        hint_v = _finite_array(hint, "hint", (3,))
        along = float(hint_v @ t0)
        if not abs(along) > 1e-12 * float(np.linalg.norm(hint_v)):
            raise ParameterError("hint", "is perpendicular to the path's tangent at the start")
        sign = math.copysign(1.0, along)
    t0 = sign * t0
    if lo is not None and hi is not None and not np.all((lo <= q0) & (q0 <= hi)):
        raise PathError(f"trace_twin: the start's projection {tuple(q0.tolist())} is outside bbox")

    scale = 1.0 + float(np.linalg.norm(q0)) + length
    knots = [q0]
    tangents = [t0]
    arc = [0.0]
    closed = False
    far = False
    q, t = q0, t0
    for _ in range(steps):
        q1 = _step(path, q, h, sign)
        t1 = _direction(path, q1, sign)
        if not float(t @ t1) > math.cos(MAX_TURN):
            raise PathError(
                f"trace_twin: the tangent turns by more than {MAX_TURN} rad over one step near "
                f"s = {arc[-1]:.6g}; use a smaller ds (now {h:.6g})"
            )
        if closure and far:
            chord = q1 - q
            u = float((q0 - q) @ chord) / float(chord @ chord)
            if -0.01 <= u <= 1.01 and np.linalg.norm(q + u * chord - q0) < 0.25 * h:
                # back at the start: the last segment ends exactly at q0 (merged with the one
                # before when it would be short)
                base = len(knots) - 2 if u < 0.25 and len(knots) > 1 else len(knots) - 1
                found = _close(path, knots[base], q0, sign, scale)
                if found is not None:
                    del knots[base + 1 :], tangents[base + 1 :], arc[base + 1 :]
                    arc.append(arc[-1] + found[0])
                    knots.append(q0)
                    tangents.append(t0)
                    closed = True
                    break
        knots.append(q1)
        tangents.append(t1)
        arc.append(arc[-1] + h)
        q, t = q1, t1
        if not far and np.linalg.norm(q1 - q0) > 2.0 * h:
            far = True
        if lo is not None and hi is not None and not np.all((lo <= q1) & (q1 <= hi)):
            break
    return ParametricTwin(np.array(arc), np.array(knots), np.array(tangents), closed=closed)
