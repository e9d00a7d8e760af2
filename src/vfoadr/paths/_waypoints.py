"""A path through waypoints as two level surfaces with rounded kinks (SPEC §14.4).

Along a coordinate t that is strictly monotone over the waypoints (the first of x, y, z that
is), the other two coordinates are piecewise-linear functions a(t), b(t) of it. With the
waypoints sorted by t (t₀ < t₁ < ... < t_N), slopes mᵢ on segment i and Δmᵢ = mᵢ − mᵢ₋₁,

    a(t) = a₀ + m₀ (t − t₀) + Σᵢ₌₁ᴺ⁻¹ Δmᵢ/2 · [(t − t₀) + √((t − tᵢ)² + r²) − √((t₀ − tᵢ)² + r²)]

is the interpolant with each kink rounded by the smoothed ramp ½(u + √(u² + r²)), anchored at
the first waypoint (exact as r → 0; at r > 0 it passes the first waypoint exactly, misses
waypoint i by about |Δmᵢ| r / 2 towards the inside of the turn, a little less near the first,
and continues the end segments as lines).
The surfaces are s₁ = −p_a + a(t), s₂ = −p_b + b(t) (the paper's helix has this form) with
(t, a, b) a cyclic order of (x, y, z), so ∇s₁ × ∇s₂ = (1, a′, b′) in those coordinates: never
zero, pointing towards increasing t; ``sigma`` is chosen so that the motion follows the
waypoints' order.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vfoadr.errors import PathError
from vfoadr.paths._expression import ExpressionPath

__all__ = ["waypoint_path"]

_AXES = ("x", "y", "z")


def _interpolant(t: np.ndarray, a: np.ndarray, name: str) -> str:
    # the rounded piecewise-linear a(t) of the module docstring, as an expression in `name`
    m = np.diff(a) / np.diff(t)
    t0 = float(t[0])
    terms = [f"({float(a[0])!r}) + ({float(m[0])!r})*({name} - ({t0!r}))"]
    for i in range(1, len(t) - 1):
        dm = float(m[i] - m[i - 1])
        if dm == 0.0:
            continue
        ti = float(t[i])
        off = abs(t0 - ti)
        terms.append(
            f"({dm / 2.0!r})*(({name} - ({t0!r})) + sqrt(({name} - ({ti!r}))**2 + r**2)"
            f" - sqrt(({off!r})**2 + r**2))"
        )
    return " + ".join(terms)


def waypoint_path(
    x: Sequence[float],
    y: Sequence[float],
    z: Sequence[float],
    radius: float = 20.0,
    name: str = "waypoints",
) -> ExpressionPath:
    """The path through waypoints (x_k, y_k, z_k), kinks rounded with radius ``radius``.

    Parameters
    ----------
    x, y, z : sequence of float
        Waypoint coordinates in {G} (m), in the order of travel, at least two.
    radius : float
        Rounding length r (m) of each kink, > 0; the path passes waypoint k at a distance of
        about ``|Δm_k| r / 2`` in each dependent coordinate.
    name : str
        Label of the path.

    Returns
    -------
    ExpressionPath
        With ``sigma`` set so that the path's tangent points from each waypoint to the next,
        and ``end`` (the last waypoint and the direction of the last leg): a run on it ends
        once it passes the last waypoint.

    Raises
    ------
    PathError
        For fewer than two waypoints, lists of different lengths, non-finite values, a radius
        that is not > 0, or waypoints along which no coordinate is strictly monotone.
    """
    try:
        pts = np.array([list(x), list(y), list(z)], dtype=float)
    except (TypeError, ValueError):
        raise PathError("waypoints: x, y and z must be lists of numbers of one length") from None
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise PathError("waypoints: give at least two waypoints (x, y and z of one length)")
    if not np.all(np.isfinite(pts)):
        raise PathError("waypoints: coordinates must be finite")
    if not (isinstance(radius, int | float) and math.isfinite(radius) and radius > 0):
        raise PathError(f"waypoints: radius must be a finite number > 0 m, got {radius!r}")
    d = np.diff(pts, axis=1)
    monotone = [k for k in range(3) if np.all(d[k] > 0) or np.all(d[k] < 0)]
    if not monotone:
        raise PathError(
            "waypoints: no coordinate is strictly monotone along the waypoints (x, y and z all "
            "turn back or repeat); split the route where one turns back"
        )
    k = monotone[0]
    ka, kb = (k + 1) % 3, (k + 2) % 3
    order = np.argsort(pts[k])
    t = pts[k, order]
    tn, an, bn = _AXES[k], _AXES[ka], _AXES[kb]
    s1 = f"-{an} + {_interpolant(t, pts[ka, order], tn)}"
    s2 = f"-{bn} + {_interpolant(t, pts[kb, order], tn)}"
    path = ExpressionPath(s1, s2, params={"r": float(radius)}, name=name, sigma=1)
    _, grad, _ = path.evaluate(pts[:, 0])
    tangent = np.cross(grad[0], grad[1])
    if float(tangent @ (pts[:, 1] - pts[:, 0])) < 0.0:
        path = ExpressionPath(s1, s2, params={"r": float(radius)}, name=name, sigma=-1)
    # the route ends at its last waypoint: a run is over once it passes it along the last leg
    path.end = (pts[:, -1].copy(), pts[:, -1] - pts[:, -2])
    return path
