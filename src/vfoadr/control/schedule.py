"""Schedule of the drift-compensation gains δ_p, δ_o (SPEC §6).

δ = 0 while t <= t_switch; afterwards δ_final times the unit-step response of 1/(9s² + 6s + 1),
1 − (1 + τ/3) e^{−τ/3}, τ = t − t_switch (a critically damped ramp-in with time constant 3 s),
evaluated in the compiled step, :func:`vfoadr.core.vfo_adr.step`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DeltaSchedule"]


@dataclass(frozen=True)
class DeltaSchedule:
    """Ramp-in of δ_p and δ_o.

    Parameters
    ----------
    delta_p, delta_o : float
        Final values.
    t_switch : float
        Switch-on time (s); ``math.inf`` keeps δ = 0 for the whole run.
    time_constant : float
        T of the second-order ramp 1/(T s + 1)² (3 s in the paper).
    """

    delta_p: float = 0.8
    delta_o: float = 1.0
    t_switch: float = 50.0
    time_constant: float = 3.0
