"""Vector Field Orientation (VFO) kinematics on a level-surface path (paper §3-4, SPEC §3-5).

Pure functions of the path quantities (s_j, ∇s_j, H_j at the vehicle's position) that build the
convergence vector field h_p (45), its time derivative along the estimated motion (Appendix A),
the desired orientation of the path (15)-(16) and the auxiliary orientation (49)-(54).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "PathFrame",
    "auxiliary_orientation",
    "auxiliary_orientation_rates",
    "desired_orientation",
    "field_derivative",
    "path_frame",
]

Array = NDArray[np.float64]


def _pitch_of(z: float, horizontal: float, xi_d: float) -> float:
    # arctan(−z / D) of eqs. (16), (49), with its limit where D = 0 (a vertical vector)
    if horizontal == 0.0:
        return math.copysign(0.5 * math.pi, -z * xi_d)
    return math.atan(-z / horizontal)


def _cross(a: Array, b: Array) -> Array:
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@dataclass(frozen=True)
class PathFrame:
    """Path quantities at one point (paper eqs. 12-13).

    Attributes
    ----------
    s : ndarray, shape (2,)
        Surface values [s₁, s₂] (the position error e_p).
    grad : ndarray, shape (2, 3)
        Gradients ∇s_j (rows).
    hess : ndarray, shape (2, 3, 3)
        Hessians H_j.
    grad_norm : ndarray, shape (2,)
        ‖∇s_j‖.
    theta : ndarray, shape (2, 3)
        ϑ_j = −∇s_j / ‖∇s_j‖ (rows), pointing towards the surfaces.
    w : ndarray, shape (3,)
        w = ∇s₁ × ∇s₂.
    tangent : ndarray, shape (3,)
        ϑ⊥ = σ w / ‖w‖.
    sigma : float
        Direction of motion along the path, ±1.
    """

    s: Array
    grad: Array
    hess: Array
    grad_norm: Array
    theta: Array
    w: Array
    tangent: Array
    sigma: float


def path_frame(s: Array, grad: Array, hess: Array, sigma: float) -> PathFrame:
    """Build the :class:`PathFrame` from surface values, gradients and Hessians.

    Parameters
    ----------
    s : ndarray, shape (2,)
    grad : ndarray, shape (2, 3)
    hess : ndarray, shape (2, 3, 3)
    sigma : float
        ±1, the direction of motion along the curve.

    Returns
    -------
    PathFrame
    """
    n = np.sqrt((grad * grad).sum(axis=1))
    theta = -grad / n[:, None]
    w = _cross(grad[0], grad[1])
    tangent = sigma * w / math.sqrt(w @ w)
    return PathFrame(s, grad, hess, n, theta, w, tangent, sigma)


def desired_orientation(tangent: Array, xi_d: float) -> tuple[float, float]:
    """Desired pitch and yaw of the path tangent (paper eqs. 15-16), φ_d = 0.

    Parameters
    ----------
    tangent : ndarray, shape (3,)
        ϑ⊥.
    xi_d : float
        Desired motion strategy, +1 forward, −1 backward.

    Returns
    -------
    theta_d, psi_d : float
        ψ_d = Atan2(ξ_d ϑ⊥y, ξ_d ϑ⊥x) (principal value), θ_d = arctan(−ϑ⊥z / β₁).
    """
    psi_d = math.atan2(xi_d * tangent[1], xi_d * tangent[0])
    beta1 = tangent[0] * math.cos(psi_d) + tangent[1] * math.sin(psi_d)
    return _pitch_of(tangent[2], beta1, xi_d), psi_d


def field_derivative(frame: PathFrame, v_hat: Array, u_d: float, k_p: float) -> Array:
    """Time derivative ḣ_p of the convergence field along the estimated velocity (Appendix A).

    h_p = u_d ϑ⊥ + k_p (s₁ϑ₁ + s₂ϑ₂) (45). With v̂ the estimated velocity of the body in {G}:
    ŝ̇_j = ∇s_jᵀ v̂, d∇s_j = H_j v̂, and the derivatives of ϑ_j and ϑ⊥ follow by the quotient rule
    (SPEC §5, step 4; the k_p that the printed eqs. 56/59 drop is kept).

    Parameters
    ----------
    frame : PathFrame
        Path quantities at the current position.
    v_hat : ndarray, shape (3,)
        Estimated velocity of the body in {G} (m/s).
    u_d : float
        Desired speed along the path (m/s).
    k_p : float
        Convergence gain.

    Returns
    -------
    ndarray, shape (3,)
        ḣ_p.
    """
    g, H, n, th = frame.grad, frame.hess, frame.grad_norm, frame.theta
    s_dot = g @ v_hat
    dgrad = np.einsum("jab,b->ja", H, v_hat)
    dn = (dgrad * g).sum(axis=1) / n
    theta_dot = -(dgrad * n[:, None] - g * dn[:, None]) / (n * n)[:, None]
    w = frame.w
    w_dot = _cross(dgrad[0], g[1]) + _cross(g[0], dgrad[1])
    ww = w @ w
    tangent_dot = frame.sigma * (w_dot * ww - w * (w @ w_dot)) / ww**1.5
    return u_d * tangent_dot + k_p * (
        s_dot[0] * th[0] + frame.s[0] * theta_dot[0] + s_dot[1] * th[1] + frame.s[1] * theta_dot[1]
    )


def auxiliary_orientation(h: Array, xi_d: float, psi_prev: float | None) -> tuple[float, float]:
    """Auxiliary pitch and yaw θ_a, ψ_a of the vector ĥ*_p (paper eq. 49).

    Parameters
    ----------
    h : ndarray, shape (3,)
        ĥ*_p.
    xi_d : float
        ±1.
    psi_prev : float or None
        Previous ψ_a for the continuous Atan2c; ``None`` on the first call.

    Returns
    -------
    theta_a, psi_a : float
    """
    a = math.atan2(xi_d * h[1], xi_d * h[0])
    if psi_prev is not None:
        a += 2.0 * math.pi * math.floor((psi_prev - a) / (2.0 * math.pi) + 0.5)
    D = h[0] * math.cos(a) + h[1] * math.sin(a)
    return _pitch_of(h[2], D, xi_d), a


def auxiliary_orientation_rates(h: Array, h_dot: Array, psi_a: float) -> tuple[float, float]:
    """Rates θ̇_a, ψ̇_a of the auxiliary orientation (paper eqs. 51-54).

    Parameters
    ----------
    h, h_dot : ndarray, shape (3,)
        ĥ*_p and its time derivative.
    psi_a : float
        Current ψ_a.

    Returns
    -------
    theta_a_dot, psi_a_dot : float
    """
    hx, hy, hz = h
    dx, dy, dz = h_dot
    c, s = math.cos(psi_a), math.sin(psi_a)
    psi_dot = (dy * hx - dx * hy) / (hx * hx + hy * hy)
    D = hx * c + hy * s
    beta2 = dz * D - hz * (dx * c + dy * s - hx * psi_dot * s + hy * psi_dot * c)
    beta3 = hz * hz + D * D
    return -beta2 / beta3, psi_dot
