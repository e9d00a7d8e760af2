"""Schedule of the drift-compensation gains δ_p, δ_o (SPEC §6).

δ = 0 while t <= t_switch; afterwards δ_final times the unit-step response of 1/(9s² + 6s + 1),
1 − (1 + τ/3) e^{−τ/3}, τ = t − t_switch (a critically damped ramp-in with time constant 3 s).
"""

from __future__ import annotations

import math

__all__ = ["schedule"]


def schedule(sch, t: float) -> tuple[float, float]:
    """(δ_p(t), δ_o(t)) of a ``DeltaSchedule`` ``sch``."""
    if t <= sch.t_switch:
        return 0.0, 0.0
    x = (t - sch.t_switch) / sch.time_constant
    r = 1.0 - (1.0 + x) * math.exp(-x)
    return sch.delta_p * r, sch.delta_o * r
