"""Figures of a study: metric distributions, the e_p(t) envelope, the worst runs' 3D paths."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .store import StudyStore

__all__ = ["plot_distributions", "plot_envelope", "plot_worst_paths", "save_study_figures"]


def plot_distributions(table: Any) -> Figure:
    """Histograms of the ‖e_p‖ and ‖Γτ‖ window averages over the completed runs.

    Parameters
    ----------
    table : pandas.DataFrame
        The study table.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels (‖e_p‖, ‖Γτ‖), one histogram per metric window; log-spaced bins when the
        values span more than a factor 30.
    """
    from matplotlib.figure import Figure

    ok = table[table["status"] == "completed"]
    panels = [("e_p", "‖e_p‖ window average [-]"), ("tau", "‖Γτ‖ window average")]
    fig = Figure(figsize=(10, 4), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, (key, label) in zip(axes, panels, strict=True):
        cols = sorted(c for c in ok.columns if c.startswith(f"{key}_"))
        data = {c: ok[c].to_numpy(dtype=float) for c in cols}
        data = {c: v[np.isfinite(v)] for c, v in data.items()}
        allv = np.concatenate(list(data.values())) if data else np.array([])
        # heavy tails are common (a few poor runs): log-spaced bins once values span decades
        logx = allv.size > 0 and allv.min() > 0 and allv.max() / allv.min() > 30
        nb = min(30, max(5, allv.size // 4)) if allv.size else 5
        bins = (
            np.geomspace(allv.min(), allv.max(), nb + 1)
            if logx
            else (np.linspace(allv.min(), allv.max(), nb + 1) if allv.size else nb)
        )
        for col, vals in data.items():
            if vals.size:
                win = col[len(key) + 1 :].replace("_", ", ").replace("p", ".")
                ax.hist(vals, bins=bins, alpha=0.6, label=f"({win}]")
        if logx:
            ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(title="window (s)")
    fig.suptitle(f"Distribution over {len(ok)} completed runs (metrics of the true state)")
    return fig


def plot_envelope(store: StudyStore, table: Any) -> Figure:
    """Envelope of ‖e_p‖(t) over the runs: median, 5-95 % band and maximum (log scale).

    Parameters
    ----------
    store : StudyStore
        The study's folder, read for the saved ‖e_p‖(t) series.
    table : pandas.DataFrame
        The study table (one row per run: ``index``, ``status``, the metric columns), as
        :func:`~vfoadr.studies.study.reduce_study` builds it.

    Returns
    -------
    matplotlib.figure.Figure
        One panel; runs without a readable series are left out, and runs that stopped early
        count only while they ran.
    """
    from matplotlib.figure import Figure

    loaded = [store.series(int(i)) for i in table["index"]]
    series = [s for s in loaded if s is not None and len(s["t"]) > 1]
    fig = Figure(figsize=(10, 4), layout="constrained")
    ax = fig.subplots()
    if series:
        # runs that stopped early are padded with NaN: the band covers the runs still going
        longest = max(series, key=lambda s: len(s["t"]))
        t = longest["t"]
        E = np.full((len(series), len(t)), np.nan)
        for i, s in enumerate(series):
            E[i, : len(s["e_p"])] = s["e_p"][: len(t)]
        ax.fill_between(
            t, np.nanpercentile(E, 5, 0), np.nanpercentile(E, 95, 0), alpha=0.3, label="5-95 %"
        )
        ax.plot(t, np.nanmedian(E, 0), label="median")
        ax.plot(t, np.nanmax(E, 0), lw=0.8, ls="--", label="max")
        ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖e_p‖ [-]")
    ax.grid(alpha=0.3, which="both")
    if series:
        ax.legend()
    ax.set_title(f"Envelope of ‖e_p‖(t) of the true state over {len(series)} runs")
    return fig


def plot_worst_paths(store: StudyStore, table: Any, n: int = 3) -> Figure:
    """3D paths of the worst runs (failed first, then by ‖e_p‖ over the last window).

    Parameters
    ----------
    store : StudyStore
        The study's folder, read for the saved position series.
    table : pandas.DataFrame
        The study table (one row per run: ``index``, ``status``, the metric columns), as
        :func:`~vfoadr.studies.study.reduce_study` builds it.
    n : int
        How many runs (default 3); runs without a readable series are skipped, not replaced.

    Returns
    -------
    matplotlib.figure.Figure
        One 3D panel, z pointing down.
    """
    from matplotlib.figure import Figure

    ep_cols = [c for c in table.columns if c.startswith("e_p_")]
    key = ep_cols[-1] if ep_cols else None
    failed = table[table["status"] != "completed"]
    ok = table[table["status"] == "completed"]
    if key:
        ok = ok.sort_values(key, ascending=False)
    worst = list(failed["index"]) + list(ok["index"])
    fig = Figure(figsize=(7, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    for idx in worst[:n]:
        s = store.series(int(idx))
        if s is None or len(s["t"]) == 0:
            continue
        row = table[table["index"] == idx].iloc[0]
        ax.plot(s["x"], s["y"], s["z"], lw=1, label=f"run {idx} ({row['status']})")
    ax.invert_zaxis()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z (down) [m]")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    ax.set_title("Worst runs")
    return fig


def save_study_figures(store: StudyStore, table: Any, dpi: int = 110) -> list[Path]:
    """Write ``fig_distributions.png``, ``fig_envelope.png``, ``fig_worst_paths.png``.

    Parameters
    ----------
    store : StudyStore
        The study's folder, where the figures are written (its root).
    table : pandas.DataFrame
        The study table (one row per run: ``index``, ``status``, the metric columns), as
        :func:`~vfoadr.studies.study.reduce_study` builds it.
    dpi : int
        Resolution of the figures, in dots per inch (default 110).

    Returns
    -------
    list of Path
        The three files written (each written to a temporary name, then renamed).
    """
    from ..simulation.results import atomic_write

    out = []
    for name, fig in (
        ("fig_distributions.png", plot_distributions(table)),
        ("fig_envelope.png", plot_envelope(store, table)),
        ("fig_worst_paths.png", plot_worst_paths(store, table)),
    ):
        path = store.root / name
        with atomic_write(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format="png")
        out.append(path)
    return out
