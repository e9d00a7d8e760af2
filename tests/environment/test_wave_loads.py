"""First-order wave loads on a submerged spheroid (SPEC §22.2), against implementations here.

The oracles integrate the incident wave's pressure gradient over the spheroid's volume by
Gauss-Legendre quadrature (F = −∫ ∇p dV, M = −∫ r × ∇p dV), and the shape factors by their
defining integrals along the axis; none of them uses the closed forms under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vfoadr import waves
from vfoadr.core import sea

RHO, G = 1026.0, waves.G
AXES = (0.8, 0.285)


def _rotation(phi: float, th: float, psi: float) -> np.ndarray:
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(th), math.sin(th)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array(
        [
            [cp * ct, cp * st * sf - sp * cf, sp * sf + cp * cf * st],
            [sp * ct, cp * cf + sf * st * sp, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf],
        ]
    )


def quadrature_loads(c, eta, t, axes=AXES, n=40):  # type: ignore[no-untyped-def]
    """F and M (in {n}, about the centre) by quadrature of −∇p over the spheroid's volume."""
    a_s, b = axes
    xg, wg = np.polynomial.legendre.leggauss(n)
    r, wr = (xg + 1.0) / 2.0, wg / 2.0
    ph = np.linspace(0.0, 2.0 * np.pi, 2 * n, endpoint=False)
    wp = np.full(2 * n, np.pi / n)
    R_, CT, PH = np.meshgrid(r, xg, ph, indexing="ij")
    W = (wr[:, None, None] * wg[None, :, None] * wp[None, None, :]) * R_**2 * a_s * b * b
    ST = np.sqrt(1.0 - CT**2)
    u = np.stack([R_ * CT * a_s, R_ * ST * np.cos(PH) * b, R_ * ST * np.sin(PH) * b], -1)
    rp = u @ _rotation(*eta[3:6]).T
    P = rp + np.asarray(eta[:3])
    th = (
        c.k * (P[..., 0, None] * np.cos(c.heading) + P[..., 1, None] * np.sin(c.heading))
        - c.omega * t
        + c.phase
    )
    dec = c.amplitude * np.exp(-c.k * P[..., 2, None])
    gp = (
        RHO
        * G
        * np.stack(
            [
                (-c.k * dec * np.sin(th) * np.cos(c.heading)).sum(-1),
                (-c.k * dec * np.sin(th) * np.sin(c.heading)).sum(-1),
                (-c.k * dec * np.cos(th)).sum(-1),
            ],
            -1,
        )
    )
    F = -(W[..., None] * gp).sum((0, 1, 2))
    M = -(W[..., None] * np.cross(rp, gp)).sum((0, 1, 2))
    return F, M


def _components(seed: int = 3, spreading: bool = True) -> waves.WaveComponents:
    s = waves.SeaState(
        params=(1.0, 2 * math.pi / 7, 3.3),
        heading=0.4,
        spreading=spreading,
        components=20,
        directions=5,
        omega_max=4.0,
        seed=seed,
    )
    return waves.realise(s)


def _block(c: waves.WaveComponents, every: int = 256, axes=AXES) -> np.ndarray:  # type: ignore[no-untyped-def]
    return sea.block(c.omega, c.k, c.amplitude, c.heading, c.phase, axes, RHO, G, every)


def _shape_oracle(mu: float) -> tuple[float, float]:
    # Φ = (3/4) ∫ (1 − s²) cos(λ s) ds and Ψ = −2 dΦ/dμ = (3/4) ∫ (1 − s²) s sin(λ s) / λ ds
    s, w = np.polynomial.legendre.leggauss(60)
    lam = math.sqrt(mu)
    phi = 0.75 * float(np.sum(w * (1 - s * s) * np.cos(lam * s)))
    if lam == 0.0:
        return phi, 0.75 * float(np.sum(w * (1 - s * s) * s * s))
    psi = 0.75 * float(np.sum(w * (1 - s * s) * s * np.sin(lam * s))) / lam
    return phi, psi


@pytest.mark.parametrize("mu", [0.0, 1e-8, 0.3, 1.0, 1.99, 2.0, 2.01, 4.0, 25.0, 400.0])
def test_shape_factors_equal_their_defining_integrals(mu: float) -> None:
    p, q = sea.shape_factors(mu)
    po, qo = _shape_oracle(mu)
    assert p == pytest.approx(po, rel=1e-12, abs=1e-15)
    assert q == pytest.approx(qo, rel=1e-11, abs=1e-15)


def test_shape_factors_limits() -> None:
    assert sea.shape_factors(0.0) == (1.0, 0.2)


#: Level hulls at three headings and depths.
POSES = [
    [3.0, -2.0, 2.0, 0.0, 0.0, 0.3],
    [-7.0, 1.0, 4.0, 0.0, 0.0, -2.2],
    [0.0, 0.0, 1.5, 0.0, 0.0, 1.1],
]


@pytest.mark.parametrize("eta", POSES)
def test_level_hull_loads_equal_the_volume_integral(eta: list[float]) -> None:
    c = _components()
    s = sea.exact_sums(_block(c), 10.0, eta)
    F, M = quadrature_loads(c, eta, 10.0)
    np.testing.assert_allclose(s[6:9], F, rtol=1e-9, atol=1e-9 * np.abs(F).max())
    np.testing.assert_allclose(s[9:12], M, rtol=1e-9, atol=1e-9 * np.abs(M).max())


def test_a_tilted_hull_takes_its_level_axis_shape_factor() -> None:
    # the stated approximation (μ of the level axis): close, and not exact
    c = _components()
    eta = [3.0, -2.0, 2.5, 0.1, 0.2, 1.3]
    s = sea.exact_sums(_block(c), 10.0, eta)
    F, M = quadrature_loads(c, eta, 10.0)
    err_f = np.abs(s[6:9] - F).max() / np.abs(F).max()
    err_m = np.abs(s[9:12] - M).max() / np.abs(M).max()
    assert 1e-6 < err_f < 0.01
    assert err_m < 0.01


def test_kinematic_sums_equal_the_waves_kinematics() -> None:
    c = _components()
    eta = [3.0, -2.0, 2.0, 0.0, 0.1, 0.3]
    s = sea.exact_sums(_block(c), 12.5, eta)
    vel, acc = waves.kinematics(c, eta[0], eta[1], eta[2], 12.5)
    np.testing.assert_allclose(s[0:3], vel, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(s[3:6], acc, rtol=1e-12, atol=1e-15)
    th = c.k * (eta[0] * np.cos(c.heading) + eta[1] * np.sin(c.heading)) - c.omega * 12.5 + c.phase
    head = float(np.sum(c.amplitude * np.exp(-c.k * eta[2]) * np.cos(th)))
    assert s[12] == pytest.approx(head, rel=1e-12)


def test_long_waves_push_with_the_displaced_mass_times_the_particle_acceleration() -> None:
    # k a ≪ 1: the Froude-Krylov force tends to ρ V u̇
    a_s, b = AXES
    vol = 4.0 / 3.0 * math.pi * a_s * b * b
    c = waves.WaveComponents(
        omega=np.array([0.05]),
        k=np.array([0.05**2 / G]),
        amplitude=np.array([1.0]),
        heading=np.array([0.7]),
        phase=np.array([0.3]),
    )
    for eta in ([0.0, 0.0, 3.0, 0.0, 0.0, 0.0], [5.0, 2.0, 3.0, 0.0, 0.0, 2.0]):
        s = sea.exact_sums(_block(c), 4.0, eta)
        np.testing.assert_allclose(s[6:9], RHO * vol * s[3:6], rtol=1e-6)


@pytest.mark.parametrize("beta", [0.0, 0.4, math.pi / 2, 2.5, -1.0])
def test_spheroid_rao_is_the_load_of_one_wave(beta: float) -> None:
    # one wave of unit amplitude, travelling at β to a level hull heading north at depth 2 m
    w = 1.3
    depth = 2.0
    X = waves.spheroid_rao(AXES, depth, [w], [beta], rho=RHO)[:, 0, 0]
    c = waves.WaveComponents(
        omega=np.array([w]),
        k=np.array([w * w / G]),
        amplitude=np.array([1.0]),
        heading=np.array([beta]),
        phase=np.array([0.0]),
    )
    for t in (0.0, 0.9, 2.1):
        eta = [0.0, 0.0, depth, 0.0, 0.0, 0.0]
        F, M = quadrature_loads(c, eta, t)
        theta = -w * t
        load = (X * np.exp(1j * theta)).real
        scale = np.abs(X).max()
        np.testing.assert_allclose(load[0:3], F, atol=1e-9 * scale)
        np.testing.assert_allclose(load[3:6], M, atol=1e-9 * scale)


def test_spheroid_rao_refuses_what_is_no_submerged_spheroid() -> None:
    with pytest.raises(waves.ParameterError, match="semi_axes"):
        waves.spheroid_rao((0.1, 0.2), 2.0, [1.0], [0.0])
    with pytest.raises(waves.ParameterError, match="depth"):
        waves.spheroid_rao(AXES, 0.0, [1.0], [0.0])


def test_the_advanced_phasors_stay_on_the_exact_ones() -> None:
    # 3000 steps of a moving, turning hull: the series recurrence against a fresh computation
    c = _components(seed=5)
    blk = _block(c, every=100_000)
    x = np.zeros(15)
    x[2], x[6] = 2.0, 1.5
    h = 0.02
    sea.init(blk, 0, 0.0, x, h)
    for k in range(1, 3001):
        t = k * h
        x[0] = 40.0 * math.sin(0.02 * t)
        x[1] = 40.0 * (1.0 - math.cos(0.02 * t))
        x[2] = 2.0 + 0.5 * math.sin(0.1 * t)
        x[4] = 0.05 * math.sin(0.2 * t)
        x[5] = 0.02 * t
        sea.update(blk, 0, t, x)
    assert blk[sea.H_COUNT] == 3000.0  # never recomputed afresh: every step advanced
    ref = sea.exact_sums(blk, 3000 * h, x)
    np.testing.assert_allclose(
        blk[sea.H_NOW : sea.H_NOW + sea.N_SUMS], ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max()
    )


def test_a_jump_recomputes_the_phasors_afresh() -> None:
    c = _components()
    blk = _block(c)
    x = np.zeros(15)
    x[2] = 2.0
    sea.init(blk, 0, 0.0, x, 0.02)
    x[0] = 50.0  # |δ| far beyond the series' range
    sea.update(blk, 0, 0.02, x)
    assert blk[sea.H_COUNT] == 0.0
    ref = sea.exact_sums(blk, 0.02, x)
    np.testing.assert_allclose(blk[sea.H_NOW : sea.H_NOW + sea.N_SUMS], ref, rtol=1e-12, atol=1e-14)


def test_a_stage_reads_the_sums_along_their_last_slope() -> None:
    c = _components()
    blk = _block(c)
    x = np.zeros(15)
    x[2] = 2.0
    sea.init(blk, 0, 0.0, x, 0.02)
    sea.update(blk, 0, 0.02, x)
    now = blk[sea.H_NOW + 6]
    prev = blk[sea.H_PREV + 6]
    assert sea.at(blk, 0, 0.02, 6) == now
    assert sea.at(blk, 0, 0.03, 6) == pytest.approx(now + 0.5 * (now - prev), rel=1e-15)


def test_above_the_surface_the_decay_stops_at_the_mean_surface() -> None:
    c = _components()
    above = sea.exact_sums(_block(c), 3.0, [1.0, 2.0, -0.5, 0.0, 0.0, 0.0])
    at_surface = sea.exact_sums(_block(c), 3.0, [1.0, 2.0, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(above, at_surface)


def test_short_waves_take_the_closed_form_shape_factors() -> None:
    # components with μ > MU_SERIES (k c above √2) are summed apart with the closed forms: a sea
    # up to 8 rad/s on the long hull has them; the volume integral holds for all
    s = waves.SeaState(
        params=(1.0, 1.5, 3.3), heading=0.4, spreading=True, components=12, directions=4,
        omega_max=8.0, seed=2,
    )  # fmt: skip
    c = waves.realise(s)
    blk = _block(c)
    n_series = int(blk[sea.H_NS])
    assert 0 < n_series < c.omega.size
    for eta in POSES[:2]:
        got = sea.exact_sums(blk, 3.0, eta)
        F, M = quadrature_loads(c, eta, 3.0, n=48)
        np.testing.assert_allclose(got[6:9], F, rtol=1e-8, atol=1e-8 * np.abs(F).max())
        np.testing.assert_allclose(got[9:12], M, rtol=1e-8, atol=1e-8 * np.abs(M).max())


def test_the_start_takes_the_slope_of_the_sums_along_the_start_velocity() -> None:
    # init puts the previous step where the vehicle was h ago (η₁ − h R ν₁): a stage half a
    # step on reads the sums there to O(h²)
    c = _components()
    blk = _block(c)
    x = np.zeros(15)
    x[:6] = [1.0, -2.0, 2.0, 0.05, 0.1, 0.7]
    x[6:9] = [1.5, 0.2, 0.3]
    h = 0.01
    sea.init(blk, 0, 0.0, x, h)
    v = _rotation(0.05, 0.1, 0.7) @ x[6:9]
    ahead = x[:6].copy()
    ahead[:3] += 0.5 * h * v
    want = sea.exact_sums(blk, 0.5 * h, ahead)
    got = np.array([sea.at(blk, 0, 0.5 * h, i) for i in range(sea.N_SUMS)])
    scale = np.abs(want).max()
    assert np.abs(got - want).max() < 1e-4 * scale
