"""Oracle: the Table-2 metric accumulator of the project's reference, frozen."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
LABELS = ("e_p", "e_o", "e_phi", "e_theta_a", "e_psi_a", "nu_c", "tau")


def window_label(t1: float, t2: float) -> str:
    """Label ``"(t1, t2]"`` of an averaging window."""
    return f"({t1:g}, {t2:g}]"


class MetricAccumulator:
    """Running sums for the Table-2 metrics, fed once per controller sample.

    Parameters
    ----------
    windows : Windows
        Where to average and where to take the sup.
    """

    def __init__(self, averages, sup, t_off: float) -> None:
        self.averages = list(averages)
        self.sup = tuple(sup)
        self.t_off = t_off
        self._sums = np.zeros((len(self.averages), len(LABELS)))
        self._counts = np.zeros(len(self.averages), dtype=np.int64)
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
        for i, (t1, t2) in enumerate(self.averages):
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
        s1, s2 = self.sup
        if s1 <= t <= s2:
            self._sup_e2pi = max(self._sup_e2pi, math.sqrt(ep2 + eo2))
            self._sup_ep = max(self._sup_ep, math.sqrt(ep2))
        if frozen:
            self.freeze_count += 1
            if t > self.t_off:
                self.freeze_after_t_off += 1

    def result(self) -> dict[str, Any]:
        """The metrics as a JSON-serialisable dict (NaN where a window saw no sample)."""
        means = {}
        for i, (t1, t2) in enumerate(self.averages):
            c = self._counts[i]
            vals = self._sums[i] / c if c else np.full(len(LABELS), math.nan)
            means[window_label(t1, t2)] = {k: float(v) for k, v in zip(LABELS, vals, strict=True)}
        nan_if_empty = lambda v: v if v != -math.inf else math.nan  # noqa: E731
        return {
            "window_means": means,
            "sup": {
                "e_2pi": nan_if_empty(self._sup_e2pi),
                "e_p": nan_if_empty(self._sup_ep),
                "window": window_label(*self.sup).replace("(", "["),
            },
            "freeze_count": int(self.freeze_count),
            "freeze_after_t_off": int(self.freeze_after_t_off),
        }
