"""Running the closed loop of :mod:`vfoadr.core`: compiled per path, single runs and batches.

The loop, the controller step, the plant, the sensor and the metrics exist once, in
:mod:`vfoadr.core`. This package builds the loop of a path (generated from its symbolic
derivatives, compiled by numba and cached on disk), packs cases into the core's float rows, runs
batches on all cores with ``numba.prange`` and turns the logs into results. A case the loop cannot
compile whole (a callable path, a user measurement or wrench function) runs the same loop as
Python around the compiled pieces (:func:`unsupported_reason` says why).
"""

from ._codegen import cache_dir
from ._components import Components
from ._run import (
    ENGINES,
    BatchResult,
    Case,
    check_velocity_source,
    prepare,
    run_batch,
    run_case,
    unsupported_reason,
)
from ._signals import CLOSED_LOOP_SIGNALS

__all__ = [
    "CLOSED_LOOP_SIGNALS",
    "ENGINES",
    "BatchResult",
    "Case",
    "Components",
    "cache_dir",
    "check_velocity_source",
    "prepare",
    "run_batch",
    "run_case",
    "simulate_fast",
    "unsupported_reason",
]


def simulate_fast(*args, **kwargs):  # type: ignore[no-untyped-def]
    """:func:`~vfoadr.simulation.closed_loop.simulate_closed_loop` on the compiled loop only.

    Same arguments and result; raises :class:`~vfoadr.errors.ParameterError` for a case the
    loop cannot compile whole.

    Parameters
    ----------
    *args
        The positional arguments of ``simulate_closed_loop`` (vehicle, path, controller
        parameters, η(0), ν(0)).
    **kwargs
        Its keyword arguments (``t_final``, ``env``, ``measurement``, ...), except ``engine``,
        which is ``"fast"`` here.

    Returns
    -------
    SimulationResult
        The logged closed-loop run, as ``simulate_closed_loop`` returns it.
    """
    from ..simulation.closed_loop import simulate_closed_loop

    return simulate_closed_loop(*args, engine="fast", **kwargs)
