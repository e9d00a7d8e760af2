"""Sea states (SPEC §22) against an independent transcription of MSS's MATLAB, point by point.

The oracle below follows ``waveSpectrum.m`` and ``torsetSpectrum.m`` (cybergalactic/MSS at
736a3d1) line by line, with scalar arithmetic and MATLAB's own index split (``find(fn < 1, 1,
'last')``) on a sorted grid; the module under test is vectorised numpy written apart from it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vfoadr import waves
from vfoadr.errors import ParameterError
from vfoadr.waves import (
    G,
    SeaState,
    elevation,
    kinematics,
    realise,
    spectral_moment,
    spectrum,
)


def _mss_torset(hs, wo, W):
    Tp = 2 * math.pi / wo
    af, ae, au, a10, a1 = 6.6, 2.0, 25, 0.7, 0.5
    kg, kg0, kg1, r = 35.0, 3.5, 1.0, 0.857
    k0, k00, m0, b1 = 0.5, 3.2, 4.0, 2.0
    a20, a2, a3, s0, s1, b2, b3 = 0.6, 0.3, 6.0, 0.08, 3.0, 0.7, 3.0
    sigma_a2, sigma_b2 = 2 * 0.07**2, 2 * 0.09**2
    tf = af * hs ** (1.0 / 3)

    def gfun(n, m):
        g_arg = (n - 1) / m
        if g_arg < 0:
            return 1.0 / ((1.0 / m) * math.gamma(g_arg) * ((n / m) ** (-g_arg)))
        return 1.0 / ((1.0 / m) * math.gamma(g_arg) / ((n / m) ** (g_arg)))

    def ffun(n, m):
        a1m = 4.1
        b1m = 2.0 * (m**0.28) - 5.3
        c1m = -1.45 * (m**0.1) + 0.96
        a2m = 2.2 / (m**3.3) + 0.57
        b2m = -0.58 * m**0.37 + 0.53
        c2m = -1.04 / (m**1.9) + 0.94
        f1 = a1m / (n - b1m) ** (-c1m) if c1m < 0 else a1m * (n - b1m) ** c1m
        f2 = a2m / n ** (-b2m) + c2m if b2m < 0 else a2m * n ** (b2m) + c2m
        return f1, f2

    if Tp < tf:
        tl = ae * (hs**0.5)
        eps1 = (tf - Tp) / (tf - tl)
        rpw = (1 - a10) * math.exp(-((eps1 / a1) ** 2)) + a10
        hsw = rpw * hs
        hss = math.sqrt(1.0 - rpw**2) * hs
        tpw, tps = Tp, tf + b1
        sp = (2 * math.pi / 9.81) * hsw / (Tp**2)
        gammaw = kg * (1 + kg0 * math.exp(-hs / kg1)) * (sp**r)
        gammas = 1.0
        nw = k0 * math.sqrt(hs) + k00
        mw = m0
        ns, ms = nw, mw
        ms = max(ms, 1)
        g0s, g0w = gfun(ns, ms), gfun(nw, mw)
        f1w, f2w = ffun(nw, mw)
        f1s, f2s = ffun(ns, ms)
    else:
        epsu = (Tp - tf) / (au - tf)
        rps = (1.0 - a20) * math.exp(-((epsu / a2) ** 2)) + a20
        hss = rps * hs
        hsw = math.sqrt(1.0 - rps**2) * hs
        tps = Tp
        ns = k0 * math.sqrt(hs) + k00
        ms = m0
        nw = ns
        mw = m0 * (1 - b2 * math.exp(-hs / b3))
        s4 = s0 * (1 - math.exp(-hs / s1))
        g0s, g0w = gfun(ns, ms), gfun(nw, mw)
        tpw = ((g0w * hsw**2) / (16 * s4 * (0.4**nw))) ** (1.0 / (nw - 1.0))
        sf = (2 * math.pi / 9.81) * hs / (tf**2)
        gammaw = 1.0
        gamma_f = kg * (1 + kg0 * math.exp(-hs / kg1)) * sf**r
        gammas = gamma_f * (1.0 + a3 * epsu)
        f1w, f2w = ffun(nw, mw)
        f1s, f2s = ffun(ns, ms)
    agammaw = (1 + f1w * math.log(gammaw) ** (f2w)) / gammaw
    agammas = (1 + f1s * math.log(gammas) ** (f2s)) / gammas
    fdenorm_s = (tps * (hss**2)) / 16
    fdenorm_w = (tpw * (hsw**2)) / 16
    f = [w / (2 * math.pi) for w in W]
    fnw = [x * tpw for x in f]
    fns = [x * tps for x in f]
    inw = max(i for i, x in enumerate(fnw) if x < 1)
    ins = max(i for i, x in enumerate(fns) if x < 1)
    out = []
    for i in range(len(W)):
        t1 = math.exp(-(((fnw[i] - 1) ** 2) / (sigma_a2 if i <= inw else sigma_b2)))
        t2 = math.exp(-(((fns[i] - 1) ** 2) / (sigma_a2 if i <= ins else sigma_b2)))
        sw = (
            g0w
            * agammaw
            * fnw[i] ** (-nw)
            * math.exp(-(nw / mw) * fnw[i] ** (-mw))
            * gammaw**t1
            * fdenorm_w
            / (2 * math.pi)
        )
        ss = (
            g0s
            * agammas
            * fns[i] ** (-ns)
            * math.exp(-(ns / ms) * fns[i] ** (-ms))
            * gammas**t2
            * fdenorm_s
            / (2 * math.pi)
        )
        out.append(sw + ss)
    return out


def _mss(kind, p, W):
    g = 9.81
    out = []
    for w in W:
        if kind in ("bretschneider", "pierson-moskowitz", "ittc-t0", "ittc-t1", "ittc-tz"):
            A, B = {
                "bretschneider": lambda: (p[0], p[1]),
                "pierson-moskowitz": lambda: (8.1e-3 * g**2, 0.74 * (g / p[0]) ** 4),
                "ittc-t0": lambda: (487 * p[0] ** 2 / p[1] ** 4, 1949 / p[1] ** 4),
                "ittc-t1": lambda: (173 * p[0] ** 2 / p[1] ** 4, 691 / p[1] ** 4),
                "ittc-tz": lambda: (123 * p[0] ** 2 / p[1] ** 4, 495 / p[1] ** 4),
            }[kind]()
            out.append(A * w ** (-5) * math.exp(-B / w**4))
            continue
        if kind == "jonswap-fetch":
            V10, fetch = p
            xt = g * fetch / V10**2
            w0 = 2 * math.pi * 3.5 * (g / V10) * xt**-0.33
            alpha, gamma, conv = 0.076 * xt ** (-0.22), 3.3, 1.0
        else:
            Hs, w0, gamma = p
            alpha = (5 / 16) * Hs**2 * w0**4 / g**2
            if gamma < 1 or gamma > 7:
                k = 2 * math.pi / (w0 * math.sqrt(Hs))
                gamma = 5 if k <= 3.6 else (math.exp(5.75 - 1.15 * k) if k <= 5 else 1)
            conv = 1 - 0.287 * math.log(gamma)
        sigma = 0.07 if w < w0 else 0.09
        s1 = alpha * g**2 * w**-5 * math.exp(-(5 / 4) * (w0 / w) ** 4)
        s2 = gamma ** math.exp(-((w - w0) ** 2) / (2 * (sigma * w0) ** 2))
        out.append(conv * s1 * s2)
    return out


CASES = [
    ("bretschneider", (0.78, 3.1)),
    ("pierson-moskowitz", (12.0,)),
    ("ittc-t0", (3.0, 9.0)),
    ("ittc-t1", (2.0, 7.0)),
    ("ittc-tz", (1.0, 5.0)),
    ("jonswap-fetch", (10.0, 100_000.0)),
    ("jonswap", (1.0, 2 * math.pi / 7, 3.3)),
    ("jonswap", (3.0, 0.8, 0.0)),  # γ from DNV's formula (k ≤ 5)
    ("jonswap", (0.5, 1.6, 0.0)),
    ("torsethaugen", (1.0, 2 * math.pi / 7)),  # swell dominated
    ("torsethaugen", (4.0, 1.0)),  # wind sea dominated
]


@pytest.mark.parametrize(("kind", "params"), CASES)
def test_each_spectrum_is_mss_to_1e_12(kind, params):
    W = np.linspace(0.05, 5.0, 400)
    want = _mss_torset(*params, list(W)) if kind == "torsethaugen" else _mss(kind, params, W)
    got = spectrum(kind, W, params)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize(
    ("kind", "params"),
    [
        ("ittc-t0", (3.0, 9.0)),
        ("ittc-t1", (2.0, 7.0)),
        ("ittc-tz", (1.0, 5.0)),
        ("jonswap", (1.0, 2 * math.pi / 7, 3.3)),
        ("jonswap", (3.0, 0.8, 0.0)),
        ("jonswap", (0.5, 1.6, 1.0)),
    ],
)
def test_the_zeroth_moment_is_hs_squared_over_16(kind, params):
    hs = params[0]
    assert spectral_moment(kind, params) == pytest.approx(hs**2 / 16, rel=0.01)


def test_the_spectra_without_hs_have_their_closed_form_moments():
    # ∫ A ω⁻⁵ exp(−B ω⁻⁴) dω = A / (4B)
    assert spectral_moment("bretschneider", (0.78, 3.1)) == pytest.approx(0.78 / 12.4, rel=1e-6)
    v = 12.0
    m0 = 8.1e-3 * G**2 / (4 * 0.74 * (G / v) ** 4)
    assert spectral_moment("pierson-moskowitz", (v,)) == pytest.approx(m0, rel=1e-6)


def test_torsethaugen_is_msss_and_its_moment_is_stated():
    # MSS's Torsethaugen carries its model's approximate normalisation: its m0 exceeds Hs²/16
    # by a few per cent (SPEC §22); kept as MSS computes it
    for params, lo, hi in (((1.0, 2 * math.pi / 7), 1.03, 1.06), ((2.0, 0.5), 1.01, 1.03)):
        r = spectral_moment("torsethaugen", params) / (params[0] ** 2 / 16)
        assert lo < r < hi


def test_bad_parameters_are_named():
    with pytest.raises(ParameterError, match="spectrum"):
        spectrum("nope", [1.0], (1.0,))
    with pytest.raises(ParameterError, match="takes 3"):
        spectrum("jonswap", [1.0], (1.0, 1.0))
    with pytest.raises(ParameterError, match="Hs"):
        spectrum("ittc-t0", [1.0], (-1.0, 7.0))
    with pytest.raises(ParameterError, match="T0"):
        spectrum("ittc-t0", [1.0], (1.0, math.nan))
    with pytest.raises(ParameterError, match="components"):
        SeaState(components=1)
    with pytest.raises(ParameterError, match="omega_max"):
        SeaState(omega_max=math.inf)
    with pytest.raises(ParameterError, match="seed"):
        SeaState(seed=-1)
    assert spectrum("ittc-t0", [0.0, -1.0], (1.0, 7.0)).tolist() == [0.0, 0.0]


@pytest.mark.parametrize("spreading", [False, True])
def test_a_realisation_has_the_seas_variance(spreading):
    # 20 seeds × 1 h at one point: the sample variance of ζ, pooled, within 3 % of Hs²/16; one
    # seed's 1-h record of this narrow sea scatters by about 8 % (the estimator's own spread)
    hs = 1.0
    t = np.arange(0.0, 3600.0, 0.5)
    ratios = []
    for seed in range(20):
        sea = SeaState(
            "jonswap",
            (hs, 2 * math.pi / 7, 3.3),
            heading=0.3,
            spreading=spreading,
            components=100,
            directions=16,
            omega_max=4.0,
            seed=seed,
        )
        c = realise(sea)
        z = elevation(c, 12.0, -3.0, t)
        ratios.append(float(np.var(z)) / (hs**2 / 16))
    assert np.mean(ratios) == pytest.approx(1.0, abs=0.03)
    assert max(abs(r - 1) for r in ratios) < 0.3


def test_a_seed_gives_the_same_sea_and_another_a_different_one():
    a, b, c = (realise(SeaState(seed=s)) for s in (3, 3, 4))
    assert np.array_equal(a.phase, b.phase) and np.array_equal(a.omega, b.omega)
    assert not np.array_equal(a.phase, c.phase)
    # the frequencies lie one per interval of Δω = ω_max / N
    dw = 4.0 / 100
    idx = np.floor(a.omega / dw).astype(int)
    assert np.array_equal(idx, np.arange(100))


def test_the_kinematics_are_the_derivatives_of_the_potential():
    # independent: the velocity is the gradient of φ = Σ (a g / ω) e^{−kz} sin θ and the
    # acceleration its time derivative, by central differences
    c = realise(SeaState("ittc-t0", (2.0, 8.0), heading=0.7, spreading=True, directions=4))

    def phi(x, y, z, t):
        th = c.k * (x * np.cos(c.heading) + y * np.sin(c.heading)) - c.omega * t + c.phase
        return float(np.sum(c.amplitude * G / c.omega * np.exp(-c.k * z) * np.sin(th)))

    x, y, z, t, e = 3.0, -1.0, 4.0, 11.0, 1e-4
    grad = np.array(
        [
            (phi(x + e, y, z, t) - phi(x - e, y, z, t)) / (2 * e),
            (phi(x, y + e, z, t) - phi(x, y - e, z, t)) / (2 * e),
            (phi(x, y, z + e, t) - phi(x, y, z - e, t)) / (2 * e),
        ]
    )
    vel, acc = kinematics(c, x, y, z, t)
    np.testing.assert_allclose(vel, grad, rtol=1e-6, atol=1e-9)
    v1, _ = kinematics(c, x, y, z, t + e)
    v0, _ = kinematics(c, x, y, z, t - e)
    np.testing.assert_allclose(acc, (v1 - v0) / (2 * e), rtol=1e-5, atol=1e-9)
    # the surface: ζ's time derivative is the upward velocity there (linear free surface)
    z1 = elevation(c, x, y, t + e)
    z0 = elevation(c, x, y, t - e)
    vs, _ = kinematics(c, x, y, 0.0, t)
    assert (z1 - z0) / (2 * e) == pytest.approx(-vs[2], rel=1e-6)
    # and the motion decays with depth as e^{−kz}
    deep, _ = kinematics(c, x, y, 200.0, t)
    assert np.linalg.norm(deep) < 1e-3 * np.linalg.norm(vs)


def test_a_spread_sea_keeps_each_component_in_its_own_intervals():
    # one direction drawn in each of M intervals of [−π/2, π/2] about the heading, each
    # frequency inside its interval of Δω (MSS's rule): the draws and their clipping
    s = waves.SeaState(heading=0.3, spreading=True, components=40, directions=8, seed=11)
    c = waves.realise(s)
    dw = s.omega_max / s.components
    dmu = math.pi / (s.directions - 1)
    mu = (c.heading - 0.3).reshape(s.components, s.directions)
    assert np.all(np.abs(mu) <= math.pi / 2 + 1e-15)
    edges = -math.pi / 2 + (np.arange(s.directions) - 0.5) * dmu
    assert np.all(mu[0] >= np.maximum(edges, -math.pi / 2) - 1e-15)
    assert np.all(mu[0] <= np.minimum(edges + dmu, math.pi / 2) + 1e-15)
    assert mu[0].min() < -1.0 and mu[0].max() > 1.0  # the whole half plane, not a narrow fan
    om = c.omega.reshape(s.components, s.directions)
    i = np.arange(s.components)[:, None]
    assert np.all(om >= i * dw) and np.all(om <= (i + 1) * dw)


def test_the_resync_period_is_checked_at_its_edges():
    assert waves.WaveLoads(resync=1).resync == 1
    assert waves.WaveLoads(resync=1_000_000).resync == 1_000_000
    for bad in (0, 1_000_001, True, 2.0):
        with pytest.raises(ParameterError, match="resync"):
            waves.WaveLoads(resync=bad)  # type: ignore[arg-type]
