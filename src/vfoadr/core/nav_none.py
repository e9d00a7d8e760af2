"""Navigation: none. The controller reads the sensor's measured vector as it is.

Navigation contract (what :mod:`vfoadr.core.loop` needs of a navigation module, the component
between the sensor and the controller):

``ROW``, ``STATE``
    Layouts of the parameter row and of the navigation state (estimate, covariance, buffers).
``LOGGED``, ``SIGNALS``
    Number of entries the navigation logs on each logged sample, and their description as
    signals (name, components, units, description), logged after the plant's own entries.
``init(P, eta, ns)``
    Initial state from the first measured vector (:mod:`vfoadr.core.measured`).
``step(P, k, t, eta, ns)``
    Step k at time t: read the measured vector ``eta`` (the raw channel blocks with their own
    freshness and age, and the sensor's head), update the state ``ns``, and write what the
    controller is to read into the head ``eta[0:16]`` (a filter: its η̂ and ν̂, with the flags
    saying a new sample taken now). It never sees the true state.
``log(P, ns, lg)``
    Write the ``LOGGED`` entries of the current state into ``lg`` (called on logged samples
    only).
``pack(navigation)``
    The parameter row (Python); ``None`` for the defaults.

A new filter is a new module with these names, chosen with :class:`vfoadr.engine.Components`
(``navigation=...``). This one changes nothing: with it the loop's results are those of a loop
without navigation, bit for bit.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._jit import kernel
from .layout import Layout

__all__ = ["LOGGED", "ROW", "SIGNALS", "STATE", "init", "log", "pack", "step"]

ROW = Layout("NavNone", [("UNUSED", 1)])
STATE = Layout("NavNoneState", [("UNUSED", 1)])
LOGGED = 0
SIGNALS: tuple[tuple[str, tuple[str, ...], tuple[str, ...], str], ...] = ()


@kernel
def init(P, eta, ns):  # type: ignore[no-untyped-def]
    """Nothing to set up."""
    ns[0] = 0.0


@kernel
def step(P, k, t, eta, ns):  # type: ignore[no-untyped-def]
    """Leave the measured vector as the sensor wrote it."""
    return


@kernel
def log(P, ns, lg):  # type: ignore[no-untyped-def]
    """Nothing to log."""
    return


def pack(navigation: Any = None) -> NDArray[np.float64]:
    """The (unused) parameter row.

    Parameters
    ----------
    navigation : None
        No navigation takes no settings.

    Returns
    -------
    ndarray, shape (ROW.size,)
        Zeros.

    Raises
    ------
    ParameterError
        For anything but None.
    """
    if navigation is not None:
        from ..errors import ParameterError

        raise ParameterError(
            "navigation", f"no navigation takes no settings, got {type(navigation).__name__}"
        )
    return ROW.zeros()
