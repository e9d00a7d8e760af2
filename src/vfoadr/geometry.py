"""Rotations, kinematic transformations and angle helpers (SPEC §1).

Conventions follow Fossen (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, §2.2:
ZYX roll-pitch-yaw Euler angles, η = [x, y, z, φ, θ, ψ], ν = [u, v, w, p, q, r], and
η̇ = J(η) ν with J = blkdiag(R, T). All functions are pure; the rotation helpers accept
scalars or equally shaped arrays and then return arrays with two trailing (3, 3) axes.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Hmtrx",
    "J",
    "J_inv",
    "R",
    "T",
    "T_inv",
    "atan2c",
    "cross3",
    "eta_dot",
    "skew",
    "unwrap_to",
    "wrap_angle",
]

Array = NDArray[np.float64]


def skew(a: ArrayLike) -> Array:
    """Skew-symmetric matrix S(a) with S(a) b = a × b.

    Parameters
    ----------
    a : array_like, shape (..., 3)
        Vector(s).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        S(a) = [[0, −a₃, a₂], [a₃, 0, −a₁], [−a₂, a₁, 0]] for each vector.
    """
    a = np.asarray(a, dtype=float)
    S = np.zeros((*a.shape[:-1], 3, 3))
    S[..., 0, 1] = -a[..., 2]
    S[..., 0, 2] = a[..., 1]
    S[..., 1, 0] = a[..., 2]
    S[..., 1, 2] = -a[..., 0]
    S[..., 2, 0] = -a[..., 1]
    S[..., 2, 1] = a[..., 0]
    return S


def cross3(a: Array, b: Array) -> Array:
    """Cross product of two 3-vectors (``np.cross`` costs ~10 µs of argument handling per call).

    Parameters
    ----------
    a, b : ndarray, shape (3,)
        The vectors, left and right factor.

    Returns
    -------
    ndarray, shape (3,)
        a × b.
    """
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def R(phi: ArrayLike, theta: ArrayLike, psi: ArrayLike) -> Array:
    """Rotation matrix from {B} to {G}, R = Rz(ψ) Ry(θ) Rx(φ) (Fossen 2021, eq. 2.18; paper eq. 4).

    Parameters
    ----------
    phi, theta, psi : float or array_like
        Roll, pitch and yaw (rad).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The rotation matrix (or matrices, broadcast over the angles) from {B} to {G}.
    """
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    cpsi, spsi = np.cos(psi), np.sin(psi)
    shape = np.broadcast(cphi, cth, cpsi).shape
    M = np.empty((*shape, 3, 3))
    M[..., 0, 0] = cpsi * cth
    M[..., 0, 1] = -spsi * cphi + cpsi * sth * sphi
    M[..., 0, 2] = spsi * sphi + cpsi * cphi * sth
    M[..., 1, 0] = spsi * cth
    M[..., 1, 1] = cpsi * cphi + sphi * sth * spsi
    M[..., 1, 2] = -cpsi * sphi + sth * spsi * cphi
    M[..., 2, 0] = -sth
    M[..., 2, 1] = cth * sphi
    M[..., 2, 2] = cth * cphi
    return M


def T(phi: ArrayLike, theta: ArrayLike) -> Array:
    """Euler-angle rate transformation, Θ̇ = T(φ, θ) ω (Fossen 2021, eq. 2.41; paper eq. 5).

    Singular at θ = ±π/2.

    Parameters
    ----------
    phi, theta : float or array_like
        Roll and pitch (rad).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The matrix (or matrices) T(φ, θ).
    """
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, tth = np.cos(theta), np.tan(theta)
    shape = np.broadcast(cphi, cth).shape
    M = np.zeros((*shape, 3, 3))
    M[..., 0, 0] = 1.0
    M[..., 0, 1] = sphi * tth
    M[..., 0, 2] = cphi * tth
    M[..., 1, 1] = cphi
    M[..., 1, 2] = -sphi
    M[..., 2, 1] = sphi / cth
    M[..., 2, 2] = cphi / cth
    return M


def T_inv(phi: ArrayLike, theta: ArrayLike) -> Array:
    """Inverse of :func:`T`, ω = T⁻¹(φ, θ) Θ̇ (Fossen 2021, eq. 2.42).

    Parameters
    ----------
    phi, theta : float or array_like
        Roll and pitch (rad).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The matrix (or matrices) T⁻¹(φ, θ).
    """
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    shape = np.broadcast(cphi, cth).shape
    M = np.zeros((*shape, 3, 3))
    M[..., 0, 0] = 1.0
    M[..., 0, 2] = -sth
    M[..., 1, 1] = cphi
    M[..., 1, 2] = cth * sphi
    M[..., 2, 1] = -sphi
    M[..., 2, 2] = cth * cphi
    return M


def J(eta: ArrayLike) -> Array:
    """Kinematic transformation J(η) = blkdiag(R, T), η̇ = J(η) ν (paper eq. 3).

    Parameters
    ----------
    eta : array_like, shape (6,)
        Configuration [x, y, z, φ, θ, ψ]; only the attitude is used.

    Returns
    -------
    ndarray, shape (6, 6)
        J(η) with R(φ, θ, ψ) in the upper-left and T(φ, θ) in the lower-right block.
    """
    eta = np.asarray(eta, dtype=float)
    out = np.zeros((6, 6))
    out[:3, :3] = R(eta[3], eta[4], eta[5])
    out[3:, 3:] = T(eta[3], eta[4])
    return out


def J_inv(eta: ArrayLike) -> Array:
    """Inverse kinematic transformation J⁻¹(η) = blkdiag(Rᵀ, T⁻¹).

    Parameters
    ----------
    eta : array_like, shape (6,)
        Configuration [x, y, z, φ, θ, ψ].

    Returns
    -------
    ndarray, shape (6, 6)
        J⁻¹(η) with Rᵀ in the upper-left and T⁻¹(φ, θ) in the lower-right block.
    """
    eta = np.asarray(eta, dtype=float)
    out = np.zeros((6, 6))
    out[:3, :3] = R(eta[3], eta[4], eta[5]).T
    out[3:, 3:] = T_inv(eta[3], eta[4])
    return out


def Hmtrx(r: ArrayLike) -> Array:
    """System transformation matrix H(r) that moves a point to r (Fossen 2021, eq. 3.42).

    ``H(r_g).T @ M_CG @ H(r_g)`` expresses a rigid-body mass matrix given about the CG in a body
    origin with the CG at ``r_g``.

    Parameters
    ----------
    r : array_like, shape (3,)
        Position of the point in {B} (m).

    Returns
    -------
    ndarray, shape (6, 6)
        [[I₃, S(r)ᵀ], [0, I₃]].
    """
    H = np.eye(6)
    H[:3, 3:] = skew(r).T
    return H


def wrap_angle(angle: ArrayLike) -> Array | float:
    """Wrap an angle to [-π, π).

    Parameters
    ----------
    angle : float or array_like
        Angle(s) in radians.

    Returns
    -------
    float or ndarray
        The wrapped angle(s).
    """
    wrapped = np.mod(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    return float(wrapped) if wrapped.ndim == 0 else wrapped


def unwrap_to(angle: float, reference: float) -> float:
    """The representative ``angle + 2πk`` nearest to ``reference``.

    Used to make a wrapped yaw measurement continuous against the previous sample (SPEC §1) and by
    :func:`atan2c`.

    Parameters
    ----------
    angle : float
        Angle to shift (rad).
    reference : float
        Continuous reference angle (rad).

    Returns
    -------
    float
        ``angle + 2πk`` with the integer k that puts it within π of ``reference`` (rad).
    """
    two_pi = 2.0 * math.pi
    return angle + two_pi * math.floor((reference - angle) / two_pi + 0.5)


def atan2c(y: float, x: float, previous: float | None) -> float:
    """Continuous four-quadrant arctangent (SPEC §5, step 4).

    Returns the branch of ``atan2(y, x) + 2πk`` nearest to ``previous``; with ``previous=None`` (the
    first call) the principal value.

    Parameters
    ----------
    y, x : float
        Arguments as for :func:`math.atan2`.
    previous : float or None
        Previous value of the continuous angle.

    Returns
    -------
    float
        The continuous angle (rad); in [-π, π] when ``previous`` is None.
    """
    a = math.atan2(y, x)
    if previous is None:
        return a
    return unwrap_to(a, previous)


def eta_dot(eta: Array, nu: Array) -> Array:
    """η̇ = J(η) ν without forming J (the plant's kinematics; sines shared).

    Parameters
    ----------
    eta : ndarray, shape (6,)
        Configuration [x, y, z, φ, θ, ψ].
    nu : ndarray, shape (6,)
        Body velocity [u, v, w, p, q, r].

    Returns
    -------
    ndarray, shape (6,)
        η̇ = [ẋ, ẏ, ż, φ̇, θ̇, ψ̇] (m/s, rad/s).
    """
    cphi, sphi = math.cos(eta[3]), math.sin(eta[3])
    cth, sth = math.cos(eta[4]), math.sin(eta[4])
    cpsi, spsi = math.cos(eta[5]), math.sin(eta[5])
    u, v, w, p, q, r = nu
    return np.array(
        [
            cpsi * cth * u
            + (-spsi * cphi + cpsi * sth * sphi) * v
            + (spsi * sphi + cpsi * cphi * sth) * w,
            spsi * cth * u
            + (cpsi * cphi + sphi * sth * spsi) * v
            + (-cpsi * sphi + sth * spsi * cphi) * w,
            -sth * u + cth * sphi * v + cth * cphi * w,
            p + (sphi * q + cphi * r) * sth / cth,
            cphi * q - sphi * r,
            (sphi * q + cphi * r) / cth,
        ]
    )
