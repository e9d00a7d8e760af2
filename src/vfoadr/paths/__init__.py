"""Paths as the intersection of two level surfaces, S_d = {p : s1(p) = s2(p) = 0} (paper (10)).

A path gives, at any point, s_j, the gradients ∇s_j and the Hessians H_j, all exact.
:class:`ExpressionPath` parses expression strings safely and differentiates them with sympy;
:class:`CallablePath` wraps user functions. :func:`helix`, :func:`line` and :func:`circle` are
built in (:func:`get_path` builds them by name), :func:`waypoint_path` rounds a waypoint route
into two surfaces, and :func:`check_path` / :func:`check_point` test the paper's Assumptions 5-7
and Remark 3. :func:`trace_twin` traces a path into its :class:`ParametricTwin` (arc-length cubic
Hermite fit; imported on first use: it brings numba).
"""

from typing import TYPE_CHECKING

from vfoadr.paths._base import Path
from vfoadr.paths._builtins import builtin_paths, circle, get_path, helix, line
from vfoadr.paths._callable import CallablePath
from vfoadr.paths._check import PathCheck, check_path, check_point
from vfoadr.paths._expression import ExpressionPath
from vfoadr.paths._waypoints import waypoint_path

if TYPE_CHECKING:
    from vfoadr.paths.twin import ParametricTwin, trace_twin


def __getattr__(name: str) -> object:
    # the parser's tables are sympy objects: imported on first use, not with the package
    if name in ("ALLOWED_FUNCTIONS", "SYMBOLS"):
        from vfoadr.paths import _parser

        return getattr(_parser, name)
    if name in ("ParametricTwin", "trace_twin"):
        from vfoadr.paths import twin

        return getattr(twin, name)
    raise AttributeError(f"module 'vfoadr.paths' has no attribute {name!r}")


__all__ = [
    "ALLOWED_FUNCTIONS",
    "SYMBOLS",
    "CallablePath",
    "ExpressionPath",
    "ParametricTwin",
    "Path",
    "PathCheck",
    "builtin_paths",
    "check_path",
    "check_point",
    "circle",
    "get_path",
    "helix",
    "line",
    "trace_twin",
    "waypoint_path",
]
