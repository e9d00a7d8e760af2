"""Error-domain Extended State Observer (paper eqs. 32-33, SPEC §5 step 3).

One third-order linear ESO per global coordinate i = 1…6 on the output y = η_c − η:

    x̂̇₁ = x̂₂ + l₁ e,   x̂̇₂ = x̂₃ − u_in + l₂ e,   x̂̇₃ = l₃ e,   e = y − x̂₁,

with u_in = J(η) B̂ τ_applied and l = [3ω_o, 3ω_o², ω_o³] (all poles at −ω_o). x̂₂ estimates the
error velocity ε and x̂₃ the total disturbance d. The state is an array of shape (6, 3) whose
columns are x̂₁, x̂₂, x̂₃.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["eso_derivative"]

Array = NDArray[np.float64]


def eso_derivative(x_hat: Array, y: Array, u_in: Array, gains: Array) -> Array:
    """Right-hand side x̂̇ of the ESO.

    Parameters
    ----------
    x_hat : ndarray, shape (6, 3)
        Observer state [x̂₁, x̂₂, x̂₃] per coordinate.
    y : ndarray, shape (6,)
        Measured output η_c − η.
    u_in : ndarray, shape (6,)
        Known input J B̂ τ_applied in {G}.
    gains : ndarray, shape (6, 3)
        From :func:`eso_gains`.

    Returns
    -------
    ndarray, shape (6, 3)
    """
    e = y - x_hat[:, 0]
    out = np.empty((6, 3))
    out[:, 0] = x_hat[:, 1] + gains[:, 0] * e
    out[:, 1] = x_hat[:, 2] - u_in + gains[:, 1] * e
    out[:, 2] = gains[:, 2] * e
    return out
