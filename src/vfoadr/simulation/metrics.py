"""Metrics of the paper's Table 2 (SPEC §6) and the offline distance to the path.

Window averages are means over the controller samples with t₁ < t_k <= t₂ of ‖e_p‖, ‖e_o‖,
|e_φ|, |e_θa|, |e_ψa|, ‖ν_c‖ and ‖Γτ‖; ultimate bounds are the sup over t ∈ [t₁, t₂] of ‖e_2π‖ =
‖[e_p; e_o]‖ and ‖e_p‖. The closed loop accumulates them over every sample
(:class:`MetricAccumulator`); :func:`table2_metrics` computes the same from a logged result.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .results import SimulationResult

__all__ = [
    "METRIC_LABELS",
    "PAPER_TABLE2",
    "MetricAccumulator",
    "Windows",
    "distance_to_path",
    "table2_metrics",
    "window_label",
]

Array = NDArray[np.float64]

#: Signal keys of the window averages and how the paper names them.
METRIC_LABELS: dict[str, str] = {
    "e_p": "‖e_p‖",
    "e_o": "‖e_o‖",
    "e_phi": "|e_φ|",
    "e_theta_a": "|e_θa|",
    "e_psi_a": "|e_ψa|",
    "nu_c": "‖ν_c‖",
    "tau": "‖Γτ‖",
}

#: The paper's Table 2 (its vehicle is unknown: compare orders and trends, not digits).
PAPER_TABLE2: dict[str, Any] = {
    "window_means": {
        "(40, 50]": {
            "e_p": 0.0865,
            "e_o": 0.5375,
            "e_phi": 0.0001,
            "e_theta_a": 2.0562,
            "e_psi_a": 1.0280,
            "nu_c": 0.2043,
            "tau": 0.2313,
        },
        "(90, 100]": {
            "e_p": 0.0083,
            "e_o": 0.5750,
            "e_phi": 0.0001,
            "e_theta_a": 0.0117,
            "e_psi_a": 0.0063,
            "nu_c": 0.1340,
            "tau": 0.0906,
        },
    },
    "sup": {"e_2pi": 0.6034, "e_p": 0.0135},
    "notes": {"(90, 100].e_phi": "< 0.0001 in the paper"},
}


def window_label(t1: float, t2: float) -> str:
    """Label ``"(t1, t2]"`` of an averaging window."""
    return f"({t1:g}, {t2:g}]"


@dataclass(frozen=True)
class Windows:
    """Metric windows.

    Parameters
    ----------
    averages : sequence of (t1, t2)
        Half-open windows (t1, t2] for the averages.
    sup : (t1, t2)
        Closed window [t1, t2] of the ultimate bounds.
    t_off : float or None
        Remark-8 freezes are counted separately after this time (s); None (default): after
        the controller's own ``t_off``.
    """

    averages: Sequence[tuple[float, float]] = ((40.0, 50.0), (90.0, 100.0))
    sup: tuple[float, float] = (90.0, 100.0)
    t_off: float | None = None


class MetricAccumulator:
    """Running sums for the Table-2 metrics, fed once per controller sample.

    Parameters
    ----------
    windows : Windows
        Where to average and where to take the sup.
    """

    def __init__(self, windows: Windows) -> None:
        self.windows = windows
        self._sums = np.zeros((len(windows.averages), len(METRIC_LABELS)))
        self._counts = np.zeros(len(windows.averages), dtype=np.int64)
        self._sup_e2pi = -math.inf
        self._sup_ep = -math.inf
        self.freeze_count = 0
        self.freeze_after_t_off = 0

    def add(
        self,
        t: float,
        e_p: Array,
        e_o: Array,
        e_theta_a: float,
        e_psi_a: float,
        nu_c: Array,
        tau_applied: Array,
        frozen: bool,
    ) -> None:
        """Account for one sample (arguments as in :class:`~vfoadr.control.StepDiagnostics`)."""
        ep2 = float(e_p @ e_p)
        eo2 = float(e_o @ e_o)
        for i, (t1, t2) in enumerate(self.windows.averages):
            if t1 < t <= t2:
                self._sums[i] += (
                    math.sqrt(ep2),
                    math.sqrt(eo2),
                    abs(e_o[0]),
                    abs(e_theta_a),
                    abs(e_psi_a),
                    math.sqrt(float(nu_c @ nu_c)),
                    math.sqrt(float(tau_applied @ tau_applied)),
                )
                self._counts[i] += 1
        s1, s2 = self.windows.sup
        if s1 <= t <= s2:
            self._sup_e2pi = max(self._sup_e2pi, math.sqrt(ep2 + eo2))
            self._sup_ep = max(self._sup_ep, math.sqrt(ep2))
        if frozen:
            self.freeze_count += 1
            if t > self.windows.t_off:
                self.freeze_after_t_off += 1

    def result(self) -> dict[str, Any]:
        """The metrics as a JSON-serialisable dict (NaN where a window saw no sample)."""
        means = {}
        for i, (t1, t2) in enumerate(self.windows.averages):
            c = self._counts[i]
            vals = self._sums[i] / c if c else np.full(len(METRIC_LABELS), math.nan)
            means[window_label(t1, t2)] = {
                k: float(v) for k, v in zip(METRIC_LABELS, vals, strict=True)
            }
        nan_if_empty = lambda v: v if v != -math.inf else math.nan  # noqa: E731
        return {
            "window_means": means,
            "sup": {
                "e_2pi": nan_if_empty(self._sup_e2pi),
                "e_p": nan_if_empty(self._sup_ep),
                "window": window_label(*self.windows.sup).replace("(", "["),
            },
            "freeze_count": int(self.freeze_count),
            "freeze_after_t_off": int(self.freeze_after_t_off),
        }


def table2_metrics(result: SimulationResult, windows: Windows | None = None) -> dict[str, Any]:
    """Table-2 metrics computed from a logged closed-loop result.

    Equal to the accumulated ``result.attrs["metrics"]`` when the result was logged without
    decimation.

    Parameters
    ----------
    result : SimulationResult
        A closed-loop result (signals ``e_p``, ``e_o``, ``e_aux``, ``nu_c``, ``tau``, ``flags``).
    windows : Windows, optional
        Default: the paper's.

    Returns
    -------
    dict
    """
    acc = MetricAccumulator(windows or Windows())
    e_p, e_o, aux = result["e_p"], result["e_o"], result["e_aux"]
    nu_c, tau, flags = result["nu_c"], result["tau"], result["flags"]
    for k, t in enumerate(result.t):
        acc.add(float(t), e_p[k], e_o[k], aux[k, 0], aux[k, 1], nu_c[k], tau[k], flags[k, 0] > 0.5)
    return acc.result()


def distance_to_path(result: SimulationResult, path: Any) -> Array:
    """Euclidean distance from the logged positions to the path (offline, for reporting).

    Parameters
    ----------
    result : SimulationResult
        Any result with the ``eta`` signal.
    path : Path
        A :class:`vfoadr.paths.Path` (needs ``distance_many``).

    Returns
    -------
    ndarray, shape (N,)
    """
    return np.asarray(path.distance_many(result["eta"][:, :3]), dtype=float)
