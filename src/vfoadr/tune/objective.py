"""The tuner's objective: path error and control effort over a Monte Carlo, one batch per call.

For a candidate with runs i = 1..D (the draws of a study, or the single scenario), let e_i be
the window mean of ‖e_p‖ and u_i that of ‖Γτ‖ over the metric window ``window`` (the last one by
default, (90, 100] in the paper scenario), and n_stop the runs that did not complete. Then

    J = Q({e_i}) + λ Q({u_i}) + ρ n_stop,

with Q the statistic over the completed runs (``p95`` by default for D > 1, the mean for one
run; ``mean``, ``median``, ``max`` may be chosen), λ = ``effort_weight`` and ρ =
``stop_penalty``. When no run completes the Q terms are 0 and J = ρ D; a candidate the
controller refuses gets J = 2 ρ D.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError

__all__ = ["STATISTICS", "Objective", "Score"]

#: The statistics Q the objective may use.
STATISTICS = ("auto", "p95", "mean", "median", "max")


@dataclass(frozen=True)
class Score:
    """The objective of one candidate and its parts.

    Attributes
    ----------
    value : float
        J.
    e_p, tau : float
        Q of the window means of ‖e_p‖ and ‖Γτ‖ over the completed runs (NaN when none).
    stopped : int
        Runs that did not complete.
    runs : int
        Runs evaluated.
    """

    value: float
    e_p: float
    tau: float
    stopped: int
    runs: int

    def as_dict(self) -> dict[str, float | int]:
        """The score as plain numbers.

        Returns
        -------
        dict of str to float or int
            Keys ``objective`` (J), ``e_p``, ``tau``, ``stopped`` and ``runs``, as in the
            attributes.
        """
        return {
            "objective": self.value,
            "e_p": self.e_p,
            "tau": self.tau,
            "stopped": self.stopped,
            "runs": self.runs,
        }


@dataclass(frozen=True)
class Objective:
    """What the tuner minimises (see the module docstring).

    Parameters
    ----------
    statistic : str
        One of :data:`STATISTICS`; ``auto``: ``p95`` over several runs, ``mean`` for one.
    effort_weight : float
        λ on the control effort ‖Γτ‖ (default 0.01: 1 N of mean effort weighs as 1 cm of mean
        path error).
    stop_penalty : float
        ρ per run that did not complete.
    window : int
        Index of the metric window (default -1, the last).
    """

    statistic: str = "auto"
    effort_weight: float = 0.01
    stop_penalty: float = 10.0
    window: int = -1

    def __post_init__(self) -> None:
        if self.statistic not in STATISTICS:
            raise ParameterError(
                "objective.statistic",
                f"must be one of {', '.join(STATISTICS)}, got {self.statistic!r}",
            )
        for name in ("effort_weight", "stop_penalty"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"objective.{name}", f"must be a finite number, got {v!r}")
            if v < 0:
                raise ParameterError(f"objective.{name}", f"must be >= 0, got {v!r}")

    def resolved(self, runs: int) -> str:
        """The statistic used for ``runs`` runs.

        Parameters
        ----------
        runs : int
            Number of runs per candidate.

        Returns
        -------
        str
            ``statistic``, with ``auto`` resolved: ``p95`` for more than one run, else
            ``mean``.
        """
        if self.statistic == "auto":
            return "p95" if runs > 1 else "mean"
        return self.statistic

    def describe(self, runs: int) -> str:
        """The objective as one line of text.

        Parameters
        ----------
        runs : int
            Number of runs per candidate (resolves the ``auto`` statistic, and is stated).

        Returns
        -------
        str
            The formula of J with the statistic, the weights and the metric window filled in.
        """
        q = self.resolved(runs)
        return (
            f"J = {q}(‖e_p‖) + {self.effort_weight:g}·{q}(‖Γτ‖) + {self.stop_penalty:g}·stops, "
            f"window means over metric window {self.window}, {runs} run(s) per candidate"
        )

    def _stat(self, x: np.ndarray, q: str) -> float:
        if x.size == 0:
            return math.nan
        if q == "p95":
            return float(np.percentile(x, 95))
        if q == "median":
            return float(np.median(x))
        if q == "max":
            return float(np.max(x))
        return float(np.mean(x))

    def score(self, metrics: Sequence[dict[str, Any]], status: Sequence[str]) -> Score:
        """The objective of one candidate from its runs' metrics.

        Parameters
        ----------
        metrics : sequence of dict
            Per run, as :attr:`vfoadr.engine.BatchResult.metrics`.
        status : sequence of str
            Per run, ``"completed"`` or the stop cause.

        Returns
        -------
        Score
            J and its parts; a run whose status is not ``"completed"``, or whose window means
            are not finite, counts as stopped.
        """
        e, u = [], []
        stopped = 0
        for m, st in zip(metrics, status, strict=True):
            wins = list(m["window_means"].values())
            w = wins[self.window]
            if st != "completed" or not (math.isfinite(w["e_p"]) and math.isfinite(w["tau"])):
                stopped += 1
                continue
            e.append(w["e_p"])
            u.append(w["tau"])
        n = len(status)
        q = self.resolved(n)
        qe, qu = self._stat(np.array(e), q), self._stat(np.array(u), q)
        value = self.stop_penalty * stopped
        if e:
            value += qe + self.effort_weight * qu
        return Score(float(value), qe, qu, stopped, n)

    def refused(self, runs: int) -> Score:
        """The score of a candidate the controller refuses.

        Parameters
        ----------
        runs : int
            Number of runs the candidate would have had.

        Returns
        -------
        Score
            J = 2 ρ max(runs, 1), every run counted as stopped, NaN path error and effort.
        """
        return Score(2.0 * self.stop_penalty * max(runs, 1), math.nan, math.nan, runs, runs)
