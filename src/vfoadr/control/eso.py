"""Error-domain Extended State Observer gains (paper eqs. 32-33, SPEC §5 step 3).

The observer itself is part of the compiled step, :func:`vfoadr.core.vfo_adr.step`.

One third-order linear ESO per global coordinate i = 1…6 on the output y = η_c − η:

    x̂̇₁ = x̂₂ + l₁ e,   x̂̇₂ = x̂₃ − u_in + l₂ e,   x̂̇₃ = l₃ e,   e = y − x̂₁,

with u_in = J(η) B̂ τ_applied and l = [3ω_o, 3ω_o², ω_o³] (all poles at −ω_o). x̂₂ estimates the
error velocity ε and x̂₃ the total disturbance d. The state is an array of shape (6, 3) whose
columns are x̂₁, x̂₂, x̂₃.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["EULER_LIMIT", "eso_gains"]

Array = NDArray[np.float64]

#: Explicit Euler of the ESO has its discrete poles at 1 − ω_o h: they are stable for ω_o h < 2
#: and non-oscillatory for ω_o h < 1; vfoadr rejects ω_o h >= EULER_LIMIT.
EULER_LIMIT = 1.0


def eso_gains(omega_o: Array) -> Array:
    """Observer gains placing all three poles of each channel at −ω_o.

    Parameters
    ----------
    omega_o : ndarray, shape (6,)
        Observer bandwidths (rad/s).

    Returns
    -------
    ndarray, shape (6, 3)
        Columns l₁ = 3ω_o, l₂ = 3ω_o², l₃ = ω_o³.
    """
    w = np.asarray(omega_o, dtype=float)
    return np.stack([3.0 * w, 3.0 * w * w, w**3], axis=1)
