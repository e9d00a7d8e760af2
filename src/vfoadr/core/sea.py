"""First-order wave loads on a submerged prolate spheroid, summed once per step (SPEC §22.2).

A sea is a sum of linear deep-water components (amplitude a, frequency ω, wavenumber
k = ω²/g, direction of travel β, phase φ; :mod:`vfoadr.waves` realises them). At the centre
p = (x, y, z) of a spheroid of semi-axes a_s > b (linear eccentricity c = √(a_s² − b²), volume
V, axis e₁ = R(Θ) (1, 0, 0) in {n}), with A = a e^{−k max(z, 0)} and θ = k (x cos β + y sin β)
− ω t + φ, the module sums over the components (all in {n}, z down):

- the particle velocity Σ A ω (cos θ cos β, cos θ sin β, −sin θ) and acceleration
  Σ A ω² (sin θ cos β, sin θ sin β, cos θ);
- the Froude-Krylov force F = −∫_V ∇p dV = ρ V Σ A ω² Φ(μ) (sin θ cos β, sin θ sin β, cos θ);
- its moment about the centre M = −∫_V r × ∇p dV = −ρ g V c² Σ A k² Ψ(μ)
  [cos θ (γ w₂ − α w₁) + sin θ (α w₂ + γ w₁)], with α = e₁ · (cos β, sin β, 0), γ = e₁,z,
  w₁ = e₁ × (cos β, sin β, 0), w₂ = e₁ × (0, 0, 1);
- the pressure head of the incident wave at the centre Σ A cos θ (m: p_dyn / ρ g).

Φ(μ) = 3 (sin λ − λ cos λ) / λ³ and Ψ(μ) = 3 ((3 − λ²) sin λ − 3 λ cos λ) / λ⁵, λ = √μ, are the
spheroid's averages of the incident field (Φ(0) = 1, Ψ(0) = 1/5): the volume integral of
e^{q·r} over the spheroid is V Φ(−qᵀ A q) for A = R D² Rᵀ, D = diag(a_s, b, b), and with
q = k (i cos β, i sin β, −1) (q · q = 0) μ = −c² (e₁ · q)²; the module takes μ = c² k² α², the
value of a level axis (exact for a level hull, as an RAO table is; the error is O(k² c² γ²)).

Per step (:func:`update`), the components' phasors A e^{iθ} advance by the factor
e^{−k Δz} e^{iδ}, δ = k (Δx cos β + Δy sin β) − ω Δt, from truncated series (no transcendental
call per component), and are computed afresh every ``every`` steps or when the size of δ or
of k Δz could exceed 0.2; Φ and Ψ are their series in μ up to μ = 2 (to 10⁻¹³), the closed
forms above beyond. The rigid body reads the sums at a stage time t_k + s as the sums at t_k
plus s times their slope over the last step (:func:`at`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._jit import fast_kernel, inline_kernel, kernel
from .kinematics import rotation
from .measured import world_velocity

__all__ = [
    "FIELDS",
    "HEADER",
    "MU_SERIES",
    "N_SUMS",
    "at",
    "block",
    "block_size",
    "exact_sums",
    "init",
    "shape_factors",
    "sums",
    "update",
]

Array = NDArray[np.float64]

#: Fields of each component, each a run of n numbers in the block: k cos β, k sin β, ω,
#: cos β, sin β, k, a, φ, c² k², ρ V ω², ρ g V c² k², then the phasor A e^{iθ} (real, imaginary).
FIELDS = ("KC", "KS", "W", "CB", "SB", "K", "A", "PH", "L2", "RV", "KM", "PR", "PI")
(F_KC, F_KS, F_W, F_CB, F_SB, F_K, F_A, F_PH, F_L2, F_RV, F_KM, F_PR, F_PI) = range(len(FIELDS))
#: The sums, in this order: velocity (3), acceleration (3), force (3), moment (3), head (1).
N_SUMS = 13
#: Header of the block: the sums at t_k, at t_{k−1}, the centre and time they were taken at,
#: the previous time, the step count, the resync period, the number of series components, the
#: number of components, the largest k and ω, the sums' slopes over the last step.
H_NOW = 0
H_PREV = H_NOW + N_SUMS
H_POS = H_PREV + N_SUMS
H_T = H_POS + 3
H_TPREV = H_T + 1
H_COUNT = H_TPREV + 1
H_EVERY = H_COUNT + 1
H_NS = H_EVERY + 1
H_N = H_NS + 1
H_KMAX = H_N + 1
H_WMAX = H_KMAX + 1
H_SLOPE = H_WMAX + 1
HEADER = H_SLOPE + N_SUMS
#: Φ and Ψ are their series up to this μ.
MU_SERIES = 2.0
#: The largest size of δ (and of k Δz) the advance's series take; beyond it the phasors are
#: recomputed.
DELTA_MAX = 0.2
_PHI = np.array(
    [3.0 * (-1) ** n / (math.factorial(2 * n) * (2 * n + 1) * (2 * n + 3)) for n in range(8)]
)
_PSI = np.array(
    [
        6.0 * (m + 1) * (-1) ** m / (math.factorial(2 * m + 2) * (2 * m + 3) * (2 * m + 5))
        for m in range(8)
    ]
)

# the coefficients as names, which numba freezes into the machine code of the loops
(P0, P1, P2, P3, P4, P5, P6, P7) = (float(v) for v in _PHI)
(Q0, Q1, Q2, Q3, Q4, Q5, Q6, Q7) = (float(v) for v in _PSI)


@inline_kernel
def _phi_series(mu):  # type: ignore[no-untyped-def]
    return P0 + mu * (P1 + mu * (P2 + mu * (P3 + mu * (P4 + mu * (P5 + mu * (P6 + mu * P7))))))


@inline_kernel
def _psi_series(mu):  # type: ignore[no-untyped-def]
    return Q0 + mu * (Q1 + mu * (Q2 + mu * (Q3 + mu * (Q4 + mu * (Q5 + mu * (Q6 + mu * Q7))))))


@kernel
def shape_factors(mu):  # type: ignore[no-untyped-def]
    """Φ(μ) and Ψ(μ) of the spheroid's field averages (module doc), μ ≥ 0."""
    if mu <= MU_SERIES:
        return _phi_series(mu), _psi_series(mu)
    lam = math.sqrt(mu)
    s, c = math.sin(lam), math.cos(lam)
    return (
        3.0 * (s - lam * c) / (lam * mu),
        3.0 * ((3.0 - mu) * s - 3.0 * lam * c) / (lam * mu * mu),
    )


def block_size(n: int) -> int:
    """Numbers in the block of a sea of n components.

    Parameters
    ----------
    n : int
        Components.

    Returns
    -------
    int
        The header and each field of :data:`FIELDS` over the components.
    """
    return HEADER + len(FIELDS) * n


def block(
    omega: Array,
    k: Array,
    amplitude: Array,
    heading: Array,
    phase: Array,
    semi_axes: tuple[float, float],
    rho: float,
    g: float,
    every: int,
) -> Array:
    """The block of a sea acting on a spheroid (header zero until :func:`init`).

    Parameters
    ----------
    omega, k, amplitude, heading, phase : ndarray
        The components (rad/s, 1/m, m, rad, rad).
    semi_axes : (float, float)
        The spheroid's semi-axes a_s > b (m).
    rho, g : float
        Water density (kg/m³), gravity (m/s²).
    every : int
        Steps between fresh computations of the phasors.

    Returns
    -------
    ndarray
        The flat block: the header, then each field of :data:`FIELDS` over the components, the
        components whose μ can pass :data:`MU_SERIES` last.
    """
    a_s, b = semi_axes
    c2 = a_s * a_s - b * b
    vol = 4.0 / 3.0 * math.pi * a_s * b * b
    order = np.argsort(k * k * c2 > MU_SERIES, kind="stable")
    w, kk, amp, beta, ph = (
        np.asarray(v, dtype=float)[order] for v in (omega, k, amplitude, heading, phase)
    )
    n = w.size
    out = np.zeros(block_size(n))
    cols = {
        "KC": kk * np.cos(beta),
        "KS": kk * np.sin(beta),
        "W": w,
        "CB": np.cos(beta),
        "SB": np.sin(beta),
        "K": kk,
        "A": amp,
        "PH": ph,
        "L2": c2 * kk * kk,
        "RV": rho * vol * w * w,
        "KM": rho * g * vol * c2 * kk * kk,
    }
    for f, name in enumerate(FIELDS):
        if name in cols:
            out[HEADER + f * n : HEADER + (f + 1) * n] = cols[name]
    out[H_EVERY] = float(max(int(every), 1))
    out[H_NS] = float(np.count_nonzero(kk * kk * c2 <= MU_SERIES))
    out[H_N] = float(n)
    out[H_KMAX] = float(np.max(kk)) if n else 0.0
    out[H_WMAX] = float(np.max(w)) if n else 0.0
    return out


@kernel
def _sync(G, o, t, x, y, z):  # type: ignore[no-untyped-def]
    # the phasors computed afresh at (x, y, z, t)
    n = int(G[o + H_N])
    b = o + HEADER
    zz = max(z, 0.0)
    for i in range(n):
        th = G[b + F_KC * n + i] * x + G[b + F_KS * n + i] * y - G[b + F_W * n + i] * t
        th += G[b + F_PH * n + i]
        d = G[b + F_A * n + i] * math.exp(-G[b + F_K * n + i] * zz)
        G[b + F_PR * n + i] = d * math.cos(th)
        G[b + F_PI * n + i] = d * math.sin(th)


@kernel
def _field(G, o, f):  # type: ignore[no-untyped-def]
    # field f of the block as its own array (a view): loops over views vectorise
    n = int(G[o + H_N])
    b = o + HEADER + f * n
    return G[b : b + n]


@fast_kernel
def _kinematic_sums(G, o, dx, dy, dz, dt):  # type: ignore[no-untyped-def]
    # the phasors times e^{−k Δz} e^{iδ} from their series (|δ|, k |Δz| ≤ DELTA_MAX; exactly
    # unchanged for zero steps), then the velocity, acceleration and head over every component
    # (the force and moment are a loop apart, which keeps each loop's sums in registers)
    kc, ks, W, kk = _field(G, o, F_KC), _field(G, o, F_KS), _field(G, o, F_W), _field(G, o, F_K)
    PR, PI, CB, SB = _field(G, o, F_PR), _field(G, o, F_PI), _field(G, o, F_CB), _field(G, o, F_SB)
    u0 = u1 = u2 = a0 = a1 = a2 = hd = 0.0
    for i in range(PR.size):
        w = W[i]
        d = kc[i] * dx + ks[i] * dy - w * dt
        e = -kk[i] * dz
        d2 = d * d
        cs = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0))))
        sn = d * (
            1.0
            + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (1.0 / 362880.0))))
        )
        ex = 1.0 + e * (
            1.0
            + e
            * (
                0.5
                + e
                * (
                    1.0 / 6.0
                    + e * (1.0 / 24.0 + e * (1.0 / 120.0 + e * (1.0 / 720.0 + e * (1.0 / 5040.0))))
                )
            )
        )
        p0 = PR[i]
        q0 = PI[i]
        pr = ex * (p0 * cs - q0 * sn)
        pi = ex * (p0 * sn + q0 * cs)
        PR[i] = pr
        PI[i] = pi
        cb = CB[i]
        sb = SB[i]
        wp = w * pr
        u0 += wp * cb
        u1 += wp * sb
        u2 -= w * pi
        wq = w * w * pi
        a0 += wq * cb
        a1 += wq * sb
        a2 += w * wp
        hd += pr
    return u0, u1, u2, a0, a1, a2, hd


@fast_kernel
def _series_sums(G, o, ex, ey, ez):  # type: ignore[no-untyped-def]
    # force and moment over the components whose Φ and Ψ are their series (the first NS)
    ns = int(G[o + H_NS])
    PR, PI = _field(G, o, F_PR), _field(G, o, F_PI)
    CB, SB, L2 = _field(G, o, F_CB), _field(G, o, F_SB), _field(G, o, F_L2)
    RV, KM = _field(G, o, F_RV), _field(G, o, F_KM)
    f0 = f1 = f2 = s2 = gx = gy = gz = 0.0
    for i in range(ns):
        pr = PR[i]
        pi = PI[i]
        cb = CB[i]
        sb = SB[i]
        al = ex * cb + ey * sb
        mu = L2[i] * al * al
        fk = RV[i] * _phi_series(mu)
        f0 += fk * pi * cb
        f1 += fk * pi * sb
        f2 += fk * pr
        km = KM[i] * _psi_series(mu)
        s2 += km * (pr * ez + pi * al)
        gq = km * (pi * ez - pr * al)
        gx -= gq * sb
        gy += gq * cb
        gz += gq * (ex * sb - ey * cb)
    return f0, f1, f2, s2, gx, gy, gz


@kernel
def sums(G, o, ex, ey, ez, out, dx, dy, dz, dt):  # type: ignore[no-untyped-def]
    """The sums of the module doc into ``out`` (N_SUMS), axis e₁, after the phasors moved.

    The phasors first advance by (Δx, Δy, Δz, Δt) (zeros: they stay as they are).
    """
    u0, u1, u2, a0, a1, a2, hd = _kinematic_sums(G, o, dx, dy, dz, dt)
    f0, f1, f2, s2, gx, gy, gz = _series_sums(G, o, ex, ey, ez)
    n = int(G[o + H_N])
    b = o + HEADER
    for i in range(int(G[o + H_NS]), n):
        pr = G[b + F_PR * n + i]
        pi = G[b + F_PI * n + i]
        cb = G[b + F_CB * n + i]
        sb = G[b + F_SB * n + i]
        al = ex * cb + ey * sb
        p, q = shape_factors(G[b + F_L2 * n + i] * al * al)
        fk = G[b + F_RV * n + i] * p
        f0 += fk * pi * cb
        f1 += fk * pi * sb
        f2 += fk * pr
        km = G[b + F_KM * n + i] * q
        s2 += km * (pr * ez + pi * al)
        gq = km * (pi * ez - pr * al)
        gx -= gq * sb
        gy += gq * cb
        gz += gq * (ex * sb - ey * cb)
    out[0], out[1], out[2] = u0, u1, u2
    out[3], out[4], out[5] = a0, a1, a2
    out[6], out[7], out[8] = f0, f1, f2
    # M = −Σ S w₂ − Σ G w₁ with S = K (A cos θ γ + A sin θ α), G = K (A sin θ γ − A cos θ α),
    # w₂ = e₁ × ẑ = (e₁,y, −e₁,x, 0), w₁ = γ (−sin β, cos β, 0) + (e₁,x sin β − e₁,y cos β) ẑ
    out[9] = -s2 * ey - ez * gx
    out[10] = s2 * ex - ez * gy
    out[11] = -gz
    out[12] = hd


@kernel
def _axis(phi, th, psi):  # type: ignore[no-untyped-def]
    # e₁ = R(Θ) (1, 0, 0), the first column of the rotation
    r = rotation(
        math.cos(phi), math.sin(phi), math.cos(th), math.sin(th), math.cos(psi), math.sin(psi)
    )
    return r[0], r[3], r[6]


@kernel
def init(G, o, t, x, h):  # type: ignore[no-untyped-def]
    """Phasors and sums at (t, x) and, as the previous step, at t − h where x was h ago.

    ``x`` is the plant state (η, ν); the earlier centre is η₁ − h R ν₁ (the start's velocity).
    """
    e1x, e1y, e1z = _axis(x[3], x[4], x[5])
    vx, vy, vz = world_velocity(x)  # the loop's own R ν₁
    _sync(G, o, t - h, x[0] - h * vx, x[1] - h * vy, x[2] - h * vz)
    sums(G, o, e1x, e1y, e1z, G[o + H_PREV : o + H_PREV + N_SUMS], 0.0, 0.0, 0.0, 0.0)
    _sync(G, o, t, x[0], x[1], x[2])
    sums(G, o, e1x, e1y, e1z, G[o + H_NOW : o + H_NOW + N_SUMS], 0.0, 0.0, 0.0, 0.0)
    for i in range(N_SUMS):
        G[o + H_SLOPE + i] = (G[o + H_NOW + i] - G[o + H_PREV + i]) / h
    G[o + H_POS] = x[0]
    G[o + H_POS + 1] = x[1]
    G[o + H_POS + 2] = x[2]
    G[o + H_TPREV] = t - h
    G[o + H_T] = t
    G[o + H_COUNT] = 0.0


@kernel
def update(G, o, t, x):  # type: ignore[no-untyped-def]
    """The sums at step time t and plant state x; the last ones become the previous (t > T)."""
    if t == G[o + H_T]:
        return
    dx = x[0] - G[o + H_POS]
    dy = x[1] - G[o + H_POS + 1]
    dz = max(x[2], 0.0) - max(G[o + H_POS + 2], 0.0)
    dt = t - G[o + H_T]
    count = G[o + H_COUNT] + 1.0
    bound = G[o + H_KMAX] * (abs(dx) + abs(dy)) + G[o + H_WMAX] * abs(dt)
    if count >= G[o + H_EVERY] or bound > DELTA_MAX or G[o + H_KMAX] * abs(dz) > DELTA_MAX:
        _sync(G, o, t, x[0], x[1], x[2])
        count = 0.0
        dx = dy = dz = step = 0.0
    else:
        step = dt
    for i in range(N_SUMS):
        G[o + H_PREV + i] = G[o + H_NOW + i]
    e1x, e1y, e1z = _axis(x[3], x[4], x[5])
    sums(G, o, e1x, e1y, e1z, G[o + H_NOW : o + H_NOW + N_SUMS], dx, dy, dz, step)
    for i in range(N_SUMS):
        G[o + H_SLOPE + i] = (G[o + H_NOW + i] - G[o + H_PREV + i]) / dt
    G[o + H_POS] = x[0]
    G[o + H_POS + 1] = x[1]
    G[o + H_POS + 2] = x[2]
    G[o + H_TPREV] = G[o + H_T]
    G[o + H_T] = t
    G[o + H_COUNT] = count


@kernel
def at(G, o, t, i):  # type: ignore[no-untyped-def]
    """Sum ``i`` at time t: its value at the last step time plus its slope over that step."""
    return G[o + H_NOW + i] + (t - G[o + H_T]) * G[o + H_SLOPE + i]


def exact_sums(block_: Array, t: float, x: Any) -> Array:
    """The sums at (t, x) from phasors computed afresh (a copy of the block is used).

    Parameters
    ----------
    block_ : ndarray
        A block from :func:`block`.
    t : float
        Time (s).
    x : array_like
        Plant state, η at [0, 6).

    Returns
    -------
    ndarray, shape (N_SUMS,)
        Velocity, acceleration, force, moment (all in {n}) and head.
    """
    g = np.array(block_, dtype=float)
    xs = np.asarray(x, dtype=float)
    _sync(g, 0, float(t), float(xs[0]), float(xs[1]), float(xs[2]))
    out = np.empty(N_SUMS)
    e = _axis(float(xs[3]), float(xs[4]), float(xs[5]))
    sums(g, 0, e[0], e[1], e[2], out, 0.0, 0.0, 0.0, 0.0)
    return out
