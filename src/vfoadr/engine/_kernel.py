"""Compiled (numba) pieces of the closed loop: plant right-hand side and the controller step.

Scalar code over preallocated arrays, the same equations and step order as the reference
(:mod:`vfoadr.vehicles.rigid_body`, :mod:`vfoadr.control.controller`). Each stage computes the
sines and cosines of its angles once. ``P`` is one run's parameter row (:mod:`._layout`).
The path evaluation is not here: it is generated per path and the loop that calls it lives in
the generated module (see :mod:`vfoadr.engine._codegen`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import _layout as L

# ---------------------------------------------------------------------------------------------
# plant


@njit(cache=True, error_model="numpy")
def _matvec6(P, off, v, out):  # out = P[off:off+36].reshape(6, 6) @ v
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += P[off + 6 * i + j] * v[j]
        out[i] = acc


@njit(cache=True, error_model="numpy")
def _coriolis_add(P, off, nu, sign, out, a):
    # out += sign * C(ν)ν for the mass matrix at P[off]: [ω × a₁; v × a₁ + ω × a₂], a = M ν
    _matvec6(P, off, nu, a)
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    out[0] += sign * (q * a[2] - r * a[1])
    out[1] += sign * (r * a[0] - p * a[2])
    out[2] += sign * (p * a[1] - q * a[0])
    out[3] += sign * ((v * a[2] - w * a[1]) + (q * a[5] - r * a[4]))
    out[4] += sign * ((w * a[0] - u * a[2]) + (r * a[3] - p * a[5]))
    out[5] += sign * ((u * a[1] - v * a[0]) + (p * a[4] - q * a[3]))


@njit(cache=True, error_model="numpy")
def _damping_add(P, nu_r, sign, out, a):
    # out += sign * D(ν_r)ν_r (linear, quadratic, cross-flow)
    _matvec6(P, L.D_L, nu_r, a)
    for i in range(6):
        out[i] += sign * (a[i] + P[L.D_Q + i] * abs(nu_r[i]) * nu_r[i])
    if P[L.CF_ON] != 0.0:
        length = P[L.CF_L]
        k = P[L.CF_K]
        n = int(P[L.CF_N])
        dx = length / n
        fy_s = 0.0
        fz_s = 0.0
        m_s = 0.0
        n_s = 0.0
        for i in range(n):
            x = -0.5 * length + dx * (i + 0.5)
            vl = nu_r[1] + x * nu_r[5]
            wl = nu_r[2] - x * nu_r[4]
            sp = math.sqrt(vl * vl + wl * wl)
            fy = -k * sp * vl
            fz = -k * sp * wl
            fy_s += fy
            fz_s += fz
            m_s += -(x * fz)
            n_s += x * fy
        # the drag acts on the body; D(ν_r)ν_r is its negative
        out[1] -= sign * fy_s
        out[2] -= sign * fz_s
        out[4] -= sign * m_s
        out[5] -= sign * n_s


@njit(cache=True, error_model="numpy")
def _rotation(cphi, sphi, cth, sth, cpsi, spsi):
    # R(φ, θ, ψ) row-major from shared sines and cosines (Fossen eq. 2.18)
    return (
        cpsi * cth,
        -spsi * cphi + cpsi * sth * sphi,
        spsi * sphi + cpsi * cphi * sth,
        spsi * cth,
        cpsi * cphi + sphi * sth * spsi,
        -cpsi * sphi + sth * spsi * cphi,
        -sth,
        cth * sphi,
        cth * cphi,
    )


@njit(cache=True, error_model="numpy")
def current_at(P, grid, t, vc, vc_dot):
    """Current velocity and acceleration in {G} at time t (0: none, 1: constant, 2: grid)."""
    typ = P[L.CUR_TYPE]
    for i in range(3):
        vc[i] = 0.0
        vc_dot[i] = 0.0
    if typ == 1.0:
        for i in range(3):
            vc[i] = P[L.CUR_V + i]
    elif typ == 2.0:
        dt = P[L.CUR_DT]
        n = grid.shape[0]
        x = max(t, 0.0) / dt
        k = int(x)
        if k >= n - 1:
            for i in range(3):
                vc[i] = grid[n - 1, i]
        else:
            frac = x - k
            for i in range(3):
                v0 = grid[k, i]
                v1 = grid[k + 1, i]
                vc[i] = v0 + frac * (v1 - v0)
                vc_dot[i] = (v1 - v0) / dt


@njit(cache=True, error_model="numpy")
def plant_rhs(t, x, tau, P, grid, out, w):
    """ẋ of the plant state x = [η, ν] with the held input τ (Γ applied here).

    ``w`` is a work array of at least 40 entries.
    """
    phi, th, psi = x[3], x[4], x[5]
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(th), math.sin(th)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    u, v, ww, p, q, r = x[6], x[7], x[8], x[9], x[10], x[11]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation(cphi, sphi, cth, sth, cpsi, spsi)
    out[0] = r00 * u + r01 * v + r02 * ww
    out[1] = r10 * u + r11 * v + r12 * ww
    out[2] = r20 * u + r21 * v + r22 * ww
    out[3] = p + (sphi * q + cphi * r) * sth / cth
    out[4] = cphi * q - sphi * r
    out[5] = (sphi * q + cphi * r) / cth

    nu = w[0:6]
    rhs = w[6:12]
    a = w[12:18]
    nu_r = w[18:24]
    vc = w[24:27]
    vc_dot = w[27:30]
    for i in range(6):
        nu[i] = x[6 + i]
    # g(η) (Fossen eq. 4.6)
    Wt, Bt = P[L.W], P[L.B]
    xg, yg, zg = P[L.R_G], P[L.R_G + 1], P[L.R_G + 2]
    xb, yb, zb = P[L.R_B], P[L.R_B + 1], P[L.R_B + 2]
    g0 = (Wt - Bt) * sth
    g1 = -(Wt - Bt) * cth * sphi
    g2 = -(Wt - Bt) * cth * cphi
    g3 = -(yg * Wt - yb * Bt) * cth * cphi + (zg * Wt - zb * Bt) * cth * sphi
    g4 = (zg * Wt - zb * Bt) * sth + (xg * Wt - xb * Bt) * cth * cphi
    g5 = -(xg * Wt - xb * Bt) * cth * sphi - (yg * Wt - yb * Bt) * sth
    rhs[0] = P[L.GAMMA] * tau[0] - g0
    rhs[1] = P[L.GAMMA + 1] * tau[1] - g1
    rhs[2] = P[L.GAMMA + 2] * tau[2] - g2
    rhs[3] = P[L.GAMMA + 3] * tau[3] - g3
    rhs[4] = P[L.GAMMA + 4] * tau[4] - g4
    rhs[5] = P[L.GAMMA + 5] * tau[5] - g5
    if P[L.CUR_TYPE] != 0.0:
        current_at(P, grid, t, vc, vc_dot)
        # ν_c = [Rᵀ V_c; 0], ν̇_c = [−ω × (Rᵀ V_c) + Rᵀ V̇_c; 0]
        b0 = r00 * vc[0] + r10 * vc[1] + r20 * vc[2]
        b1 = r01 * vc[0] + r11 * vc[1] + r21 * vc[2]
        b2 = r02 * vc[0] + r12 * vc[1] + r22 * vc[2]
        d0 = r00 * vc_dot[0] + r10 * vc_dot[1] + r20 * vc_dot[2]
        d1 = r01 * vc_dot[0] + r11 * vc_dot[1] + r21 * vc_dot[2]
        d2 = r02 * vc_dot[0] + r12 * vc_dot[1] + r22 * vc_dot[2]
        for i in range(6):
            nu_r[i] = nu[i]
        nu_r[0] -= b0
        nu_r[1] -= b1
        nu_r[2] -= b2
        _coriolis_add(P, L.M_RB, nu, -1.0, rhs, a)
        _coriolis_add(P, L.M_A, nu_r, -1.0, rhs, a)
        _damping_add(P, nu_r, -1.0, rhs, a)
        ncd = w[30:36]
        ncd[0] = -(q * b2 - r * b1) + d0
        ncd[1] = -(r * b0 - p * b2) + d1
        ncd[2] = -(p * b1 - q * b0) + d2
        ncd[3] = 0.0
        ncd[4] = 0.0
        ncd[5] = 0.0
        _matvec6(P, L.M_A, ncd, a)
        for i in range(6):
            rhs[i] += a[i]
    else:
        # C(ν)ν of the total mass: M_RB and M_A terms are linear in M, so add them separately
        _coriolis_add(P, L.M_RB, nu, -1.0, rhs, a)
        _coriolis_add(P, L.M_A, nu, -1.0, rhs, a)
        _damping_add(P, nu, -1.0, rhs, a)
    if P[L.WRENCH_ON] != 0.0:
        for i in range(6):
            rhs[i] += P[L.WRENCH + i]
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += P[L.M_INV + 6 * i + j] * rhs[j]
        out[6 + i] = acc


@njit(cache=True, error_model="numpy")
def rk4_step(t, x, tau, h, P, grid, k1, k2, k3, k4, xs, w):
    """x ← x + RK4 step of the plant, in place."""
    plant_rhs(t, x, tau, P, grid, k1, w)
    for i in range(12):
        xs[i] = x[i] + 0.5 * h * k1[i]
    plant_rhs(t + 0.5 * h, xs, tau, P, grid, k2, w)
    for i in range(12):
        xs[i] = x[i] + 0.5 * h * k2[i]
    plant_rhs(t + 0.5 * h, xs, tau, P, grid, k3, w)
    for i in range(12):
        xs[i] = x[i] + h * k3[i]
    plant_rhs(t + h, xs, tau, P, grid, k4, w)
    for i in range(12):
        x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True, error_model="numpy")
def state_status(x):
    """0 ok, 1 pitch singularity, 2 non-finite (as :func:`vfoadr.simulation.check_state`)."""
    for i in range(12):
        if not math.isfinite(x[i]):
            return L.STATUS_NONFINITE
    if abs(math.cos(x[4])) < 1e-6 or not abs(x[4]) < 0.5 * math.pi:
        return L.STATUS_SINGULAR
    return L.STATUS_OK


# ---------------------------------------------------------------------------------------------
# controller


@njit(cache=True, error_model="numpy")
def _pitch_of(z, horizontal, xi_d):
    if horizontal == 0.0:
        return math.copysign(0.5 * math.pi, -z * xi_d)
    return math.atan(-z / horizontal)


@njit(cache=True, error_model="numpy")
def _unwrap_to(angle, reference):
    two_pi = 2.0 * math.pi
    return angle + two_pi * math.floor((reference - angle) / two_pi + 0.5)


@njit(cache=True, error_model="numpy")
def controller_core(P, t, eta, pe, cs, tau_app, nu_c, diag, xd):
    """One VFO-ADR step (SPEC §5) given the path values ``pe`` at the measured position.

    ``cs`` is the controller state (see :func:`init_controller_state`), updated in place;
    ``tau_app`` and ``nu_c`` receive the outputs; ``diag`` receives the logged diagnostics
    at [0:2] e_p, [2:5] e_o, [5:7] e_aux, [7:13] ε̂, [13:19] d̂, [19:21] δ, [21:27] τ,
    [27] frozen, [28] scale. ``xd`` (18) is work space for x̂̇. ``eta[5]`` is unwrapped in place
    against the previous measurement.
    """
    # cs layout: x_hat 0:18 (row i: 3i..3i+2), eta_c 18:24, psi_meas 24, theta_a 25, psi_a 26,
    # theta_a_dot 27, psi_a_dot 28, nu_bar_prev 29:32, nu_bar_dot_f 32:35, started 35
    started = cs[35] != 0.0
    if started:
        eta[5] = _unwrap_to(eta[5], cs[24])
    phi, th, psi = eta[3], eta[4], eta[5]
    h = P[L.H]
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(th), math.sin(th)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    tth = math.tan(th)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation(cphi, sphi, cth, sth, cpsi, spsi)

    eps = diag[7:13]
    dh = diag[13:19]
    for i in range(6):
        eps[i] = cs[3 * i + 1]
        dh[i] = cs[3 * i + 2]

    # ADR: τ = B̂⁻¹ (J⁻¹ d̂ + K J⁻¹ ε̂), J⁻¹ = blkdiag(Rᵀ, T⁻¹)
    tau = diag[21:27]
    for blk in range(2):
        src = dh if blk == 0 else eps
        # Rᵀ
        a0 = r00 * src[0] + r10 * src[1] + r20 * src[2]
        a1 = r01 * src[0] + r11 * src[1] + r21 * src[2]
        a2 = r02 * src[0] + r12 * src[1] + r22 * src[2]
        # T⁻¹
        a3 = src[3] - sth * src[5]
        a4 = cphi * src[4] + cth * sphi * src[5]
        a5 = -sphi * src[4] + cth * cphi * src[5]
        if blk == 0:
            tau[0], tau[1], tau[2], tau[3], tau[4], tau[5] = a0, a1, a2, a3, a4, a5
        else:
            tau[0] += P[L.K] * a0
            tau[1] += P[L.K + 1] * a1
            tau[2] += P[L.K + 2] * a2
            tau[3] += P[L.K + 3] * a3
            tau[4] += P[L.K + 4] * a4
            tau[5] += P[L.K + 5] * a5
    on = t >= P[L.T_OFF]
    for i in range(6):
        tau[i] = tau[i] / P[L.B_HAT + i]
        tau_app[i] = P[L.GAMMA + i] * tau[i] if on else 0.0

    # ESO right-hand side (before the update); u_in = J B̂ τ_app
    b0 = P[L.B_HAT] * tau_app[0]
    b1 = P[L.B_HAT + 1] * tau_app[1]
    b2 = P[L.B_HAT + 2] * tau_app[2]
    b3 = P[L.B_HAT + 3] * tau_app[3]
    b4 = P[L.B_HAT + 4] * tau_app[4]
    b5 = P[L.B_HAT + 5] * tau_app[5]
    uin0 = r00 * b0 + r01 * b1 + r02 * b2
    uin1 = r10 * b0 + r11 * b1 + r12 * b2
    uin2 = r20 * b0 + r21 * b1 + r22 * b2
    uin3 = b3 + (sphi * b4 + cphi * b5) * tth
    uin4 = cphi * b4 - sphi * b5
    uin5 = (sphi * b4 + cphi * b5) / cth
    for i in range(6):
        if i == 0:
            ui = uin0
        elif i == 1:
            ui = uin1
        elif i == 2:
            ui = uin2
        elif i == 3:
            ui = uin3
        elif i == 4:
            ui = uin4
        else:
            ui = uin5
        e = (cs[18 + i] - eta[i]) - cs[3 * i]
        xd[3 * i] = cs[3 * i + 1] + P[L.L1 + i] * e
        xd[3 * i + 1] = cs[3 * i + 2] - ui + P[L.L2 + i] * e
        xd[3 * i + 2] = P[L.L3 + i] * e

    # δ schedule
    if t <= P[L.T_SWITCH]:
        ramp = 0.0
    else:
        xr = (t - P[L.T_SWITCH]) / P[L.T_DELTA]
        ramp = 1.0 - (1.0 + xr) * math.exp(-xr)
    dp = P[L.DELTA_P] * ramp
    do = P[L.DELTA_O] * ramp

    # path frame (12)-(13)
    s1, s2 = pe[0], pe[1]
    g10, g11, g12 = pe[2], pe[3], pe[4]
    g20, g21, g22 = pe[5], pe[6], pe[7]
    n1 = math.sqrt(g10 * g10 + g11 * g11 + g12 * g12)
    n2 = math.sqrt(g20 * g20 + g21 * g21 + g22 * g22)
    t10, t11, t12 = -g10 / n1, -g11 / n1, -g12 / n1
    t20, t21, t22 = -g20 / n2, -g21 / n2, -g22 / n2
    w0 = g11 * g22 - g12 * g21
    w1 = g12 * g20 - g10 * g22
    w2 = g10 * g21 - g11 * g20
    sig = P[L.SIGMA]
    wn = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    tg0, tg1, tg2 = sig * w0 / wn, sig * w1 / wn, sig * w2 / wn

    u_d = P[L.U_D]
    k_p = P[L.K_P]
    hp0 = u_d * tg0 + k_p * (s1 * t10 + s2 * t20)
    hp1 = u_d * tg1 + k_p * (s1 * t11 + s2 * t21)
    hp2 = u_d * tg2 + k_p * (s1 * t12 + s2 * t22)
    hs0 = hp0 + dp * eps[0]
    hs1 = hp1 + dp * eps[1]
    hs2 = hp2 + dp * eps[2]
    gam0, gam1, gam2 = r00, r10, r20
    u_c = hs0 * gam0 + hs1 * gam1 + hs2 * gam2
    v0 = u_c * gam0 - eps[0]
    v1 = u_c * gam1 - eps[1]
    v2 = u_c * gam2 - eps[2]

    # Appendix A: ḣ_p along v̂
    sd1 = g10 * v0 + g11 * v1 + g12 * v2
    sd2 = g20 * v0 + g21 * v1 + g22 * v2
    # d∇s_j = H_j v̂ (H row-major at pe[8:17], pe[17:26])
    dg10 = pe[8] * v0 + pe[9] * v1 + pe[10] * v2
    dg11 = pe[11] * v0 + pe[12] * v1 + pe[13] * v2
    dg12 = pe[14] * v0 + pe[15] * v1 + pe[16] * v2
    dg20 = pe[17] * v0 + pe[18] * v1 + pe[19] * v2
    dg21 = pe[20] * v0 + pe[21] * v1 + pe[22] * v2
    dg22 = pe[23] * v0 + pe[24] * v1 + pe[25] * v2
    dn1 = (dg10 * g10 + dg11 * g11 + dg12 * g12) / n1
    dn2 = (dg20 * g20 + dg21 * g21 + dg22 * g22) / n2
    td10 = -(dg10 * n1 - g10 * dn1) / (n1 * n1)
    td11 = -(dg11 * n1 - g11 * dn1) / (n1 * n1)
    td12 = -(dg12 * n1 - g12 * dn1) / (n1 * n1)
    td20 = -(dg20 * n2 - g20 * dn2) / (n2 * n2)
    td21 = -(dg21 * n2 - g21 * dn2) / (n2 * n2)
    td22 = -(dg22 * n2 - g22 * dn2) / (n2 * n2)
    wd0 = (dg11 * g22 - dg12 * g21) + (g11 * dg22 - g12 * dg21)
    wd1 = (dg12 * g20 - dg10 * g22) + (g12 * dg20 - g10 * dg22)
    wd2 = (dg10 * g21 - dg11 * g20) + (g10 * dg21 - g11 * dg20)
    ww = w0 * w0 + w1 * w1 + w2 * w2
    wwd = w0 * wd0 + w1 * wd1 + w2 * wd2
    den = ww**1.5
    tgd0 = sig * (wd0 * ww - w0 * wwd) / den
    tgd1 = sig * (wd1 * ww - w1 * wwd) / den
    tgd2 = sig * (wd2 * ww - w2 * wwd) / den
    hd0 = u_d * tgd0 + k_p * (sd1 * t10 + s1 * td10 + sd2 * t20 + s2 * td20) + dp * xd[1]
    hd1 = u_d * tgd1 + k_p * (sd1 * t11 + s1 * td11 + sd2 * t21 + s2 * td21) + dp * xd[4]
    hd2 = u_d * tgd2 + k_p * (sd1 * t12 + s1 * td12 + sd2 * t22 + s2 * td22) + dp * xd[7]

    # auxiliary orientation (49)-(54) with Remark 8
    xi = P[L.XI_D]
    frozen = started and hs0 * hs0 + hs1 * hs1 < P[L.EPS_FREEZE]
    if frozen:
        theta_a, psi_a, theta_a_dot, psi_a_dot = cs[25], cs[26], cs[27], cs[28]
    else:
        psi_a = math.atan2(xi * hs1, xi * hs0)
        if started:
            psi_a = _unwrap_to(psi_a, cs[26])
        ca, sa = math.cos(psi_a), math.sin(psi_a)
        D = hs0 * ca + hs1 * sa
        theta_a = _pitch_of(hs2, D, xi)
        psi_a_dot = (hd1 * hs0 - hd0 * hs1) / (hs0 * hs0 + hs1 * hs1)
        beta2 = hd2 * D - hs2 * (hd0 * ca + hd1 * sa - hs0 * psi_a_dot * sa + hs1 * psi_a_dot * ca)
        beta3 = hs2 * hs2 + D * D
        theta_a_dot = -beta2 / beta3
    e_theta_a = theta_a - th
    e_psi_a = psi_a - psi
    q_c = theta_a_dot + P[L.K_THETA] * e_theta_a + do * eps[4]
    r_c = (psi_a_dot + P[L.K_PSI] * e_psi_a + do * eps[5]) * cth

    # command scaling (§5.1)
    scale = 1.0
    if P[L.SC_ON] != 0.0:
        if started:
            c = h / P[L.T_F]
            f0 = cs[32] + c * ((u_c - cs[29]) / h - cs[32])
            f1 = cs[33] + c * ((q_c - cs[30]) / h - cs[33])
            f2 = cs[34] + c * ((r_c - cs[31]) / h - cs[34])
        else:
            f0 = 0.0
            f1 = 0.0
            f2 = 0.0
        scale = max(scale, abs(u_c) / P[L.NU_MAX])
        if P[L.SC_ACC] != 0.0:
            scale = max(scale, math.sqrt(abs(f0) / P[L.A_MAX]))
        scale = max(scale, abs(q_c) / P[L.NU_MAX + 1])
        if P[L.SC_ACC] != 0.0:
            scale = max(scale, math.sqrt(abs(f1) / P[L.A_MAX + 1]))
        scale = max(scale, abs(r_c) / P[L.NU_MAX + 2])
        if P[L.SC_ACC] != 0.0:
            scale = max(scale, math.sqrt(abs(f2) / P[L.A_MAX + 2]))
        cs[32], cs[33], cs[34] = f0, f1, f2
    cs[29], cs[30], cs[31] = u_c, q_c, r_c
    u_s, q_s, r_s = u_c / scale, q_c / scale, r_c / scale
    p_c = -P[L.K_PHI] * phi - sphi * tth * q_s - cphi * tth * r_s
    nu_c[0] = u_s
    nu_c[1] = 0.0
    nu_c[2] = 0.0
    nu_c[3] = p_c
    nu_c[4] = q_s
    nu_c[5] = r_s

    # updates: η_c ← η_c + h J ν_c; x̂ ← x̂ + h x̂̇
    cs[18] += h * (r00 * u_s)
    cs[19] += h * (r10 * u_s)
    cs[20] += h * (r20 * u_s)
    cs[21] += h * (p_c + (sphi * q_s + cphi * r_s) * tth)
    cs[22] += h * (cphi * q_s - sphi * r_s)
    cs[23] += h * ((sphi * q_s + cphi * r_s) / cth)
    for i in range(18):
        cs[i] += h * xd[i]
    cs[24] = psi
    cs[25], cs[26], cs[27], cs[28] = theta_a, psi_a, theta_a_dot, psi_a_dot
    cs[35] = 1.0

    # diagnostics: e_p, e_o, e_aux, (eps, d_hat already), delta, flags
    diag[0] = s1
    diag[1] = s2
    psi_d = math.atan2(xi * tg1, xi * tg0)
    beta1 = tg0 * math.cos(psi_d) + tg1 * math.sin(psi_d)
    theta_d = _pitch_of(tg2, beta1, xi)
    diag[2] = -phi
    diag[3] = theta_d - th
    ang = psi_d - psi
    diag[4] = (ang + math.pi) % (2.0 * math.pi) - math.pi
    diag[5] = e_theta_a
    diag[6] = e_psi_a
    diag[19] = dp
    diag[20] = do
    diag[27] = 1.0 if frozen else 0.0
    diag[28] = scale


@njit(cache=True, error_model="numpy")
def init_controller_state(eta_m, cs):
    """η_c(0) = η(0), x̂ᵢ(0) = [−ηᵢ(0), 0, 0] from the measured η(0), nothing started."""
    for i in range(36):
        cs[i] = 0.0
    for i in range(6):
        cs[3 * i] = -eta_m[i]
        cs[18 + i] = eta_m[i]


_SM_ADD = np.uint64(0x9E3779B97F4A7C15)
_SM_M1 = np.uint64(0xBF58476D1CE4E5B9)
_SM_M2 = np.uint64(0x94D049BB133111EB)


@njit(cache=True, error_model="numpy")
def _splitmix64(x):
    z = x + _SM_ADD
    z = (z ^ (z >> np.uint64(30))) * _SM_M1
    z = (z ^ (z >> np.uint64(27))) * _SM_M2
    return z ^ (z >> np.uint64(31))


@njit(cache=True, error_model="numpy")
def normal_at(seed, k, i):
    """Counter-based standard normal, bit-identical to :func:`vfoadr.measurement.normal_at`."""
    s = np.uint64(seed) * _SM_ADD + np.uint64(k) * _SM_M1 + np.uint64(i) * _SM_M2
    a = _splitmix64(s)
    b = _splitmix64(a)
    u1 = (float(a >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)
    u2 = float(b >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit(cache=True, error_model="numpy")
def measure(P, k, x, eta):
    """η measured at sample k from the plant state x (noise, bias, wrapped yaw)."""
    for i in range(6):
        eta[i] = x[i]
    if P[L.NOISE_ON] != 0.0:
        seed = int(P[L.NOISE_SEED])
        for i in range(6):
            eta[i] += P[L.NOISE_BIAS + i]
            sd = P[L.NOISE_STD + i]
            if sd > 0.0:
                eta[i] += sd * normal_at(seed, k, i)
        if P[L.WRAP_YAW] != 0.0:
            eta[5] = (eta[5] + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, error_model="numpy")
def metrics_add(P, t, diag, nu_c, tau_app, m):
    """Accumulate the Table-2 metrics of one sample into m (layout: _layout.N_METRICS)."""
    ep2 = diag[0] * diag[0] + diag[1] * diag[1]
    eo2 = diag[2] * diag[2] + diag[3] * diag[3] + diag[4] * diag[4]
    for wi in range(2):
        t1 = P[L.WIN + 2 * wi]
        t2 = P[L.WIN + 2 * wi + 1]
        if t1 < t <= t2:
            o = 7 * wi
            m[o] += math.sqrt(ep2)
            m[o + 1] += math.sqrt(eo2)
            m[o + 2] += abs(diag[2])
            m[o + 3] += abs(diag[5])
            m[o + 4] += abs(diag[6])
            nn = 0.0
            tt = 0.0
            for i in range(6):
                nn += nu_c[i] * nu_c[i]
                tt += tau_app[i] * tau_app[i]
            m[o + 5] += math.sqrt(nn)
            m[o + 6] += math.sqrt(tt)
            m[14 + wi] += 1.0
    if P[L.SUP] <= t <= P[L.SUP + 1]:
        m[16] = max(m[16], math.sqrt(ep2 + eo2))
        m[17] = max(m[17], math.sqrt(ep2))
    if diag[27] != 0.0:
        m[18] += 1.0
        if t > P[L.T_OFF]:
            m[19] += 1.0
