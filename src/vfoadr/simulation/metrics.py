"""Metrics of the paper's Table 2 (SPEC §6) and the offline distance to the path.

Window averages are means over the controller samples with t₁ < t_k <= t₂ of ‖e_p‖, ‖e_o‖,
``|e_φ|``, ``|e_θa|``, ``|e_ψa|``, ‖ν_c‖ and ‖Γτ‖; ultimate bounds are the sup over
t ∈ [t₁, t₂] of ‖e_2π‖ = ‖[e_p; e_o]‖ and ‖e_p‖. The closed loop accumulates them over every
sample with :func:`vfoadr.core.metrics.add`; :func:`table2_metrics` feeds the same function from
a logged result.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core import metrics as _core_metrics
from ..errors import ParameterError
from .results import SimulationResult

__all__ = [
    "METRIC_LABELS",
    "PAPER_TABLE2",
    "PathWatch",
    "Windows",
    "distance_to_path",
    "table2_metrics",
    "window_label",
]

Array = NDArray[np.float64]
window_label = _core_metrics.window_label

#: Signal keys of the window averages and how the paper names them.
METRIC_LABELS: dict[str, str] = {
    "e_p": "‖e_p‖",
    "e_o": "‖e_o‖",
    "e_phi": "|e_φ|",
    "e_theta_a": "|e_θa|",
    "e_psi_a": "|e_ψa|",
    "nu_c": "‖ν_c‖",
    "tau": "‖Γτ‖",
    "v_path": "v_path",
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

    @classmethod
    def paper(cls, t_final: float, t_off: float | None = None) -> Windows:
        """The paper's windows scaled to a horizon: (0.4 T, 0.5 T], (0.9 T, T], sup [0.9 T, T].

        Parameters
        ----------
        t_final : float
            Horizon T (s); 100 s gives the paper's (40, 50], (90, 100], [90, 100].
        t_off : float, optional
            Remark-8 freezes are counted separately after this time (s); None (default): after
            the controller's own ``t_off``.

        Returns
        -------
        Windows
            Averages (0.4 T, 0.5 T] and (0.9 T, T], sup window [0.9 T, T].
        """
        T = float(t_final)
        return cls(((0.4 * T, 0.5 * T), (0.9 * T, T)), (0.9 * T, T), t_off)

    def check_within(self, t_final: float) -> None:
        """Raise unless every window lies inside the horizon (0, t_final].

        Parameters
        ----------
        t_final : float
            Horizon (s).

        Raises
        ------
        ParameterError
            Naming the first window with t1 < 0 or t2 <= t1, or that ends after ``t_final``.
        """
        named = [(f"windows.averages[{i}]", w) for i, w in enumerate(self.averages)]
        for name, (t1, t2) in [*named, ("windows.sup", self.sup)]:
            if not 0 <= t1 < t2:
                raise ParameterError(name, f"need 0 <= t1 < t2 (s), got ({t1:g}, {t2:g})")
            if t2 > t_final * (1 + 1e-12):
                raise ParameterError(
                    name,
                    f"({t1:g}, {t2:g}] ends after t_final = {t_final:g} s: its metrics would "
                    "be empty; give windows inside the horizon (or none: the paper's, scaled)",
                )


@dataclass(frozen=True)
class PathWatch:
    """When a run has lost its path or is crawling (SPEC §6.2); judged on the true state.

    After ``settle`` seconds, the path is lost once the true ‖e_p‖ stays above
    ``lost_distance`` for ``lost_time`` seconds without a break; the run crawls once its mean
    speed along the path over a block of ``crawl_time`` seconds (consecutive blocks from
    ``settle``) is below ``crawl_speed``. Either marks the run (status ``lost-path`` or
    ``crawl``, with the time and the value) without changing it. :meth:`default` gives the
    criteria that fit a built-in vehicle.

    Parameters
    ----------
    settle : float
        Settling time (s): nothing is judged before it.
    lost_distance : float
        ‖e_p‖ above which the vehicle is off its path (m; the surfaces' level-set values,
        about the distance for gradients of unit length); 0 turns the check off.
    lost_time : float
        How long it must stay off (s).
    crawl_speed : float
        Smallest mean speed along the path of a block (m/s).
    crawl_time : float
        Length of a block (s); 0 turns the check off.
    every : float
        The samples judged are this far apart (s; rounded to a whole number of controller
        steps, at least one): default 0.1 s, ten a second, so that the watch costs next to
        nothing per step; 0: every sample.
    """

    settle: float
    lost_distance: float
    lost_time: float
    crawl_speed: float
    crawl_time: float
    every: float = 0.1

    def __post_init__(self) -> None:
        import math

        names = ("settle", "lost_distance", "lost_time", "crawl_speed", "crawl_time", "every")
        for name in names:
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise ParameterError(f"watch.{name}", f"must be a finite number >= 0, got {v!r}")

    @classmethod
    def default(cls, vehicle: str, u_d: float | None, windows: Windows) -> PathWatch:
        """The criteria that fit a vehicle (:data:`vfoadr.vehicles.limits.WATCH`).

        Parameters
        ----------
        vehicle : str
            Vehicle name.
        u_d : float or None
            Desired speed (m/s); the crawl speed is half of it (None: no crawl check).
        windows : Windows
            The run's metric windows: the settling time is the start of the first averaging
            window (where the scenario's author judges the transient over), or the vehicle's
            shortest settling time when that is later.

        Returns
        -------
        PathWatch
        """
        from ..vehicles.limits import watch_of

        lost_d, lost_t, crawl_t, settle_min = watch_of(vehicle)
        settle = max(float(min(a for a, _ in windows.averages)), settle_min)
        if u_d is None or not u_d:
            return cls(settle, lost_d, lost_t, 0.0, 0.0)
        return cls(settle, lost_d, lost_t, 0.5 * abs(float(u_d)), crawl_t)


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
        As :func:`vfoadr.core.metrics.decode`: ``window_means``, ``sup``, ``freeze_count`` and
        ``freeze_after_t_off``; the window means without ``v_path`` (the speed along the path
        needs the path, and is in the loop's metrics).
    """
    from ..core import metrics as core
    from ..core.outputs import COMMON

    w = windows or Windows()
    t_off = w.t_off if w.t_off is not None else float(result.attrs.get("t_off", 1.0))
    P = core.pack(w, t_off)
    m = np.zeros(core.ACC.size)
    core.reset(m)
    cols = [result[name] for name in ("tau", "nu_c", "e_p", "e_o", "e_aux", "flags")]
    rows = np.ascontiguousarray(np.concatenate(cols, axis=1))
    assert rows.shape[1] == COMMON.size
    for k, t in enumerate(result.t):
        core.add(P, float(t), rows[k], m)
    # the speed along the path needs the path: the loop's (result.attrs["metrics"]) has it
    return core.decode(m, w, speed=False, watch=False)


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
        Distance of each logged position ``eta[:, :3]`` to the path (m).
    """
    return np.asarray(path.distance_many(result["eta"][:, :3]), dtype=float)
