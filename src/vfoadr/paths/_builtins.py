"""Built-in paths and their catalogue; all are expression paths, so a compiler can use them."""

from __future__ import annotations

import inspect
import math
import numbers
from collections.abc import Callable, Sequence

import numpy as np

from vfoadr.errors import PathError
from vfoadr.paths._expression import ExpressionPath

__all__ = ["builtin_paths", "circle", "get_path", "helix", "line"]


def _number(path: str, name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise PathError(f"{path}: {name} must be a real number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise PathError(f"{path}: {name} must be finite, got {number!r}")
    return number


def _vector(path: str, name: str, value: object, size: int) -> tuple[float, ...]:
    if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
        raise PathError(f"{path}: {name} must be {size} numbers, got {value!r}")
    items = list(value)
    if len(items) != size:
        raise PathError(f"{path}: {name} must have {size} components, got {len(items)}")
    return tuple(_number(path, f"{name}[{i}]", item) for i, item in enumerate(items))


def helix(k: float = 4.0, sigma: int = 1) -> ExpressionPath:
    """The paper's helix: s1 = -x + sin(k z), s2 = -y + cos(k z) (Section 5).

    A helix of radius 1 around the z axis, one turn per 2π/k of depth.

    Parameters
    ----------
    k : float, optional
        Angular rate of the helix with depth (rad/m); the paper uses 4.
    sigma : int, optional
        Direction of motion along the path, +1 or -1.

    Returns
    -------
    ExpressionPath
        The path, named ``"helix"``, with parameter ``k``.

    Raises
    ------
    PathError
        If ``k`` is not a finite number.
    """
    k = _number("helix", "k", k)
    return ExpressionPath(
        "-x + sin(k*z)", "-y + cos(k*z)", params={"k": k}, name="helix", sigma=sigma
    )


def line(
    point: Sequence[float] = (0.0, 0.0, 0.0),
    direction: Sequence[float] = (1.0, 0.0, 0.0),
    sigma: int = 1,
) -> ExpressionPath:
    """A straight line as the intersection of two planes through ``point``.

    The planes' unit normals n1, n2 are orthonormal and perpendicular to the direction d:
    n1 is the coordinate axis least aligned with d, made orthogonal to d, and n2 = d × n1, so
    n1 × n2 = d and with ``sigma=1`` the tangent points along ``+direction``. The surfaces are
    s_j = n_j · (p - point): signed distances to the planes, with unit gradients.

    Parameters
    ----------
    point : sequence of 3 floats, optional
        A point of the line.
    direction : sequence of 3 floats, optional
        Direction of the line (any nonzero length).
    sigma : int, optional
        Direction of motion along the path, +1 or -1.

    Returns
    -------
    ExpressionPath
        The path, named ``"line"``.

    Raises
    ------
    PathError
        If a component is not a finite number or the direction is zero.
    """
    p0 = np.array(_vector("line", "point", point, 3))
    d = np.array(_vector("line", "direction", direction, 3))
    norm = float(np.linalg.norm(d))
    if not norm > 0.0:
        raise PathError(f"line: direction must be nonzero, got {tuple(d.tolist())}")
    d /= norm
    # The axis least aligned with d (first one on ties) keeps the choice deterministic and far
    # from degenerate.
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(d)))] = 1.0
    n1 = axis - (axis @ d) * d
    n1 /= np.linalg.norm(n1)
    n2 = np.cross(d, n1)
    params = {"px": p0[0], "py": p0[1], "pz": p0[2]}
    params |= {f"a{c}": v for c, v in zip("xyz", n1, strict=True)}
    params |= {f"b{c}": v for c, v in zip("xyz", n2, strict=True)}
    return ExpressionPath(
        "ax*(x - px) + ay*(y - py) + az*(z - pz)",
        "bx*(x - px) + by*(y - py) + bz*(z - pz)",
        params={name: float(value) for name, value in params.items()},
        name="line",
        sigma=sigma,
    )


def circle(
    radius: float = 5.0,
    depth: float = 0.0,
    center: Sequence[float] = (0.0, 0.0),
    sigma: int = 1,
) -> ExpressionPath:
    """A horizontal circle: s1 = ((x-cx)² + (y-cy)² - R²) / (2R), s2 = z - depth.

    The factor 1/(2R) makes ‖∇s1‖ = 1 on the circle (s1 is then close to the signed radial
    distance near it). ∇s1 vanishes on the vertical axis through the centre, where the path is
    singular (Assumption 5). With ``sigma=1`` the tangent at ``(cx + R, cy, depth)`` is
    ``(0, -1, 0)``: counter-clockwise seen from above in NED (z down), i.e. decreasing yaw.

    Parameters
    ----------
    radius : float, optional
        R > 0 (m).
    depth : float, optional
        The z coordinate of the circle's plane (m, positive down).
    center : sequence of 2 floats, optional
        ``(cx, cy)`` (m).
    sigma : int, optional
        Direction of motion along the path, +1 or -1.

    Returns
    -------
    ExpressionPath
        The path, named ``"circle"``.

    Raises
    ------
    PathError
        If ``radius`` is not a finite positive number, or ``depth`` or ``center`` is not finite.
    """
    radius = _number("circle", "radius", radius)
    if not radius > 0.0:
        raise PathError(f"circle: radius must be > 0, got {radius!r}")
    depth = _number("circle", "depth", depth)
    cx, cy = _vector("circle", "center", center, 2)
    return ExpressionPath(
        "((x - cx)**2 + (y - cy)**2 - R**2) / (2*R)",
        "z - depth",
        params={"R": radius, "depth": depth, "cx": cx, "cy": cy},
        name="circle",
        sigma=sigma,
    )


_CATALOGUE: dict[str, Callable[..., ExpressionPath]] = {
    "circle": circle,
    "helix": helix,
    "line": line,
}


def builtin_paths() -> tuple[str, ...]:
    """Names of the built-in paths, for :func:`get_path`.

    Returns
    -------
    tuple of str
        The names, sorted.
    """
    return tuple(sorted(_CATALOGUE))


def get_path(name: str, **params: object) -> ExpressionPath:
    """Build a built-in path by name.

    Parameters
    ----------
    name : str
        One of :func:`builtin_paths` (``"circle"``, ``"helix"``, ``"line"``).
    **params
        Keyword arguments of that path's factory (for example ``k=4.0`` for the helix).

    Returns
    -------
    ExpressionPath
        The path.

    Raises
    ------
    PathError
        If the name is unknown (the message lists the known names), a parameter is unknown (the
        message lists the accepted ones) or a value is invalid.

    Examples
    --------
    >>> get_path("helix", k=4.0).name
    'helix'
    """
    factory = _CATALOGUE.get(name) if isinstance(name, str) else None
    if factory is None:
        raise PathError(f"unknown path {name!r}; known paths: {', '.join(builtin_paths())}")
    signature = inspect.signature(factory)
    try:
        signature.bind(**params)
    except TypeError:
        unknown = sorted(set(params) - set(signature.parameters))
        raise PathError(
            f"{name}: unknown parameter(s) {', '.join(unknown)}; accepted: "
            f"{', '.join(signature.parameters)}"
        ) from None
    return factory(**params)
