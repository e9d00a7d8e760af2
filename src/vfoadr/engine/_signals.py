"""Labels and units of the logged closed-loop signals, in the core loop's log order.

A log row is the plant's η and ν, then the logged head of the controller's output (its
``LOGGED`` entries, described by its ``SIGNALS``), then t.
"""

from __future__ import annotations

from types import ModuleType

from ..core import vfo_adr
from ..simulation.results import ETA, NU, Signal

__all__ = ["CLOSED_LOOP_SIGNALS", "signals_of"]


def signals_of(controller: ModuleType) -> tuple[Signal, ...]:
    """The logged signals of a loop with this controller module.

    Parameters
    ----------
    controller : module
        A controller of the core's contract (``LOGGED``, ``SIGNALS``).

    Returns
    -------
    tuple of Signal
    """
    out = (ETA, NU, *(Signal(*spec) for spec in controller.SIGNALS))
    if sum(s.size for s in out) != 12 + controller.LOGGED:
        raise ValueError(f"{controller.__name__}: SIGNALS do not describe its LOGGED entries")
    return out


#: The signals of a VFO-ADR run.
CLOSED_LOOP_SIGNALS: tuple[Signal, ...] = signals_of(vfo_adr)
