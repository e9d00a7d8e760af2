"""Labels and units of the logged closed-loop signals, in the core loop's log order.

A log row is the plant's η and ν, then the logged head of the controller's output (its
``LOGGED`` entries, described by its ``SIGNALS``), then the plant's own logged entries (its
``LOGGED`` and ``SIGNALS``; none for the rigid body), then t.
"""

from __future__ import annotations

from types import ModuleType

from ..core import vfo_adr
from ..simulation.results import ETA, NU, Signal

__all__ = ["CLOSED_LOOP_SIGNALS", "signals_of"]


def signals_of(controller: ModuleType, plant: ModuleType | None = None) -> tuple[Signal, ...]:
    """The logged signals of a loop with this controller module (and plant module).

    Parameters
    ----------
    controller : module
        A controller of the core's contract (``LOGGED``, ``SIGNALS``).
    plant : module, optional
        A plant of the core's contract (``LOGGED``, ``SIGNALS``); default the rigid body, which
        logs nothing of its own.

    Returns
    -------
    tuple of Signal
    """
    out = (ETA, NU, *(Signal(*spec) for spec in controller.SIGNALS))
    if sum(s.size for s in out) != 12 + controller.LOGGED:
        raise ValueError(f"{controller.__name__}: SIGNALS do not describe its LOGGED entries")
    if plant is not None and plant.LOGGED:
        extra = tuple(Signal(*spec) for spec in plant.SIGNALS)
        if sum(s.size for s in extra) != plant.LOGGED:
            raise ValueError(f"{plant.__name__}: SIGNALS do not describe its LOGGED entries")
        out = (*out, *extra)
    return out


#: The signals of a VFO-ADR run.
CLOSED_LOOP_SIGNALS: tuple[Signal, ...] = signals_of(vfo_adr)
