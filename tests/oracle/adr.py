"""Active Disturbance Rejection law (paper eqs. 27-28, SPEC §5 step 2).

    τ = B̂⁻¹ (J⁻¹ d̂ + K J⁻¹ ε̂),

i.e. eq. (28) with K_η = J K J⁻¹, K and B̂ diagonal in {B}. The applied input is Γτ.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["adr_law"]

Array = NDArray[np.float64]


def adr_law(eps_hat: Array, d_hat: Array, J_inv: Array, K: Array, B_hat: Array) -> Array:
    """Generalised control force τ of the ADR law (before Γ).

    Parameters
    ----------
    eps_hat : ndarray, shape (6,)
        Estimated error velocity ε̂ in {G}.
    d_hat : ndarray, shape (6,)
        Estimated total disturbance d̂ in {G}.
    J_inv : ndarray, shape (6, 6)
        J⁻¹(η) at the measured attitude.
    K : ndarray, shape (6,)
        Diagonal of the feedback gain K.
    B_hat : ndarray, shape (6,)
        Diagonal of B̂, the rough estimate of M⁻¹.

    Returns
    -------
    ndarray, shape (6,)
    """
    return (J_inv @ d_hat + K * (J_inv @ eps_hat)) / B_hat
