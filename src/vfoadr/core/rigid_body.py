"""Plant: the Fossen 6-DoF rigid body with added mass, damping, restoring forces and currents.

The one implementation of the plant's equations (SPEC §1-§2):

    η̇ = J(η) ν
    M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) = Γ u + w_ext

with ν_r = ν − ν_c, ν_c = [Rᵀ V_c; 0] and ν̇_c = [−ω × (Rᵀ V_c) + Rᵀ V̇_c; 0] (Fossen 2021,
eqs. 10.1-10.4, 2.18, 4.6, 3.46, 6.99). The controller's command ``u`` (six generalised forces) is
held over the step and mapped to the body by the actuated axes Γ.

Plant contract (what :mod:`vfoadr.core.loop` needs of a plant module):

``NX``
    State size; ``x[0:12] = [η, ν]`` always, further entries are the plant's own (actuator
    states of an actuated vehicle).
``NU``
    Size of the controller's command.
``N_WORK``
    Work space of :func:`rhs` (floats).
``ROW``
    :class:`~vfoadr.core.layout.Layout` of the plant's parameter row.
``NA``
    Size of the plant's set-point array ``ua``: what :func:`rhs` reads as its held input.
``LOGGED``, ``SIGNALS``
    Number of the plant's own entries logged every sample (after the controller's), and their
    description as signals (name, components, units, description); 0 and ``()`` here.
``DELIVERED``
    Where :func:`command` reports the generalised force τ (6, {B}) its actuators deliver over
    the step: the offset of six entries in ``lg``, or −1 for "as commanded" (here: the loop
    reports ``u[0:6]``). After ``command`` the loop copies it into the measured vector's
    ``DELIVERED`` block (:mod:`vfoadr.core.measured`), which the controller reads at the next
    step (VFO-ADR's ``eso_delivered``, SPEC §14.7).
``reach(P, m, box)``
    Once per step, before the controller's: the per-axis box of the generalised force Γτ the
    plant can deliver at the body velocity the controller reads (``m[6:12]`` of the measured
    vector, measured or estimated; the plant's own state is not used), lower bounds into
    ``box[0:6]``, upper bounds into ``box[6:12]``, ±inf where unbounded. The loop copies it
    into the measured vector's ``REACH`` block (:mod:`vfoadr.core.measured`), which VFO-ADR's
    ``command_limit`` reads (SPEC §14.8). Here: unbounded.
``init(P, grid, x)``
    Sets the plant's own initial states ``x[12:NX]`` (η and ν are set by the loop) and the
    environment's (a sea's phasors at the start).
``environment(P, grid, t, x)``
    Once per step, at t_k, before the sensor measures: brings the environment's per-step state
    to (t_k, x) (a sea: its sums at the hull, :mod:`vfoadr.core.sea`) and returns (on, head):
    whether a sea is on and the incident wave's pressure head at the body origin (m), which the
    loop puts in the measured vector's ``SEA`` block for a depth sensor. Here: that.
``command(P, grid, t, x, u, ua, lg)``
    Once per step, at t_k, before the RK4 step: turns the controller's command ``u`` (its
    ``OUT`` head, six generalised forces first) and the state into the set-points ``ua`` held
    over the step (allocation and saturation of an actuated vehicle), and writes the ``LOGGED``
    entries of this sample into ``lg``. Here: ``ua = u[0:6]``, nothing logged.
``rhs(P, grid, t, X, xo, u, D, do, w)``
    Writes ẋ of the state ``X[xo:xo+NX]`` with the held set-points ``u`` (= ``ua``) into
    ``D[do:do+NX]``; ``grid`` holds sampled environment data (current samples), ``w`` is work
    space.
``pack(vehicle, env, h, t_final)``
    The parameter row and the environment grid of one run (Python).

A new plant is a new module with these names, chosen with :class:`vfoadr.engine.Components`
(or implied by a vehicle with a ``plant_module`` attribute); ``tests/contracts/lagged_plant.py``
(this body behind first-order actuators, 18 states) and :mod:`vfoadr.core.remus_actuated`
(REMUS 100 with propeller and fins, 15 states) are two more.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import sea
from ._jit import inline_kernel, kernel
from .kinematics import rotation
from .layout import Layout

__all__ = [
    "DELIVERED",
    "DEPENDS",
    "LOGGED",
    "NA",
    "NU",
    "NX",
    "N_WORK",
    "ROW",
    "SIGNALS",
    "command",
    "environment",
    "hydrodynamics",
    "init",
    "pack",
    "reach",
    "rhs",
    "rotation",
]

Array = NDArray[np.float64]

#: Modules whose compiled code this one calls (their sources join the loop's cache key).
DEPENDS = ("vfoadr.core.sea",)

NX = 12
NU = 6
NA = 6
N_WORK = 1
LOGGED = 0
#: Where :func:`command` reports the generalised force delivered over the step: an offset of 6
#: entries in its logged ``lg``, or −1 (here) for "as commanded": the loop then reports u[0:6].
DELIVERED = -1
SIGNALS: tuple[tuple[str, tuple[str, ...], tuple[str, ...], str], ...] = ()

#: Current types in the row: none, constant, Gauss-Markov grid (linear interpolation between
#: samples of step dt), and a user function of time sampled at the integrator's stage times.
CUR_NONE, CUR_CONSTANT, CUR_GRID, CUR_STAGES = 0.0, 1.0, 2.0, 3.0

ROW = Layout(
    "RigidBody",
    [
        # all at the body origin, row-major 6x6 matrices
        ("M_INV", 36),
        ("M_RB", 36),
        ("M_A", 36),
        ("D_L", 36),
        ("D_Q", 6),
        ("W", 1),
        ("B", 1),
        ("R_G", 3),
        ("R_B", 3),
        ("GAMMA", 6),
        # strip-theory cross-flow drag: on, length, 0.5 ρ D C_d dx, strips
        ("CF_ON", 1),
        ("CF_L", 1),
        ("CF_K", 1),
        ("CF_N", 1),
        # 0: midpoint strips, sway and heave; 1: Fossen's crossFlowDrag (n + 1 nodes, sway only)
        ("CF_MODE", 1),
        # e^{-c_i U_r} on row i of D_L (c_i; all zero: no fading)
        ("FADE", 6),
        # hull lift and drag at angle of attack: on, ½ ρ S, C_D0, C_Lα, 1 / (π e AR)
        ("LD_ON", 1),
        ("LD_Q", 1),
        ("LD_CD0", 1),
        ("LD_CLA", 1),
        ("LD_KI", 1),
        # environment: current type (CUR_*), constant velocity, grid step; external wrench
        ("CUR_TYPE", 1),
        ("CUR_V", 3),
        ("CUR_DT", 1),
        ("WRENCH_ON", 1),
        ("WRENCH", 6),
        # rows of the current's samples in the grid (the sea's block follows them)
        ("CUR_N", 1),
        # a sea (vfoadr.core.sea): on, its block's offset in the flat grid, the step (s), the
        # particle velocity in ν_r (1: relative velocity; 0: loads only), the Froude-Krylov
        # loads, the long-wave diffraction M_A u̇ (with loads only)
        ("SEA_ON", 1),
        ("SEA_OFF", 1),
        ("SEA_H", 1),
        ("SEA_REL", 1),
        ("SEA_FK", 1),
        ("SEA_DIFF", 1),
    ],
)
R = ROW.at


@inline_kernel
def _matvec(P, o, a0, a1, a2, a3, a4, a5):  # type: ignore[no-untyped-def]
    # the row-major 6x6 matrix at P[o] times a
    return (
        P[o] * a0 + P[o + 1] * a1 + P[o + 2] * a2 + P[o + 3] * a3 + P[o + 4] * a4 + P[o + 5] * a5,
        P[o + 6] * a0
        + P[o + 7] * a1
        + P[o + 8] * a2
        + P[o + 9] * a3
        + P[o + 10] * a4
        + P[o + 11] * a5,
        P[o + 12] * a0
        + P[o + 13] * a1
        + P[o + 14] * a2
        + P[o + 15] * a3
        + P[o + 16] * a4
        + P[o + 17] * a5,
        P[o + 18] * a0
        + P[o + 19] * a1
        + P[o + 20] * a2
        + P[o + 21] * a3
        + P[o + 22] * a4
        + P[o + 23] * a5,
        P[o + 24] * a0
        + P[o + 25] * a1
        + P[o + 26] * a2
        + P[o + 27] * a3
        + P[o + 28] * a4
        + P[o + 29] * a5,
        P[o + 30] * a0
        + P[o + 31] * a1
        + P[o + 32] * a2
        + P[o + 33] * a3
        + P[o + 34] * a4
        + P[o + 35] * a5,
    )


@inline_kernel
def _coriolis(P, o, u, v, w, p, q, r):  # type: ignore[no-untyped-def]
    # C(ν)ν of the mass matrix at P[o]: [ω × a₁; v × a₁ + ω × a₂], a = M ν (Fossen eq. 3.46)
    a0, a1, a2, a3, a4, a5 = _matvec(P, o, u, v, w, p, q, r)
    return (
        q * a2 - r * a1,
        r * a0 - p * a2,
        p * a1 - q * a0,
        (v * a2 - w * a1) + (q * a5 - r * a4),
        (w * a0 - u * a2) + (r * a3 - p * a5),
        (u * a1 - v * a0) + (p * a4 - q * a3),
    )


@kernel
def _crossflow(P, vr, wr, qr, rr):  # type: ignore[no-untyped-def]
    # strip-theory drag on the body: (Y, Z, M, N) summed over the strips
    length = P[R.CF_L]
    k = P[R.CF_K]
    n = int(P[R.CF_N])
    dx = length / n
    fy_s = 0.0
    fz_s = 0.0
    m_s = 0.0
    n_s = 0.0
    for i in range(n):
        x = -0.5 * length + dx * (i + 0.5)
        vl = vr + x * rr
        wl = wr - x * qr
        sp = math.sqrt(vl * vl + wl * wl)
        fy = -k * sp * vl
        fz = -k * sp * wl
        fy_s += fy
        fz_s += fz
        m_s += -(x * fz)
        n_s += x * fy
    return fy_s, fz_s, m_s, n_s


@kernel
def _crossflow_fossen(P, vr, rr):  # type: ignore[no-untyped-def]
    # Fossen's gnc.crossFlowDrag: nodes x_i = −L/2 + i dx, i = 0..n, each weighted dx
    length = P[R.CF_L]
    k = P[R.CF_K]
    n = int(P[R.CF_N])
    dx = length / n
    fy_s = 0.0
    n_s = 0.0
    for i in range(n + 1):
        x = -0.5 * length + dx * i
        vl = vr + x * rr
        fy = -k * abs(vl) * vl
        fy_s += fy
        n_s += x * fy
    return fy_s, n_s


@kernel
def hydrodynamics(P, vr0, vr1, vr2, p, q, r):  # type: ignore[no-untyped-def]
    """The hull's dissipative forces at ν_r: −D(ν_r) ν_r, cross-flow drag, lift and drag.

    SPEC §2 and §14.6. Returns the six components acting on the body.
    """
    c0, c1, c2, c3, c4, c5 = _matvec(P, R.D_L, vr0, vr1, vr2, p, q, r)
    ur2 = vr0 * vr0 + vr1 * vr1 + vr2 * vr2
    if P[R.FADE] != 0.0 or P[R.FADE + 1] != 0.0 or P[R.FADE + 2] != 0.0:
        # Fossen's remus100.py: linear damping vanishes at speed, where drag and lift dominate
        u_r = math.sqrt(ur2)
        c0 *= math.exp(-P[R.FADE] * u_r)
        c1 *= math.exp(-P[R.FADE + 1] * u_r)
        c2 *= math.exp(-P[R.FADE + 2] * u_r)
    if P[R.FADE + 3] != 0.0 or P[R.FADE + 4] != 0.0 or P[R.FADE + 5] != 0.0:
        u_r = math.sqrt(ur2)
        c3 *= math.exp(-P[R.FADE + 3] * u_r)
        c4 *= math.exp(-P[R.FADE + 4] * u_r)
        c5 *= math.exp(-P[R.FADE + 5] * u_r)
    f0 = -(c0 + P[R.D_Q] * abs(vr0) * vr0)
    f1 = -(c1 + P[R.D_Q + 1] * abs(vr1) * vr1)
    f2 = -(c2 + P[R.D_Q + 2] * abs(vr2) * vr2)
    f3 = -(c3 + P[R.D_Q + 3] * abs(p) * p)
    f4 = -(c4 + P[R.D_Q + 4] * abs(q) * q)
    f5 = -(c5 + P[R.D_Q + 5] * abs(r) * r)
    if P[R.CF_ON] != 0.0:
        if P[R.CF_MODE] != 0.0:
            fy, fn = _crossflow_fossen(P, vr1, r)
            f1 += fy
            f5 += fn
        else:
            fy, fz, fm, fn = _crossflow(P, vr1, vr2, q, r)
            f1 += fy
            f2 += fz
            f4 += fm
            f5 += fn
    if P[R.LD_ON] != 0.0:
        # Fossen's gnc.forceLiftDrag: the hull as a wing at α, flow axes to body axes
        alpha = math.atan2(vr2, vr0)
        cl = P[R.LD_CLA] * alpha
        cd = P[R.LD_CD0] + P[R.LD_KI] * cl * cl
        f_drag = P[R.LD_Q] * ur2 * cd
        f_lift = P[R.LD_Q] * ur2 * cl
        ca, sa = math.cos(alpha), math.sin(alpha)
        f0 += -ca * f_drag + sa * f_lift
        f2 += -sa * f_drag - ca * f_lift
    return f0, f1, f2, f3, f4, f5


@kernel
def _current(P, grid, t):  # type: ignore[no-untyped-def]
    # V_c and V̇_c in {G} at time t
    typ = P[R.CUR_TYPE]
    if typ == CUR_CONSTANT:
        return P[R.CUR_V], P[R.CUR_V + 1], P[R.CUR_V + 2], 0.0, 0.0, 0.0
    dt = P[R.CUR_DT]
    n = int(P[R.CUR_N])
    x = max(t, 0.0) / dt
    if typ == CUR_STAGES:
        # samples of the user's (V_c, V̇_c) at every stage time t_k, t_k + h/2
        j = min(int(x + 0.5), n - 1)
        return grid[j, 0], grid[j, 1], grid[j, 2], grid[j, 3], grid[j, 4], grid[j, 5]
    k = int(x)
    if k >= n - 1:
        return grid[n - 1, 0], grid[n - 1, 1], grid[n - 1, 2], 0.0, 0.0, 0.0
    frac = x - k
    a0, a1, a2 = grid[k, 0], grid[k, 1], grid[k, 2]
    b0, b1, b2 = grid[k + 1, 0], grid[k + 1, 1], grid[k + 1, 2]
    return (
        a0 + frac * (b0 - a0),
        a1 + frac * (b1 - a1),
        a2 + frac * (b2 - a2),
        (b0 - a0) / dt,
        (b1 - a1) / dt,
        (b2 - a2) / dt,
    )


@kernel
def _fluid(P, grid, t):  # type: ignore[no-untyped-def]
    # the water's velocity and acceleration in {G} the hydrodynamics see: the current's, and
    # a sea's particle velocity at the hull where it enters the relative velocity
    vc0 = vc1 = vc2 = ac0 = ac1 = ac2 = 0.0
    if P[R.CUR_TYPE] != CUR_NONE:
        vc0, vc1, vc2, ac0, ac1, ac2 = _current(P, grid, t)
    if P[R.SEA_REL] != 0.0:
        G = grid.reshape(-1)
        o = int(P[R.SEA_OFF])
        vc0 += sea.at(G, o, t, 0)
        vc1 += sea.at(G, o, t, 1)
        vc2 += sea.at(G, o, t, 2)
        ac0 += sea.at(G, o, t, 3)
        ac1 += sea.at(G, o, t, 4)
        ac2 += sea.at(G, o, t, 5)
    return vc0, vc1, vc2, ac0, ac1, ac2


@kernel
def _in_body(r00, r01, r02, r10, r11, r12, r20, r21, r22, w0, w1, w2):  # type: ignore[no-untyped-def]
    # Rᵀ w: a vector in {n} in the body's axes
    return (
        r00 * w0 + r10 * w1 + r20 * w2,
        r01 * w0 + r11 * w1 + r21 * w2,
        r02 * w0 + r12 * w1 + r22 * w2,
    )


@kernel
def _sea_loads(P, grid, t, r00, r01, r02, r10, r11, r12, r20, r21, r22):  # type: ignore[no-untyped-def]
    # a sea's first-order loads at the hull's centre (the body origin) in {B}: Froude-Krylov,
    # and the long-wave diffraction M_A Rᵀ u̇ with the loads-only model
    G = grid.reshape(-1)
    o = int(P[R.SEA_OFF])
    f0 = f1 = f2 = f3 = f4 = f5 = 0.0
    if P[R.SEA_FK] != 0.0:
        f0, f1, f2 = _in_body(
            r00, r01, r02, r10, r11, r12, r20, r21, r22,
            sea.at(G, o, t, 6), sea.at(G, o, t, 7), sea.at(G, o, t, 8),
        )  # fmt: skip
        f3, f4, f5 = _in_body(
            r00, r01, r02, r10, r11, r12, r20, r21, r22,
            sea.at(G, o, t, 9), sea.at(G, o, t, 10), sea.at(G, o, t, 11),
        )  # fmt: skip
    if P[R.SEA_DIFF] != 0.0:
        a0, a1, a2 = _in_body(
            r00, r01, r02, r10, r11, r12, r20, r21, r22,
            sea.at(G, o, t, 3), sea.at(G, o, t, 4), sea.at(G, o, t, 5),
        )  # fmt: skip
        c0, c1, c2, c3, c4, c5 = _matvec(P, R.M_A, a0, a1, a2, 0.0, 0.0, 0.0)
        f0 += c0
        f1 += c1
        f2 += c2
        f3 += c3
        f4 += c4
        f5 += c5
    return f0, f1, f2, f3, f4, f5


@kernel
def init(P, grid, x):  # type: ignore[no-untyped-def]
    """No states of its own; a sea's phasors and sums at the start."""
    if P[R.SEA_ON] != 0.0:
        sea.init(grid.reshape(-1), int(P[R.SEA_OFF]), 0.0, x, P[R.SEA_H])


@kernel
def environment(P, grid, t, x):  # type: ignore[no-untyped-def]
    """A sea's sums at (t_k, x); returns (on, the incident wave's pressure head in m)."""
    if P[R.SEA_ON] == 0.0:
        return 0.0, 0.0
    G = grid.reshape(-1)
    o = int(P[R.SEA_OFF])
    sea.update(G, o, t, x)
    return 1.0, sea.at(G, o, t, 12)


@kernel
def reach(P, m, box):  # type: ignore[no-untyped-def]
    """The reachable box of Γτ: unbounded (the rigid body applies any command)."""
    for i in range(6):
        box[i] = -math.inf
        box[6 + i] = math.inf


@kernel
def command(P, grid, t, x, u, ua, lg):  # type: ignore[no-untyped-def]
    """The generalised forces act as commanded: ``ua = u[0:6]`` (Γ is applied in :func:`rhs`)."""
    for i in range(6):
        ua[i] = u[i]


@kernel
def rhs(P, grid, t, X, xo, u, D, do, w):  # type: ignore[no-untyped-def]
    """ẋ of the plant state ``X[xo:xo+12]`` with the held command ``u``, into ``D[do:do+12]``."""
    phi, th, psi = X[xo + 3], X[xo + 4], X[xo + 5]
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(th), math.sin(th)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    nu0, nu1, nu2 = X[xo + 6], X[xo + 7], X[xo + 8]
    p, q, r = X[xo + 9], X[xo + 10], X[xo + 11]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation(cphi, sphi, cth, sth, cpsi, spsi)
    D[do] = r00 * nu0 + r01 * nu1 + r02 * nu2
    D[do + 1] = r10 * nu0 + r11 * nu1 + r12 * nu2
    D[do + 2] = r20 * nu0 + r21 * nu1 + r22 * nu2
    D[do + 3] = p + (sphi * q + cphi * r) * sth / cth
    D[do + 4] = cphi * q - sphi * r
    D[do + 5] = (sphi * q + cphi * r) / cth

    # g(η) (Fossen eq. 4.6)
    Wt, Bt = P[R.W], P[R.B]
    xg, yg, zg = P[R.R_G], P[R.R_G + 1], P[R.R_G + 2]
    xb, yb, zb = P[R.R_B], P[R.R_B + 1], P[R.R_B + 2]
    g0 = (Wt - Bt) * sth
    g1 = -(Wt - Bt) * cth * sphi
    g2 = -(Wt - Bt) * cth * cphi
    g3 = -(yg * Wt - yb * Bt) * cth * cphi + (zg * Wt - zb * Bt) * cth * sphi
    g4 = (zg * Wt - zb * Bt) * sth + (xg * Wt - xb * Bt) * cth * cphi
    g5 = -(xg * Wt - xb * Bt) * cth * sphi - (yg * Wt - yb * Bt) * sth
    f0 = P[R.GAMMA] * u[0] - g0
    f1 = P[R.GAMMA + 1] * u[1] - g1
    f2 = P[R.GAMMA + 2] * u[2] - g2
    f3 = P[R.GAMMA + 3] * u[3] - g3
    f4 = P[R.GAMMA + 4] * u[4] - g4
    f5 = P[R.GAMMA + 5] * u[5] - g5

    # rigid-body Coriolis on ν; added-mass Coriolis and damping on ν_r
    c0, c1, c2, c3, c4, c5 = _coriolis(P, R.M_RB, nu0, nu1, nu2, p, q, r)
    f0 -= c0
    f1 -= c1
    f2 -= c2
    f3 -= c3
    f4 -= c4
    f5 -= c5
    vr0, vr1, vr2 = nu0, nu1, nu2
    water = P[R.CUR_TYPE] != CUR_NONE or P[R.SEA_REL] != 0.0
    if water:
        vc0, vc1, vc2, ac0, ac1, ac2 = _fluid(P, grid, t)
        # ν_c = Rᵀ V_c (linear part), ν̇_c = −ω × ν_c + Rᵀ V̇_c
        b0 = r00 * vc0 + r10 * vc1 + r20 * vc2
        b1 = r01 * vc0 + r11 * vc1 + r21 * vc2
        b2 = r02 * vc0 + r12 * vc1 + r22 * vc2
        d0 = r00 * ac0 + r10 * ac1 + r20 * ac2
        d1 = r01 * ac0 + r11 * ac1 + r21 * ac2
        d2 = r02 * ac0 + r12 * ac1 + r22 * ac2
        vr0 = nu0 - b0
        vr1 = nu1 - b1
        vr2 = nu2 - b2
    c0, c1, c2, c3, c4, c5 = _coriolis(P, R.M_A, vr0, vr1, vr2, p, q, r)
    f0 -= c0
    f1 -= c1
    f2 -= c2
    f3 -= c3
    f4 -= c4
    f5 -= c5
    # D(ν_r) ν_r: linear (faded), quadratic, cross-flow, and the hull's lift and drag
    c0, c1, c2, c3, c4, c5 = hydrodynamics(P, vr0, vr1, vr2, p, q, r)
    f0 += c0
    f1 += c1
    f2 += c2
    f3 += c3
    f4 += c4
    f5 += c5
    if water:
        # M_A ν̇_c: the added mass sees the accelerating current (and a sea's particles: the
        # long-wave diffraction load)
        c0, c1, c2, c3, c4, c5 = _matvec(
            P,
            R.M_A,
            -(q * b2 - r * b1) + d0,
            -(r * b0 - p * b2) + d1,
            -(p * b1 - q * b0) + d2,
            0.0,
            0.0,
            0.0,
        )
        f0 += c0
        f1 += c1
        f2 += c2
        f3 += c3
        f4 += c4
        f5 += c5
    if P[R.SEA_ON] != 0.0:
        c0, c1, c2, c3, c4, c5 = _sea_loads(P, grid, t, r00, r01, r02, r10, r11, r12, r20, r21, r22)
        f0 += c0
        f1 += c1
        f2 += c2
        f3 += c3
        f4 += c4
        f5 += c5
    if P[R.WRENCH_ON] != 0.0:
        f0 += P[R.WRENCH]
        f1 += P[R.WRENCH + 1]
        f2 += P[R.WRENCH + 2]
        f3 += P[R.WRENCH + 3]
        f4 += P[R.WRENCH + 4]
        f5 += P[R.WRENCH + 5]
    a0, a1, a2, a3, a4, a5 = _matvec(P, R.M_INV, f0, f1, f2, f3, f4, f5)
    D[do + 6] = a0
    D[do + 7] = a1
    D[do + 8] = a2
    D[do + 9] = a3
    D[do + 10] = a4
    D[do + 11] = a5


def pack(
    vehicle: Any, env: Any = None, h: float = 1e-3, t_final: float = 0.0
) -> tuple[Array, Array]:
    """The parameter row and the environment grid of one run.

    Parameters
    ----------
    vehicle : VehicleParams
        The vehicle: inertia, damping, restoring terms, Γ, cross-flow and lift/drag models.
    env : Environment, optional
        Constant, Gauss-Markov or time-function current; constant wrench. A wrench that is a
        user function is written into the row by the caller at every step.
    h : float
        Step, for sampling a current given as a function of time at the stage times.
    t_final : float
        Horizon, likewise.

    Returns
    -------
    row : ndarray, shape (ROW.size,)
        The vehicle's matrices and constants, the current's kind and constant velocity, and the
        wrench flag and constant wrench, in their sections of :data:`ROW`.
    grid : ndarray, shape (n, 6)
        Sampled current (one zero row when unused): a Gauss-Markov current's velocity (m/s)
        in columns 0 to 2 at its grid step, or a function's velocity (m/s) and acceleration
        (m/s²) at every h/2 up to ``t_final``.

    Raises
    ------
    ParameterError
        For a current function that returns a non-finite value.
    """
    P = ROW.zeros()
    ROW.put(P, "M_INV", vehicle.M_inv)
    ROW.put(P, "M_RB", vehicle.M_RB)
    ROW.put(P, "M_A", vehicle.M_A)
    ROW.put(P, "D_L", vehicle.D_l)
    ROW.put(P, "D_Q", vehicle.D_q)
    P[R.W], P[R.B] = vehicle.W, vehicle.B
    ROW.put(P, "R_G", vehicle.r_g)
    ROW.put(P, "R_B", vehicle.r_b)
    ROW.put(P, "GAMMA", vehicle.gamma)
    cf = vehicle.crossflow
    if cf is not None:
        P[R.CF_ON] = 1.0
        P[R.CF_L] = cf.length
        P[R.CF_K] = 0.5 * cf.rho * cf.diameter * cf.cd * (cf.length / cf.n_strips)
        P[R.CF_N] = cf.n_strips
        P[R.CF_MODE] = 1.0 if cf.scheme == "fossen" else 0.0
    ROW.put(P, "FADE", vehicle.D_l_fade)
    ld = vehicle.lift_drag
    if ld is not None:
        P[R.LD_ON] = 1.0
        P[R.LD_Q] = 0.5 * ld.rho * ld.area
        P[R.LD_CD0] = ld.cd0
        P[R.LD_CLA] = ld.cl_alpha
        P[R.LD_KI] = 1.0 / (math.pi * ld.oswald * ld.aspect_ratio)
    grid = np.zeros((1, 6))
    cur: Any = None if env is None else env.current
    # the current's form by its declared ``packed_as`` (vfoadr.environment's classes declare it;
    # the core names the form, not the classes, and so needs nothing from the layers above)
    form = getattr(cur, "packed_as", None)
    if form == "constant":
        P[R.CUR_TYPE] = CUR_CONSTANT
        ROW.put(P, "CUR_V", cur.velocity)
    elif form == "grid":
        P[R.CUR_TYPE] = CUR_GRID
        P[R.CUR_DT] = cur.dt
        grid = np.zeros((cur.samples.shape[0], 6))
        grid[:, :3] = cur.samples
    elif cur is not None:
        # a function of time: sample it once at every time the integrator asks for
        P[R.CUR_TYPE] = CUR_STAGES
        P[R.CUR_DT] = 0.5 * h
        n = round(2.0 * t_final / h) + 1
        grid = np.empty((n, 6))
        for j in range(n):
            v, a = cur(j * 0.5 * h)
            grid[j, :3] = v
            grid[j, 3:] = a
        if not np.all(np.isfinite(grid)):
            from ..errors import ParameterError

            raise ParameterError("env.current", "the current function returned a non-finite value")
    P[R.CUR_N] = grid.shape[0]
    waves: Any = None if env is None else getattr(env, "waves", None)
    if waves is not None:
        grid = _with_sea(P, grid, vehicle, waves, h)
    if env is not None and getattr(env.wrench, "packed_as", None) == "constant":
        P[R.WRENCH_ON] = 1.0
        ROW.put(P, "WRENCH", env.wrench.wrench)
    elif env is not None and env.wrench is not None:
        P[R.WRENCH_ON] = 1.0  # the value is sampled per step by the caller
    return P, np.ascontiguousarray(grid)


def _with_sea(P: Array, grid: Array, vehicle: Any, waves: Any, h: float) -> Array:
    # the sea's block after the current's rows; the loads' switches into the row
    from ..errors import ParameterError

    hull = getattr(vehicle, "spheroid", None)
    if hull is None:
        raise ParameterError(
            "disturbances.waves",
            f"vehicle {vehicle.name!r} has no submerged hull (a spheroid) for wave loads",
        )
    c = waves.components
    blk = sea.block(
        c.omega,
        c.k,
        c.amplitude,
        c.heading,
        c.phase,
        (hull.a, hull.b),
        hull.rho,
        waves.g,
        waves.resync,
    )
    rows = -(-blk.size // 6)
    flat = np.zeros((grid.shape[0] + rows) * 6)
    flat[: grid.size] = grid.ravel()
    flat[grid.size : grid.size + blk.size] = blk
    P[R.SEA_ON] = 1.0
    P[R.SEA_OFF] = grid.size
    P[R.SEA_H] = h
    P[R.SEA_REL] = 1.0 if waves.model == "relative" else 0.0
    P[R.SEA_FK] = 1.0 if waves.froude_krylov else 0.0
    P[R.SEA_DIFF] = 1.0 if (waves.model == "loads" and waves.diffraction) else 0.0
    return flat.reshape(-1, 6)
