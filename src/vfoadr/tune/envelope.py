"""The noise envelope: path error and control effort against the noise level, per gain set.

Reads the run tables of studies that vary ``disturbances.noise.white_std`` (the built-in
``noise-envelope`` and ``noise-envelope-tuned``) and reduces them per noise level: the median
and 95th percentile over the runs of the last window's mean ‖e_p‖ and ‖Γτ‖, and the runs that
stopped.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..core.status import LOST_CAUSES
from ..errors import ScenarioError

__all__ = ["NOISE_COLUMN", "envelope_rows", "plot_noise_envelope", "save_noise_envelope"]

#: The input column of the varied noise level in a study's run table.
NOISE_COLUMN = "in.disturbances.noise.white_std"


def _table(folder: str | Path) -> Any:
    import pandas as pd

    csv = Path(folder) / "runs.csv"
    if not csv.is_file():
        raise ScenarioError(f"{folder}: no runs.csv (run the study first: vfoadr study run ...)")
    table = pd.read_csv(csv)
    if NOISE_COLUMN not in table.columns:
        raise ScenarioError(f"{folder}: the study does not vary disturbances.noise.white_std")
    return table


def envelope_rows(table: Any, window: str | None = None) -> list[dict[str, float]]:
    """Per noise level (position σ, the first entry): median, p95, worst of ‖e_p‖ and ‖Γτ‖.

    A run that ran to its end but lost its path or crawled (SPEC §6.2) is in the statistics and
    counted in ``lost``; a run that stopped early is not, and is counted in ``stopped``.

    Parameters
    ----------
    table : pandas.DataFrame
        A study's run table.
    window : str, optional
        Column suffix of the metric window (default the last ``e_p_*`` column, ``90_100``).

    Returns
    -------
    list of dict
        Sorted by the level: ``sigma``, ``runs``, ``stopped``, ``lost``, ``e_p_p50``,
        ``e_p_p95``, ``e_p_max``, ``tau_p50``, ``tau_p95``, ``tau_max``.
    """
    if window is None:
        cols = [c for c in table.columns if c.startswith("e_p_")]
        if not cols:
            raise ScenarioError("the run table has no e_p_* metric column")
        window = cols[-1][len("e_p_") :]
    levels: dict[float, list[int]] = {}
    for i, v in enumerate(table[NOISE_COLUMN]):
        vals = json.loads(v) if isinstance(v, str) else [v]
        levels.setdefault(float(vals[0]), []).append(i)
    out = []
    for sigma in sorted(levels):
        sub = table.iloc[levels[sigma]]
        lost = sub["status"].isin(LOST_CAUSES)
        ok = (sub["status"] == "completed") | lost
        e = sub.loc[ok, f"e_p_{window}"].to_numpy(dtype=float)
        u = sub.loc[ok, f"tau_{window}"].to_numpy(dtype=float)

        def q(x: np.ndarray, p: float) -> float:
            return float(np.percentile(x, p)) if x.size else math.nan

        out.append(
            {
                "sigma": sigma,
                "runs": float(len(sub)),
                "stopped": float((~ok).sum()),
                "lost": float(lost.sum()),
                "e_p_p50": q(e, 50),
                "e_p_p95": q(e, 95),
                "e_p_max": q(e, 100),
                "tau_p50": q(u, 50),
                "tau_p95": q(u, 95),
                "tau_max": q(u, 100),
            }
        )
    return out


def plot_noise_envelope(rows: Mapping[str, list[dict[str, float]]]) -> Any:
    """‖e_p‖ and ‖Γτ‖ (median, worst run) against the position noise σ, per gain set.

    A level where runs lost their path or crawled (SPEC §6.2) is ringed in red on the median.

    Parameters
    ----------
    rows : mapping of str to list of dict
        Gain-set label (shown in the legend) -> its rows from :func:`envelope_rows`.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels, ‖e_p‖ and ‖Γτ‖, on a log y axis and a symlog σ axis (σ = 0 shown).
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4), layout="constrained")
    axes = fig.subplots(1, 2)
    ringed = False
    for k, (label, rr) in enumerate(rows.items()):
        s = [r["sigma"] for r in rr]
        color = f"C{k}"
        lost = [r.get("lost", 0.0) > 0 for r in rr]
        for ax, key in zip(axes, ("e_p", "tau"), strict=True):
            med = [r[f"{key}_p50"] for r in rr]
            ax.plot(s, med, "o-", color=color, label=f"{label}: median")
            ax.plot(s, [r[f"{key}_max"] for r in rr], "v--", color=color, label=f"{label}: worst")
            ring = [(x, y) for x, y, bad in zip(s, med, lost, strict=True) if bad]
            if ring:
                ax.plot(
                    *zip(*ring, strict=True),
                    "o",
                    mfc="none",
                    mec="red",
                    ms=11,
                    label=None if ringed else "runs lost or crawling (SPEC §6.2)",
                )
        ringed = ringed or any(lost)
    for ax, name in zip(
        axes, ("mean ‖e_p‖ (true), last window [m]", "mean ‖Γτ‖, last window"), strict=True
    ):
        # symlog: σ = 0 (noise off) sits on the axis next to the log-spaced levels
        ax.set_xscale("symlog", linthresh=1e-6)
        ax.set_xlim(left=0.0)
        ax.set_yscale("log")
        ax.set_xlabel("η noise σ, position [m] (attitude σ in proportion)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.suptitle("Noise envelope of the paper scenario (errors of the true state)")
    return fig


def save_noise_envelope(
    folders: Mapping[str, str | Path], outfile: str | Path, dpi: int = 110
) -> list[dict[str, Any]]:
    """Write the noise-envelope figure of several study folders; return the reduced rows.

    Parameters
    ----------
    folders : mapping of str to path-like
        Gain-set label -> the output folder of a study run (holding its ``runs.csv``) that
        varies ``disturbances.noise.white_std``.
    outfile : path-like
        PNG file.
    dpi : int
        Resolution of the figure, in dots per inch (default 110).

    Returns
    -------
    list of dict
        One row per gain set and level (with ``gains``).

    Raises
    ------
    ScenarioError
        When a folder has no ``runs.csv``, its study does not vary the noise level, or its
        table has no ``e_p_*`` metric column.
    """
    rows = {label: envelope_rows(_table(f)) for label, f in folders.items()}
    plot_noise_envelope(rows).savefig(Path(outfile), dpi=dpi)
    return [{"gains": label, **r} for label, rr in rows.items() for r in rr]
