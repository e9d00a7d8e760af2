"""Ellipsoidal bodies: solid-ellipsoid inertia, Lamb/Imlay added mass, damping from time constants.

Added mass of an ellipsoid with semi-axes a, b, c along x_B, y_B, z_B (Lamb 1932, §114-115; Imlay
1961; SPEC §2.1), from the integrals

    α₀ = abc ∫₀^∞ dλ / ((a²+λ) Δ),   Δ = √((a²+λ)(b²+λ)(c²+λ)),

(β₀, γ₀ likewise with b², c²), evaluated exactly as Carlson's symmetric integral
α₀ = (2/3) abc R_D(b², c², a²).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.special import elliprd

from ..errors import ParameterError
from .rigid_body import CrossFlowDrag, VehicleParams, rigid_body_mass_matrix

__all__ = [
    "damping_from_time_constants",
    "ellipsoid_added_mass",
    "ellipsoid_integrals",
    "ellipsoid_vehicle",
    "lamb_k_factors",
    "solid_ellipsoid_inertia",
]

Array = NDArray[np.float64]


def _check_axes(a: float, b: float, c: float) -> None:
    for name, v in (("a", a), ("b", b), ("c", c)):
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"semi-axis {name}", f"must be a finite length > 0 m, got {v!r}")


def ellipsoid_integrals(a: float, b: float, c: float) -> tuple[float, float, float]:
    """Lamb's integrals (α₀, β₀, γ₀) of an ellipsoid; α₀ + β₀ + γ₀ = 2.

    Parameters
    ----------
    a, b, c : float
        Semi-axes along x_B, y_B, z_B (m).

    Returns
    -------
    tuple of float
        (α₀, β₀, γ₀), dimensionless, from Carlson's R_D.

    Raises
    ------
    ParameterError
        For a semi-axis that is not a finite length > 0.
    """
    _check_axes(a, b, c)
    abc = a * b * c
    a2, b2, c2 = a * a, b * b, c * c
    alpha0 = 2.0 / 3.0 * abc * float(elliprd(b2, c2, a2))
    beta0 = 2.0 / 3.0 * abc * float(elliprd(c2, a2, b2))
    gamma0 = 2.0 / 3.0 * abc * float(elliprd(a2, b2, c2))
    return alpha0, beta0, gamma0


def _rot_term(p: float, q: float, P: float, Q: float, m_f: float) -> float:
    # Lamb's rotational added inertia (SPEC §2.1); the limit p = q (axis of symmetry) is 0.
    if p == q:
        return 0.0
    return (m_f / 5.0) * (p - q) ** 2 * (Q - P) / (2.0 * (p - q) + (p + q) * (P - Q))


def ellipsoid_added_mass(a: float, b: float, c: float, m_f: float) -> Array:
    """Diagonal added-mass matrix M_A of an ellipsoid in an ideal fluid (SPEC §2.1).

    Parameters
    ----------
    a, b, c : float
        Semi-axes along x_B, y_B, z_B (m).
    m_f : float
        Displaced fluid mass ρ (4/3) π abc (kg).

    Returns
    -------
    ndarray, shape (6, 6)
        diag{−X_u̇, −Y_v̇, −Z_ẇ, −K_ṗ, −M_q̇, −N_ṙ}.
    """
    if not (math.isfinite(m_f) and m_f > 0):
        raise ParameterError("m_f", f"displaced fluid mass must be > 0 kg, got {m_f!r}")
    al, be, ga = ellipsoid_integrals(a, b, c)
    a2, b2, c2 = a * a, b * b, c * c
    return np.diag(
        [
            al / (2.0 - al) * m_f,
            be / (2.0 - be) * m_f,
            ga / (2.0 - ga) * m_f,
            _rot_term(b2, c2, be, ga, m_f),
            _rot_term(c2, a2, ga, al, m_f),
            _rot_term(a2, b2, al, be, m_f),
        ]
    )


def lamb_k_factors(a: float, b: float) -> tuple[float, float, float]:
    """Lamb's k-factors (k₁, k₂, k′) of a prolate spheroid in closed form (Fossen 2021, §8.4.2).

    Parameters
    ----------
    a : float
        Semi-major axis (m), along x_B.
    b : float
        Semi-minor axis (m), b < a.

    Returns
    -------
    tuple of float
        Surge, sway/heave and pitch/yaw factors: X_u̇ = −k₁ m, Y_v̇ = −k₂ m, M_q̇ = −k′ I_y.
    """
    _check_axes(a, b, b)
    if not b < a:
        raise ParameterError("b", f"must be < a for a prolate spheroid (a={a}, b={b})")
    e = math.sqrt(1.0 - (b / a) ** 2)
    log_term = math.log((1.0 + e) / (1.0 - e))
    alpha0 = 2.0 * (1.0 - e * e) / e**3 * (0.5 * log_term - e)
    beta0 = 1.0 / e**2 - (1.0 - e * e) / (2.0 * e**3) * log_term
    k1 = alpha0 / (2.0 - alpha0)
    k2 = beta0 / (2.0 - beta0)
    kp = (
        e**4 * (beta0 - alpha0) / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (beta0 - alpha0)))
    )
    return k1, k2, kp


def solid_ellipsoid_inertia(mass: float, a: float, b: float, c: float) -> Array:
    """Principal moments of inertia of a homogeneous solid ellipsoid about its centre.

    Parameters
    ----------
    mass : float
        Mass (kg).
    a, b, c : float
        Semi-axes (m).

    Returns
    -------
    ndarray, shape (3,)
        [m(b²+c²)/5, m(a²+c²)/5, m(a²+b²)/5].
    """
    _check_axes(a, b, c)
    return mass / 5.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def damping_from_time_constants(
    M: Array,
    time_constants: Sequence[float | None],
    damping_ratios: Sequence[float | None] | None = None,
    natural_frequencies: Sequence[float | None] | None = None,
) -> Array:
    """Diagonal linear damping from time constants and damping ratios (Fossen's ``Dmtrx`` idea).

    DoF i gets D_ii = M_ii / T_i when a time constant is given, else D_ii = 2 ζ_i ω_i M_ii.

    Parameters
    ----------
    M : ndarray, shape (6, 6)
        Total mass matrix.
    time_constants : sequence of 6 (float or None)
        T_i (s) per DoF; ``None`` where a damping ratio is used instead.
    damping_ratios, natural_frequencies : sequence of 6 (float or None), optional
        ζ_i and ω_i (rad/s) for the DoFs without a time constant.

    Returns
    -------
    ndarray, shape (6,)
        The diagonal of D_l.
    """
    if len(time_constants) != 6:
        raise ParameterError("time_constants", f"need 6 entries, got {len(time_constants)}")
    zetas = list(damping_ratios or [None] * 6)
    omegas = list(natural_frequencies or [None] * 6)
    out = np.zeros(6)
    for i in range(6):
        Ti = time_constants[i]
        if Ti is not None:
            if not (math.isfinite(Ti) and Ti > 0):
                raise ParameterError(f"time_constants[{i}]", f"must be > 0 s, got {Ti!r}")
            out[i] = M[i, i] / Ti
        else:
            z, w = zetas[i], omegas[i]
            if z is None or w is None:
                raise ParameterError(
                    f"damping_ratios[{i}]",
                    "DoF without a time constant needs a damping ratio and a natural frequency",
                )
            if not (math.isfinite(z) and z >= 0 and math.isfinite(w) and w >= 0):
                raise ParameterError(
                    f"damping_ratios[{i}]", f"ζ and ω must be finite and >= 0, got {z!r}, {w!r}"
                )
            out[i] = 2.0 * z * w * M[i, i]
    return out


def ellipsoid_vehicle(
    name: str,
    a: float,
    b: float,
    c: float,
    *,
    rho: float | None = None,
    displaced_mass: float | None = None,
    mass: float | None = None,
    r_g: Sequence[float] = (0.0, 0.0, 0.0),
    r_b: Sequence[float] = (0.0, 0.0, 0.0),
    g: float = 9.81,
    roll_added_inertia_ratio: float | None = None,
    D_l: Sequence[float] | None = None,
    D_q: Sequence[float] = (0.0,) * 6,
    gamma: Sequence[float] = (1.0, 0.0, 0.0, 1.0, 1.0, 1.0),
    crossflow: CrossFlowDrag | None = None,
    description: str = "",
) -> VehicleParams:
    """A neutrally buoyant (by default) solid ellipsoid with Lamb/Imlay added mass.

    Parameters
    ----------
    name : str
        Vehicle name.
    a, b, c : float
        Semi-axes along x_B, y_B, z_B (m).
    rho : float, optional
        Fluid density (kg/m³); the displaced mass is then ρ (4/3) π abc.
    displaced_mass : float, optional
        The displaced fluid mass m_f (kg) directly, instead of ``rho`` (for a synthetic test body
        whose density is not a real fluid's). Exactly one of ``rho`` and ``displaced_mass``.
    mass : float, optional
        Body mass (kg); default: the displaced mass (neutral buoyancy).
    r_g, r_b : sequence of 3 floats
        CG and CB in {B} (m).
    g : float
        Gravity (m/s²).
    roll_added_inertia_ratio : float, optional
        If given, replaces the roll added inertia by ``ratio · I_x`` (Fossen's r₄₄ for REMUS; the
        ideal-fluid value of a spheroid is zero).
    D_l : sequence of 6 floats, optional
        Linear damping diagonal; default zero.
    D_q : sequence of 6 floats
        Quadratic damping diagonal.
    gamma : sequence of 6 floats
        Diagonal of Γ.
    crossflow : CrossFlowDrag, optional
        Cross-flow drag.
    description : str
        Free text.

    Returns
    -------
    VehicleParams
        The ellipsoid: M_RB of the solid body at the CG ``r_g``, diagonal Lamb/Imlay M_A,
        weight W = m g and buoyancy B = m_f g (N).
    """
    _check_axes(a, b, c)
    if (rho is None) == (displaced_mass is None):
        raise ParameterError("rho", "give exactly one of rho and displaced_mass")
    if rho is not None:
        if not (math.isfinite(rho) and rho > 0):
            raise ParameterError("rho", f"fluid density must be > 0 kg/m³, got {rho!r}")
        m_f = rho * 4.0 / 3.0 * math.pi * a * b * c
    else:
        m_f = float(displaced_mass)  # type: ignore[arg-type]
        if not (math.isfinite(m_f) and m_f > 0):
            raise ParameterError("displaced_mass", f"must be > 0 kg, got {displaced_mass!r}")
    m = m_f if mass is None else float(mass)
    if not (math.isfinite(m) and m > 0):
        raise ParameterError("mass", f"must be a finite number > 0 kg, got {mass!r}")
    I_cg = solid_ellipsoid_inertia(m, a, b, c)
    M_RB = rigid_body_mass_matrix(m, I_cg, r_g)
    M_A = ellipsoid_added_mass(a, b, c, m_f)
    if roll_added_inertia_ratio is not None:
        M_A[3, 3] = roll_added_inertia_ratio * I_cg[0]
    return VehicleParams(
        name=name,
        M_RB=M_RB,
        M_A=M_A,
        D_l=np.zeros(6) if D_l is None else np.asarray(D_l, dtype=float),
        D_q=np.asarray(D_q, dtype=float),
        W=m * g,
        B=m_f * g,
        r_g=np.asarray(r_g, dtype=float),
        r_b=np.asarray(r_b, dtype=float),
        gamma=np.asarray(gamma, dtype=float),
        crossflow=crossflow,
        description=description,
    )
