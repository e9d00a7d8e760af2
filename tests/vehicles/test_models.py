import math

import numpy as np
import pytest

from oracle.plant import coriolis_force, gvect, m2c, vehicle_dynamics
from vfoadr.errors import ParameterError
from vfoadr.geometry import Hmtrx
from vfoadr.simulation import plant_rhs
from vfoadr.vehicles import (
    VehicleParams,
    ellipsoid_added_mass,
    ellipsoid_integrals,
    get_vehicle,
    lamb_k_factors,
    paper_airship,
    paper_ellipsoid,
    remus100,
    rigid_body_mass_matrix,
)

rng = np.random.default_rng(7)
VEHICLES = [paper_ellipsoid(), paper_airship(), remus100()]


@pytest.mark.parametrize("v", VEHICLES, ids=lambda v: v.name)
def test_mass_matrix_spd(v):
    np.testing.assert_allclose(v.M, v.M.T, atol=1e-14)
    assert np.linalg.eigvalsh(v.M).min() > 0
    np.testing.assert_allclose(v.M_inv @ v.M, np.eye(6), atol=1e-12)


@pytest.mark.parametrize("v", VEHICLES, ids=lambda v: v.name)
def test_coriolis_skew_symmetric_power(v):
    for _ in range(50):
        nu = rng.normal(size=6)
        C = m2c(v.M, nu)
        assert abs(nu @ C @ nu) < 1e-12 * (1 + nu @ v.M @ nu)
        np.testing.assert_allclose(coriolis_force(v.M, nu), C @ nu, atol=1e-12)


def test_coriolis_matches_kirchhoff_form_for_diagonal_mass():
    # SPEC §2.1: C(ν)ν = [ω × (M_t v); ω × (M_r ω) + v × (M_t v)].
    M = paper_ellipsoid().M
    Mt, Mr = np.diag(M)[:3], np.diag(M)[3:]
    for _ in range(10):
        nu = rng.normal(size=6)
        v, w = nu[:3], nu[3:]
        ref = np.concatenate([np.cross(w, Mt * v), np.cross(w, Mr * w) + np.cross(v, Mt * v)])
        np.testing.assert_allclose(m2c(M, nu) @ nu, ref, atol=1e-12)


def test_rigid_body_mass_matrix_offset_cg_matches_parallel_axis():
    m, rg = 3.0, np.array([0.1, -0.2, 0.3])
    Ig = np.array([1.0, 2.0, 3.0])
    M = rigid_body_mass_matrix(m, Ig, rg)
    # Fossen eq. 3.44: M12 = −m S(r_g), M22 = I_g − m S(r_g)²
    S = np.array([[0, -rg[2], rg[1]], [rg[2], 0, -rg[0]], [-rg[1], rg[0], 0]])
    np.testing.assert_allclose(M[:3, 3:], -m * S, atol=1e-14)
    np.testing.assert_allclose(M[3:, 3:], np.diag(Ig) - m * S @ S, atol=1e-14)
    np.testing.assert_allclose(Hmtrx(rg)[:3, 3:], S.T)


def test_sphere_added_mass_half_displaced_mass_no_rotation():
    Ma = ellipsoid_added_mass(0.7, 0.7, 0.7, m_f=10.0)
    np.testing.assert_allclose(np.diag(Ma), [5.0, 5.0, 5.0, 0.0, 0.0, 0.0], atol=1e-12)
    assert sum(ellipsoid_integrals(1.0, 2.0, 3.0)) == pytest.approx(2.0, abs=1e-12)


@pytest.mark.parametrize("ratio", [1.5, 3.0, 8.42, 20.0])
def test_prolate_spheroid_matches_lamb_closed_form(ratio):
    a, b = ratio, 1.0
    m_f = 2.0
    k1, k2, kp = lamb_k_factors(a, b)
    Ma = ellipsoid_added_mass(a, b, b, m_f)
    Iy = m_f * (a * a + b * b) / 5
    np.testing.assert_allclose(np.diag(Ma)[:3], [k1 * m_f, k2 * m_f, k2 * m_f], rtol=1e-10)
    np.testing.assert_allclose(np.diag(Ma)[4:], [kp * Iy, kp * Iy], rtol=1e-9)
    assert Ma[3, 3] == 0.0


@pytest.mark.parametrize(
    ("ratio", "expected"),
    [(2.0, (0.209, 0.702, 0.240)), (4.99, (0.059, 0.895, 0.701)), (9.97, (0.021, 0.960, 0.883))],
)
def test_lamb_k_factors_match_lambs_table(ratio, expected):
    # Lamb (1932), Hydrodynamics §373 table of k1, k2, k' for prolate spheroids (3 decimals).
    np.testing.assert_allclose(lamb_k_factors(ratio, 1.0), expected, atol=3e-3)


def test_remus100_mass_matrix_matches_fossen():
    M = np.diag(remus100().M)
    np.testing.assert_allclose(M, [31.868, 60.467, 60.467, 0.158, 7.466, 7.454], rtol=1e-3)


def test_paper_bodies_match_spec_rounded_values():
    np.testing.assert_allclose(
        np.diag(paper_ellipsoid().M), [0.605, 0.852, 0.852, 1.25, 3.873, 3.873], rtol=1e-3
    )
    air = paper_airship()
    np.testing.assert_allclose(
        np.diag(air.M), [6.358, 8.955, 8.955, 1.749, 4.168, 4.168], rtol=1e-3
    )
    np.testing.assert_allclose(
        np.diag(air.D_l), [0.424, 0.995, 0.995, 0.679, 1.049, 0.834], rtol=2e-3
    )
    assert air.W == pytest.approx(air.B)
    assert air.mass == pytest.approx(1.225 * 4 / 3 * math.pi * 1.6 * 0.8 * 0.8)


def test_gvect_restoring_moment_of_airship():
    air = paper_airship()
    phi, th = 0.2, -0.3
    g = gvect(air.W, air.B, th, phi, air.r_g, air.r_b)
    BG = 0.002
    np.testing.assert_allclose(g[:3], 0, atol=1e-12)
    assert g[3] == pytest.approx(BG * air.W * math.cos(th) * math.sin(phi))
    assert g[4] == pytest.approx(BG * air.W * math.sin(th))


def test_gvect_is_gradient_of_potential_energy():
    # Restoring forces derive from the potential of weight at r_g and buoyancy at r_b (NED):
    # U(η) = −W z_g^G + B z_b^G, g(η) = J(η)ᵀ ∇_η U for a rigid body (check the moment part).
    from vfoadr.geometry import R

    W, B = 12.0, 10.0
    rg, rb = np.array([0.05, -0.02, 0.1]), np.array([0.0, 0.01, -0.05])

    def U(phi, th):
        Rm = R(phi, th, 0.0)
        return -W * (Rm @ rg)[2] + B * (Rm @ rb)[2]

    phi, th, h = 0.3, 0.4, 1e-6
    dphi = (U(phi + h, th) - U(phi - h, th)) / (2 * h)
    dth = (U(phi, th + h) - U(phi, th - h)) / (2 * h)
    g = gvect(W, B, th, phi, rg, rb)
    # ω = T⁻¹ Θ̇; with ψ̇ = 0: K = ∂U/∂φ, and M·cosφ − N·sinφ = ∂U/∂θ.
    assert g[3] == pytest.approx(dphi, rel=1e-6)
    assert g[4] * math.cos(phi) - g[5] * math.sin(phi) == pytest.approx(dth, rel=1e-6)


def test_dynamics_at_rest_in_equilibrium():
    for v in VEHICLES:
        nd = vehicle_dynamics(0.0, np.zeros(6), np.zeros(6), np.zeros(6), v)
        np.testing.assert_allclose(nd, 0, atol=1e-12)
        np.testing.assert_allclose(
            plant_rhs(0.0, np.zeros(12), np.zeros(6), v, None), 0, atol=1e-12
        )


def test_gamma_masks_unactuated_axes():
    v = paper_ellipsoid()
    tau = np.array([0, 1.0, 1.0, 0, 0, 0])
    nd = vehicle_dynamics(0.0, np.zeros(6), np.zeros(6), tau, v)
    np.testing.assert_allclose(nd, 0, atol=1e-15)
    np.testing.assert_allclose(plant_rhs(0.0, np.zeros(12), tau, v, None), 0, atol=1e-15)


def test_get_vehicle_unknown_lists_names():
    with pytest.raises(ParameterError, match="remus100"):
        get_vehicle("remus600")


def _base(**kw):
    fields = dict(
        name="t",
        M_RB=np.eye(6),
        M_A=np.zeros((6, 6)),
        D_l=np.zeros(6),
        D_q=np.zeros(6),
        W=1.0,
        B=1.0,
        r_g=np.zeros(3),
        r_b=np.zeros(3),
        gamma=np.ones(6),
    )
    fields.update(kw)
    return VehicleParams(**fields)


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"M_RB": -np.eye(6)}, "mass"),
        ({"M_RB": np.diag([1, 1, 1, 1, -1, 1.0])}, "M_RB"),
        ({"M_A": np.diag([0, 0, 0, -5, 0, 0.0])}, "M_A"),
        ({"D_l": np.array([0, 0, -0.1, 0, 0, 0.0])}, "D_l[2]"),
        ({"D_q": np.array([0, 0, 0, 0, -1, 0.0])}, "D_q[4]"),
        ({"W": float("nan")}, "W"),
        ({"B": -2.0}, "B"),
        ({"r_g": np.array([0, np.nan, 0])}, "r_g"),
        ({"gamma": np.array([1, 0.5, 0, 1, 1, 1])}, "gamma"),
        ({"M_A": np.ones((6, 6)) + np.diag(np.arange(6.0)) * 0 + np.triu(np.ones((6, 6)))}, "M_A"),
    ],
)
def test_bad_parameters_raise_naming_the_field(kw, field):
    with pytest.raises(ParameterError) as info:
        _base(**kw)
    assert info.value.name == field
    assert isinstance(info.value, ValueError)


def test_bad_mass_and_inertia_in_builder():
    with pytest.raises(ParameterError, match="mass"):
        rigid_body_mass_matrix(-1.0, [1, 1, 1], [0, 0, 0])
    with pytest.raises(ParameterError, match="inertia"):
        rigid_body_mass_matrix(1.0, [[1, 2, 0], [2, 1, 0], [0, 0, 1]], [0, 0, 0])
    from vfoadr.vehicles import ellipsoid_vehicle

    with pytest.raises(ParameterError, match="semi-axis b"):
        ellipsoid_vehicle("x", 1.0, -1.0, 1.0, rho=1000.0)
