"""Roll stabiliser of the VFO (paper eq. 35, SPEC §5 step 4).

p_c makes φ̇ = −k_φ φ through the kinematics φ̇ = p + sφ tθ q + cφ tθ r.
"""

from __future__ import annotations

import math

__all__ = ["roll_command"]


def roll_command(phi: float, theta: float, q_c: float, r_c: float, k_phi: float) -> float:
    """Commanded roll rate p_c = −k_φ φ − sφ tθ q_c − cφ tθ r_c.

    Parameters
    ----------
    phi, theta : float
        Measured roll and pitch (rad).
    q_c, r_c : float
        Commanded pitch and yaw rates (rad/s), after command scaling.
    k_phi : float
        Roll gain (1/s).

    Returns
    -------
    float
    """
    t = math.tan(theta)
    return -k_phi * phi - math.sin(phi) * t * q_c - math.cos(phi) * t * r_c
