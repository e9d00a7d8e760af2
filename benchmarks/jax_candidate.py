"""The compiler candidate not chosen: the paper-scenario closed loop in JAX, measured against numba.

This is a benchmark, not part of the package. It ports the compiled kernel (controller of
SPEC §5 with scaling, RK4 step of the airship, Table-2 metric sums) to JAX in float64
(``jit`` + ``lax.scan`` over the steps, ``vmap`` over a batch), checks that it computes the same
metrics as the numba kernel, and prints compile time, µs per step for one run and µs per
vehicle-step for a batch. Needs ``pip install jax`` (not a vfoadr dependency).

Usage: ``python benchmarks/jax_candidate.py [B]`` (default B = 64).
"""

from __future__ import annotations

import sys
import time

import numpy as np

try:
    import jax
except ImportError:  # pragma: no cover - optional
    sys.exit("this benchmark needs JAX: pip install jax")

jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp  # noqa: E402
from jax import lax  # noqa: E402

from vfoadr.engine import Case, prepare, run_batch  # noqa: E402
from vfoadr.engine import _layout as L  # noqa: E402
from vfoadr.engine._pack import pack_run  # noqa: E402
from vfoadr.scenarios import load_scenario  # noqa: E402


def make_step(P):
    """The closed-loop step for one parameter row P (a jnp array), as a lax.scan body."""
    Minv = P[L.M_INV : L.M_INV + 36].reshape(6, 6)
    Mrb = P[L.M_RB : L.M_RB + 36].reshape(6, 6)
    Ma = P[L.M_A : L.M_A + 36].reshape(6, 6)
    Dl = P[L.D_L : L.D_L + 36].reshape(6, 6)
    gamma = P[L.GAMMA : L.GAMMA + 6]
    h = P[L.H]
    K, Bh = P[L.K : L.K + 6], P[L.B_HAT : L.B_HAT + 6]
    l1, l2, l3 = P[L.L1 : L.L1 + 6], P[L.L2 : L.L2 + 6], P[L.L3 : L.L3 + 6]
    W, Bu = P[L.W], P[L.B]
    rg, rb = P[L.R_G : L.R_G + 3], P[L.R_B : L.R_B + 3]
    numax, amax = P[L.NU_MAX : L.NU_MAX + 3], P[L.A_MAX : L.A_MAX + 3]

    def rot(phi, th, psi):
        cf, sf, ct, st, cp, sp = (
            jnp.cos(phi),
            jnp.sin(phi),
            jnp.cos(th),
            jnp.sin(th),
            jnp.cos(psi),
            jnp.sin(psi),
        )
        R = jnp.array(
            [
                [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                [-st, ct * sf, ct * cf],
            ]
        )
        return R, cf, sf, ct, st

    def cor(M, nu):
        a = M @ nu
        v, w = nu[:3], nu[3:]
        return jnp.concatenate([jnp.cross(w, a[:3]), jnp.cross(v, a[:3]) + jnp.cross(w, a[3:])])

    def rhs(x, tau):
        eta, nu = x[:6], x[6:]
        R, cf, sf, ct, st = rot(eta[3], eta[4], eta[5])
        p, q, r = nu[3], nu[4], nu[5]
        deta = jnp.concatenate(
            [
                R @ nu[:3],
                jnp.array(
                    [p + (sf * q + cf * r) * st / ct, cf * q - sf * r, (sf * q + cf * r) / ct]
                ),
            ]
        )
        g = jnp.array(
            [
                (W - Bu) * st,
                -(W - Bu) * ct * sf,
                -(W - Bu) * ct * cf,
                -(rg[1] * W - rb[1] * Bu) * ct * cf + (rg[2] * W - rb[2] * Bu) * ct * sf,
                (rg[2] * W - rb[2] * Bu) * st + (rg[0] * W - rb[0] * Bu) * ct * cf,
                -(rg[0] * W - rb[0] * Bu) * ct * sf - (rg[1] * W - rb[1] * Bu) * st,
            ]
        )
        f = gamma * tau - g - cor(Mrb, nu) - cor(Ma, nu) - Dl @ nu
        return jnp.concatenate([deta, Minv @ f])

    def path_eval(p):
        s, c = jnp.sin(4.0 * p[2]), jnp.cos(4.0 * p[2])
        sv = jnp.array([-p[0] + s, -p[1] + c])
        G = jnp.array([[-1.0, 0.0, 4.0 * c], [0.0, -1.0, -4.0 * s]])
        H = jnp.zeros((2, 3, 3)).at[0, 2, 2].set(-16.0 * s).at[1, 2, 2].set(-16.0 * c)
        return sv, G, H

    def step(carry, k):
        x, xh, eta_c, aux, nub_prev, dotf, m = carry
        t = k * h
        eta = x[:6]
        phi, th, psi = eta[3], eta[4], eta[5]
        R, cf, sf, ct, st = rot(phi, th, psi)
        tt = st / ct
        Tinv = jnp.array([[1.0, 0.0, -st], [0.0, cf, ct * sf], [0.0, -sf, ct * cf]])
        Tm = jnp.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])

        def jinv(v):
            return jnp.concatenate([R.T @ v[:3], Tinv @ v[3:]])

        def jm(v):
            return jnp.concatenate([R @ v[:3], Tm @ v[3:]])

        eps, dh = xh[:, 1], xh[:, 2]
        tau = (jinv(dh) + K * jinv(eps)) / Bh
        tau_app = jnp.where(t >= P[L.T_OFF], gamma * tau, 0.0)
        e = (eta_c - eta) - xh[:, 0]
        xd = jnp.stack([xh[:, 1] + l1 * e, xh[:, 2] - jm(Bh * tau_app) + l2 * e, l3 * e], 1)
        xr = (t - P[L.T_SWITCH]) / P[L.T_DELTA]
        ramp = jnp.where(t <= P[L.T_SWITCH], 0.0, 1.0 - (1.0 + xr) * jnp.exp(-xr))
        dp, do = P[L.DELTA_P] * ramp, P[L.DELTA_O] * ramp
        s, G, H = path_eval(eta[:3])
        n = jnp.sqrt(jnp.sum(G * G, 1))
        thj = -G / n[:, None]
        w = jnp.cross(G[0], G[1])
        tg = w / jnp.linalg.norm(w)
        hs = P[L.U_D] * tg + P[L.K_P] * (s @ thj) + dp * eps[:3]
        gam = R[:, 0]
        u_c = hs @ gam
        v = u_c * gam - eps[:3]
        sd = G @ v
        dG = jnp.einsum("jab,b->ja", H, v)
        dn = jnp.sum(dG * G, 1) / n
        thd = -(dG * n[:, None] - G * dn[:, None]) / (n * n)[:, None]
        wd = jnp.cross(dG[0], G[1]) + jnp.cross(G[0], dG[1])
        ww = w @ w
        tgd = (wd * ww - w * (w @ wd)) / ww**1.5
        hd = P[L.U_D] * tgd + P[L.K_P] * (sd @ thj + s @ thd) + dp * xd[:3, 1]
        psi_a = jnp.arctan2(hs[1], hs[0])
        psi_a = jnp.where(
            k > 0, psi_a + 2 * jnp.pi * jnp.floor((aux[1] - psi_a) / (2 * jnp.pi) + 0.5), psi_a
        )
        ca, sa = jnp.cos(psi_a), jnp.sin(psi_a)
        D = hs[0] * ca + hs[1] * sa
        theta_a = jnp.arctan(-hs[2] / D)
        psd = (hd[1] * hs[0] - hd[0] * hs[1]) / (hs[0] ** 2 + hs[1] ** 2)
        b2 = hd[2] * D - hs[2] * (hd[0] * ca + hd[1] * sa - hs[0] * psd * sa + hs[1] * psd * ca)
        thd_a = -b2 / (hs[2] ** 2 + D * D)
        frozen = (k > 0) & (hs[0] ** 2 + hs[1] ** 2 < P[L.EPS_FREEZE])
        theta_a, psi_a, thd_a, psd = (
            jnp.where(frozen, aux[i], val) for i, val in enumerate((theta_a, psi_a, thd_a, psd))
        )
        q_c = thd_a + P[L.K_THETA] * (theta_a - th) + do * eps[4]
        r_c = (psd + P[L.K_PSI] * (psi_a - psi) + do * eps[5]) * ct
        nub = jnp.array([u_c, q_c, r_c])
        dotf = jnp.where(k > 0, dotf + (h / P[L.T_F]) * ((nub - nub_prev) / h - dotf), 0.0)
        sc = jnp.maximum(
            1.0, jnp.maximum(jnp.max(jnp.abs(nub) / numax), jnp.max(jnp.sqrt(jnp.abs(dotf) / amax)))
        )
        sc = jnp.where(P[L.SC_ON] != 0, sc, 1.0)
        us, qs, rs = nub / sc
        p_c = -P[L.K_PHI] * phi - sf * tt * qs - cf * tt * rs
        nu_c = jnp.array([us, 0.0, 0.0, p_c, qs, rs])
        eta_c = eta_c + h * jm(nu_c)
        xh = xh + h * xd
        # metrics (window sums and counts only)
        in1 = (t > P[L.WIN]) & (t <= P[L.WIN + 1])
        in2 = (t > P[L.WIN + 2]) & (t <= P[L.WIN + 3])
        ep = jnp.linalg.norm(s)
        tn = jnp.linalg.norm(tau_app)
        m = m + jnp.array([in1 * ep, in2 * ep, in1 * tn, in2 * tn, in1 * 1.0, in2 * 1.0])
        # RK4
        k1 = rhs(x, tau_app)
        k2 = rhs(x + 0.5 * h * k1, tau_app)
        k3 = rhs(x + 0.5 * h * k2, tau_app)
        k4 = rhs(x + h * k3, tau_app)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return (x, xh, eta_c, jnp.array([theta_a, psi_a, thd_a, psd]), nub, dotf, m), None

    return step


def run_one(P, n):
    step = make_step(P)
    x0 = jnp.concatenate([P[L.ETA0 : L.ETA0 + 6], P[L.NU0 : L.NU0 + 6]])
    xh0 = jnp.zeros((6, 3)).at[:, 0].set(-P[L.ETA0 : L.ETA0 + 6])
    carry = (
        x0,
        xh0,
        P[L.ETA0 : L.ETA0 + 6],
        jnp.zeros(4),
        jnp.zeros(3),
        jnp.zeros(3),
        jnp.zeros(6),
    )
    carry, _ = lax.scan(step, carry, jnp.arange(n + 1))
    m = carry[-1]
    return jnp.array([m[0] / m[4], m[1] / m[5], m[2] / m[4], m[3] / m[5]])


def main() -> None:
    B = int(sys.argv[1]) if len(sys.argv) > 1 else 64
    b = load_scenario("paper-helix").build()
    n = round(b.t_final / b.params.h)
    P, _ = pack_run(b.vehicle, b.path, b.params, b.eta0, b.nu0, b.t_final, None, b.windows)
    Pj = jnp.asarray(P)
    single = jax.jit(run_one, static_argnums=1)
    t0 = time.perf_counter()
    single.lower(Pj, n).compile()
    t_compile = time.perf_counter() - t0
    single(Pj, n).block_until_ready()
    t0 = time.perf_counter()
    m = np.asarray(single(Pj, n).block_until_ready())
    t_one = time.perf_counter() - t0

    prepare(b.path)
    ref = run_batch([Case(b.vehicle, b.path, b.params, b.eta0, b.nu0, b.t_final)])
    w = ref.metrics[0]["window_means"]
    numba_m = np.array(
        [w["(40, 50]"]["e_p"], w["(90, 100]"]["e_p"], w["(40, 50]"]["tau"], w["(90, 100]"]["tau"]]
    )
    print(f"JAX {jax.__version__} on {jax.devices()[0].platform}, float64")
    print(f"  metrics JAX   ‖e_p‖, ‖Γτ‖ windows: {np.array2string(m, precision=6)}")
    print(f"  metrics numba ‖e_p‖, ‖Γτ‖ windows: {np.array2string(numba_m, precision=6)}")
    print(f"  max relative difference: {np.max(np.abs(m / numba_m - 1)):.2e}")
    print(f"  compile: {t_compile:.2f} s; one run: {t_one:.3f} s = {t_one / n * 1e6:.2f} µs/step")

    rng = np.random.default_rng(0)
    PB = np.repeat(P[None], B, 0)
    PB[:, L.ETA0 : L.ETA0 + 6] += rng.normal(scale=1e-3, size=(B, 6))
    batched = jax.jit(jax.vmap(run_one, in_axes=(0, None)), static_argnums=1)
    PBj = jnp.asarray(PB)
    batched(PBj, n).block_until_ready()
    t0 = time.perf_counter()
    batched(PBj, n).block_until_ready()
    t_b = time.perf_counter() - t0
    cases = [
        Case(b.vehicle, b.path, b.params, PB[i, L.ETA0 : L.ETA0 + 6], b.nu0, b.t_final)
        for i in range(B)
    ]
    nb = run_batch(cases)
    print(
        f"  batch B = {B}: JAX vmap {t_b / (B * n) * 1e6:.3f} µs/vehicle-step; "
        f"numba prange {nb.run_seconds / (B * n) * 1e6:.3f} µs/vehicle-step"
    )


if __name__ == "__main__":
    main()
