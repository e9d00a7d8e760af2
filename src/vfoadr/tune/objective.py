"""The tuner's objective: path error and control effort over a Monte Carlo, one batch per call.

For a candidate with runs i = 1..D (the draws of a study, or the single scenario), let e_i be
the window mean of ‖e_p‖ and u_i that of ‖Γτ‖ over the metric window ``window`` (the last one by
default, (90, 100] in the paper scenario), and n_stop the runs that did not complete. Then

    J = Q({e_i}) + λ Q({u_i}) + ρ n_stop,

with Q the statistic over the completed runs (``p95`` by default for D > 1, the mean for one
run; ``mean``, ``median``, ``max`` may be chosen), λ = ``effort_weight`` and ρ =
``stop_penalty``. When no run completes the Q terms are 0 and J = ρ D; a candidate the
controller refuses gets J = 2 ρ D.

With a noise-off weight μ > 0 each candidate is also run once on the scenario with ideal
sensing (:func:`vfoadr.tune.tuner.ideal_scenario`), e_off and u_off its window means, and

    J += μ (e_off + λ u_off),

or J += ρ when that run does not complete; settings tuned for noise then do not chatter
without it.

A path followed slowly has small errors too: with a speed floor v_min > 0 (``min_speed``;
:func:`~vfoadr.tune.tuner.tune` sets 0.9 u_d, the controller's desired speed, when it is None)
each completed run whose window mean of the speed along the path v_i (``v_path``, SPEC §6) is
below v_min adds ρ (1 − v_i / v_min): a run at a seventh of the speed weighs almost as a
stopped one, so the search cannot buy small errors by slowing the vehicle down (the command
scaling of SPEC §5.1 does that when ν̄_c is noisy). The noise-off run gets the same term.
A run that lost its path or crawled (SPEC §6.2) counts as a stopped one.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError

__all__ = ["SPEED_FRACTION", "STATISTICS", "Objective", "RunPart", "Score"]

#: The statistics Q the objective may use.
STATISTICS = ("auto", "p95", "mean", "median", "max")

#: One run's window means (e, u, v) of ‖e_p‖, ‖Γτ‖ and the speed along the path (NaN when the
#: metrics have none), or None for a run that stopped.
RunPart = tuple[float, float, float] | None
#: The speed floor :func:`~vfoadr.tune.tuner.tune` sets when ``min_speed`` is None: this
#: fraction of the controller's desired speed u_d.
SPEED_FRACTION = 0.9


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
    e_p95, tau_p95, e_median, tau_median : float
        The 95th percentile and the median of the same window means (whatever Q is; NaN when
        no run completed).
    e_off, tau_off : float
        The window means of the noise-off run (NaN when there was none, or it stopped).
    v_median : float
        The median of the runs' window means of the speed along the path (m/s; NaN when no
        run completed).
    slow : float
        Σ max(0, 1 − v_i / v_min) over the completed runs (0 without a speed floor).
    """

    value: float
    e_p: float
    tau: float
    stopped: int
    runs: int
    e_p95: float = math.nan
    tau_p95: float = math.nan
    e_median: float = math.nan
    tau_median: float = math.nan
    e_off: float = math.nan
    tau_off: float = math.nan
    v_median: float = math.nan
    slow: float = 0.0

    def as_dict(self) -> dict[str, float | int]:
        """The score as plain numbers.

        Returns
        -------
        dict of str to float or int
            Keys ``objective`` (J), ``e_p``, ``tau``, ``stopped``, ``runs``, ``e_p95``,
            ``tau_p95``, ``e_median``, ``tau_median``, ``e_off``, ``tau_off``, ``v_median``
            and ``slow``, as in the attributes.
        """
        return {
            "objective": self.value,
            "e_p": self.e_p,
            "tau": self.tau,
            "stopped": self.stopped,
            "runs": self.runs,
            "e_p95": self.e_p95,
            "tau_p95": self.tau_p95,
            "e_median": self.e_median,
            "tau_median": self.tau_median,
            "e_off": self.e_off,
            "tau_off": self.tau_off,
            "v_median": self.v_median,
            "slow": self.slow,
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
    noise_off_weight : float
        μ on the noise-off run's e_off + λ u_off (default 0: no noise-off run).
    min_speed : float or None
        The speed floor v_min (m/s) along the path; 0: none; None (default): set by
        :func:`~vfoadr.tune.tuner.tune` to :data:`SPEED_FRACTION` × the controller's u_d.
    """

    statistic: str = "auto"
    effort_weight: float = 0.01
    stop_penalty: float = 10.0
    window: int = -1
    noise_off_weight: float = 0.0
    min_speed: float | None = None

    def __post_init__(self) -> None:
        if self.statistic not in STATISTICS:
            raise ParameterError(
                "objective.statistic",
                f"must be one of {', '.join(STATISTICS)}, got {self.statistic!r}",
            )
        for name in ("effort_weight", "stop_penalty", "noise_off_weight"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError(f"objective.{name}", f"must be a finite number, got {v!r}")
            if v < 0:
                raise ParameterError(f"objective.{name}", f"must be >= 0, got {v!r}")
        v = self.min_speed
        if v is not None:
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ParameterError("objective.min_speed", f"must be a finite number, got {v!r}")
            if v < 0:
                raise ParameterError("objective.min_speed", f"must be >= 0 m/s, got {v!r}")

    def with_speed_of(self, u_d: float) -> Objective:
        """The objective with its speed floor resolved against a desired speed.

        Parameters
        ----------
        u_d : float
            The controller's desired speed along the path (m/s).

        Returns
        -------
        Objective
            This one when ``min_speed`` is set; else a copy with ``min_speed`` =
            :data:`SPEED_FRACTION` · ``|u_d|``.
        """
        if self.min_speed is not None:
            return self
        return dataclasses.replace(self, min_speed=SPEED_FRACTION * abs(float(u_d)))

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
        lam = f"{self.effort_weight:g}"
        off = ""
        if self.noise_off_weight > 0:
            off = f" + {self.noise_off_weight:g}·(e_off + {lam}·u_off) of the noise-off run"
        if self.min_speed:
            off += f" + {self.stop_penalty:g}·Σ max(0, 1 − v_path/{self.min_speed:g} m/s)"
        return (
            f"J = {q}(‖e_p‖) + {lam}·{q}(‖Γτ‖) + {self.stop_penalty:g}·stops{off}, "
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

    def part(self, metrics: dict[str, Any], status: str) -> RunPart:
        """One run's window means, or None when it counts as stopped.

        Parameters
        ----------
        metrics : dict
            The run's metrics, as an entry of :attr:`vfoadr.engine.BatchResult.metrics`.
        status : str
            ``"completed"``, the stop cause, or ``"lost-path"`` / ``"crawl"`` for a run that
            lost its path (SPEC §6.2).

        Returns
        -------
        tuple of float or None
            ``(e, u, v)``, the means of ‖e_p‖, ‖Γτ‖ and the speed along the path over the
            metric window (v NaN when the metrics have none); None when the status is not
            ``"completed"`` (a stop, or a lost path: each weighs ρ) or the mean of ‖e_p‖ or
            ‖Γτ‖ is not finite.
        """
        w = list(metrics["window_means"].values())[self.window]
        if status != "completed" or not (math.isfinite(w["e_p"]) and math.isfinite(w["tau"])):
            return None
        return (float(w["e_p"]), float(w["tau"]), float(w.get("v_path", math.nan)))

    def _slow(self, v: float) -> float:
        # a speed that is not finite counts as no progress
        vmin = self.min_speed or 0.0
        if vmin <= 0.0:
            return 0.0
        return 1.0 if not math.isfinite(v) else max(0.0, 1.0 - v / vmin)

    def from_parts(self, parts: Sequence[RunPart], off: RunPart | bool = False) -> Score:
        """The objective of one candidate from its runs' window means.

        Parameters
        ----------
        parts : sequence
            Per run, ``(e, u)`` or None for a stopped run (see :meth:`part`).
        off : tuple, None or False
            The noise-off run's ``(e_off, u_off)``, None when it stopped, False when there was
            none (then no noise-off term, whatever ``noise_off_weight``).

        Returns
        -------
        Score
            J and its parts.
        """
        done = [p for p in parts if p is not None]
        stopped = len(parts) - len(done)
        e = np.array([p[0] for p in done])
        u = np.array([p[1] for p in done])
        q = self.resolved(len(parts))
        qe, qu = self._stat(e, q), self._stat(u, q)
        slow = sum(self._slow(p[2]) for p in done)
        value = self.stop_penalty * (stopped + slow)
        if done:
            value += qe + self.effort_weight * qu
        e_off, tau_off = (off[0], off[1]) if isinstance(off, tuple) else (math.nan, math.nan)
        if off is not False and self.noise_off_weight > 0:
            if isinstance(off, tuple):
                value += self.noise_off_weight * (e_off + self.effort_weight * tau_off)
                value += self.stop_penalty * self._slow(off[2])
            else:  # the noise-off run stopped
                value += self.stop_penalty
        return Score(
            float(value),
            qe,
            qu,
            stopped,
            len(parts),
            self._stat(e, "p95"),
            self._stat(u, "p95"),
            self._stat(e, "median"),
            self._stat(u, "median"),
            e_off,
            tau_off,
            self._stat(np.array([p[2] for p in done]), "median"),
            float(slow),
        )

    def score(
        self,
        metrics: Sequence[dict[str, Any]],
        status: Sequence[str],
        off: RunPart | bool = False,
    ) -> Score:
        """The objective of one candidate from its runs' metrics.

        Parameters
        ----------
        metrics : sequence of dict
            Per run, as :attr:`vfoadr.engine.BatchResult.metrics`.
        status : sequence of str
            Per run, ``"completed"`` or the stop cause.
        off : tuple, None or False
            The noise-off run's window means (see :meth:`from_parts`; default: none).

        Returns
        -------
        Score
            J and its parts; a run whose status is not ``"completed"``, or whose window means
            are not finite, counts as stopped.
        """
        parts = [self.part(m, st) for m, st in zip(metrics, status, strict=True)]
        return self.from_parts(parts, off)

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
