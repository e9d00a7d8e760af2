"""Why a run stops: the status codes of the core and their one wording.

Every face (single runs, batches, studies, the CLI, the controller's own ``update``) reports a
stop through :func:`stop_message` and raises :func:`stop_error`, so a run that stops says the
same thing whichever way it was started.
"""

from __future__ import annotations

import math
from typing import Any

from ._jit import kernel

__all__ = [
    "COS_THETA_MIN",
    "LOST_CAUSES",
    "LOST_CRAWL",
    "LOST_PATH",
    "STATUS_CONTROLLER",
    "STATUS_NAMES",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_SINGULAR",
    "output_status",
    "state_status",
    "stop_message",
    "watch_cause",
    "watch_message",
]

#: The run stops when ``|cos θ|`` falls below this (SPEC §1, Remark 1 of the paper).
COS_THETA_MIN = 1e-6

STATUS_OK = 0
STATUS_SINGULAR = 1
STATUS_NONFINITE = 2
STATUS_CONTROLLER = 3

#: Status code → the name used in results, study tables and errors (``err.cause``).
STATUS_NAMES = {
    STATUS_OK: "completed",
    STATUS_SINGULAR: "pitch-singularity",
    STATUS_NONFINITE: "non-finite",
    STATUS_CONTROLLER: "controller-non-finite",
}


#: A run that reached its horizon but lost its path (SPEC §6.2): its status is ``"lost"`` and
#: its cause one of these, distinct from ``"completed"`` and from a stop.
LOST_PATH = "lost-path"
LOST_CRAWL = "crawl"
LOST_CAUSES = (LOST_PATH, LOST_CRAWL)


def watch_cause(watch: dict | None) -> tuple[str, float, float] | None:
    """Why a run that ran to its end failed, from its metrics' ``watch`` entry.

    Parameters
    ----------
    watch : dict or None
        ``metrics["watch"]`` (:func:`vfoadr.core.metrics.decode`).

    Returns
    -------
    (cause, time, value) or None
        :data:`LOST_PATH` with the time and the true ‖e_p‖ then, or :data:`LOST_CRAWL` with the
        time and the block's mean speed along the path, whichever happened first; None when
        neither did.
    """
    if not watch:
        return None
    found = []
    if watch.get("lost_time") is not None:
        found.append((float(watch["lost_time"]), LOST_PATH, float(watch["lost_e_p"])))
    if watch.get("crawl_time") is not None:
        found.append((float(watch["crawl_time"]), LOST_CRAWL, float(watch["crawl_v_path"])))
    if not found:
        return None
    t, cause, value = min(found)
    return cause, t, value


def watch_message(cause: str, t: float, value: float, watch: Any = None) -> str:
    """The one-line reason of a run that lost its path or crawled.

    Parameters
    ----------
    cause : str
        :data:`LOST_PATH` or :data:`LOST_CRAWL`.
    t : float
        When it was found (s).
    value : float
        The true ‖e_p‖ then (lost path), or the block's mean speed along the path (crawl).
    watch : PathWatch, optional
        The criteria, for the thresholds in the message.

    Returns
    -------
    str
        One line naming what happened, when, the value then and the thresholds.
    """
    if cause == LOST_PATH:
        lim = ""
        if watch is not None:
            d, dt = watch.lost_distance, watch.lost_time
            lim = f" above {d:g} for {dt:g} s"
        return f"lost the path at t = {t:.2f} s: true ‖e_p‖ {value:.3g}{lim}"
    lim = ""
    if watch is not None:
        v, dt = watch.crawl_speed, watch.crawl_time
        lim = f" below {v:.3g} m/s over {dt:g} s"
    return f"crawling at t = {t:.2f} s: mean speed along the path {value:.3g} m/s{lim}"


@kernel
def state_status(x):  # type: ignore[no-untyped-def]
    """0 ok, 1 pitch singularity, 2 non-finite, for a state whose first 12 entries are [η, ν]."""
    for i in range(12):
        if not math.isfinite(x[i]):
            return STATUS_NONFINITE
    # θ is continuous, so leaving (−π/2, π/2) between two samples means it passed ±π/2
    if abs(math.cos(x[4])) < COS_THETA_MIN or not abs(x[4]) < 0.5 * math.pi:
        return STATUS_SINGULAR
    return STATUS_OK


@kernel
def output_status(out, n):  # type: ignore[no-untyped-def]
    """STATUS_CONTROLLER when one of the first ``n`` controller outputs is not finite."""
    for i in range(n):
        if not math.isfinite(out[i]):
            return STATUS_CONTROLLER
    return STATUS_OK


def stop_message(cause: str, t: float) -> str:
    """The one-line reason of a stopped run.

    Parameters
    ----------
    cause : str
        A value of :data:`STATUS_NAMES` other than ``"completed"``.
    t : float
        Time of the stop (s).

    Returns
    -------
    str
        One line naming the cause and the time of the stop (and, for a known cause, what it
        means).
    """
    if cause == "pitch-singularity":
        return (
            f"pitch singularity at t = {t:.4f} s: |cos θ| < {COS_THETA_MIN:g}; Euler angles are "
            "undefined there (Remark 1)"
        )
    if cause == "non-finite":
        return f"state became non-finite at t = {t:.4f} s (the closed loop or the plant blew up)"
    if cause == "controller-non-finite":
        return (
            f"the controller's output became non-finite at t = {t:.4f} s: the path has no "
            "defined tangent at the measured position (collinear gradients or a vertical "
            "tangent; see `vfoadr check-path`)"
        )
    return f"{cause} at t = {t:.4f} s"
