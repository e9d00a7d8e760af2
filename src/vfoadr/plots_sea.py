"""Figures of a run in a sea (SPEC §22): the surface above the vehicle, the loads, the errors.

=========================  =======================================================================
:func:`plot_sea`           the surface elevation above the hull with the hull's depth, the
                           Froude-Krylov force and moment in {B}, and the true path error
:func:`save_sea_figures`   it as a PNG file (:data:`SEA_FIGURE_NAMES`)
=========================  =======================================================================

The sea's values are computed afresh at each logged sample from the realisation
(:func:`vfoadr.waves.sea_at_hull`). Same conventions as :mod:`vfoadr.plots`: plain ``Figure``
objects, no pyplot state.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .plot_helpers import (
    figure_title,
    finish_time_axes,
    new_figure,
    panel_title,
    plot_line,
    stacked_axes,
    write_pngs,
)
from .waves import WaveLoads, sea_at_hull

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .simulation.results import SimulationResult

__all__ = ["SEA_FIGURE_NAMES", "plot_sea", "save_sea_figures"]

#: File names written by :func:`save_sea_figures`, in order.
SEA_FIGURE_NAMES: tuple[str, ...] = ("sea.png",)
_COLORS = ("tab:blue", "tab:orange", "tab:green")


def plot_sea(result: SimulationResult, loads: WaveLoads, spheroid: Any) -> Figure:
    """The sea at the hull along the run, beside the true path error.

    Parameters
    ----------
    result : SimulationResult
        A run with ``eta`` and ``e_p`` (the true errors).
    loads : WaveLoads
        The run's sea.
    spheroid : SpheroidHull
        The hull's spheroid (``a``, ``b``, ``rho``).

    Returns
    -------
    matplotlib.figure.Figure
        Four axes: ζ above the hull and −z of the hull (m, up), the Froude-Krylov force (N) and
        moment (N m) in {B}, and ‖e_p‖ (m).
    """
    t = np.asarray(result.t, dtype=float)
    eta = np.asarray(result["eta"], dtype=float)
    s = sea_at_hull(loads, (spheroid.a, spheroid.b), spheroid.rho, t, eta)
    fig = new_figure(9.0, 9.0)
    axes = stacked_axes(fig, 4)
    plot_line(axes[0], t, s["elevation"], color="tab:blue", linewidth=1.0, label=r"$\zeta$")
    plot_line(axes[0], t, -eta[:, 2], color="tab:orange", linewidth=1.2, label=r"$-z$")
    axes[0].set_ylabel("up [m]")
    panel_title(axes[0], "Surface above the vehicle and its depth")
    for ax, key, names, unit, what in (
        (axes[1], "force", "XYZ", "[N]", "force"),
        (axes[2], "moment", "KMN", "[N m]", "moment"),
    ):
        for i, (name, color) in enumerate(zip(names, _COLORS, strict=True)):
            plot_line(ax, t, s[key][:, i], color=color, linewidth=1.0, label=f"${name}$")
        ax.set_ylabel(unit)
        panel_title(ax, f"Froude-Krylov {what} in {{B}}")
    e_p = np.linalg.norm(np.asarray(result["e_p"], dtype=float), axis=1)
    plot_line(axes[3], t, e_p, color="tab:red", linewidth=1.0, label=r"$\|e_p\|$ (true)")
    axes[3].set_ylabel("[m]")
    panel_title(axes[3], "Path error")
    finish_time_axes(axes, t)
    figure_title(fig, result, "sea")
    return fig


def save_sea_figures(
    result: SimulationResult,
    outdir: str | os.PathLike[str],
    loads: WaveLoads,
    spheroid: Any,
    dpi: int = 120,
) -> list[Path]:
    """Write :func:`plot_sea` as a PNG file.

    Parameters
    ----------
    result : SimulationResult
        A run in a sea.
    outdir : path-like
        Output folder (created if missing).
    loads : WaveLoads
        The run's sea.
    spheroid : SpheroidHull
        The hull's spheroid.
    dpi : int
        Resolution of the PNG file, in dots per inch (default 120).

    Returns
    -------
    list of pathlib.Path
        The file of :data:`SEA_FIGURE_NAMES`.
    """
    return write_pngs(outdir, SEA_FIGURE_NAMES, (lambda: plot_sea(result, loads, spheroid),), dpi)
