import math

import numpy as np
import pytest

from vfoadr.geometry import J, J_inv, R, T, T_inv, atan2c, eta_dot, skew, unwrap_to, wrap_angle

rng = np.random.default_rng(1)


def random_attitudes(n=50):
    return np.column_stack(
        [rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-10, 10, n)]
    )


def test_R_orthonormal_with_det_one():
    for phi, th, psi in random_attitudes():
        Rm = R(phi, th, psi)
        np.testing.assert_allclose(Rm @ Rm.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(Rm) == pytest.approx(1.0, abs=1e-13)


def test_R_is_zyx_product():
    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    for phi, th, psi in random_attitudes(10):
        np.testing.assert_allclose(R(phi, th, psi), rz(psi) @ ry(th) @ rx(phi), atol=1e-14)


def test_R_vectorises():
    att = random_attitudes(7)
    Rs = R(att[:, 0], att[:, 1], att[:, 2])
    assert Rs.shape == (7, 3, 3)
    np.testing.assert_allclose(Rs[3], R(*att[3]))


def test_J_inverse():
    for phi, th, psi in random_attitudes():
        eta = np.array([1.0, 2.0, 3.0, phi, th, psi])
        np.testing.assert_allclose(J_inv(eta) @ J(eta), np.eye(6), atol=1e-9)
        np.testing.assert_allclose(T_inv(phi, th) @ T(phi, th), np.eye(3), atol=1e-9)


def test_T_matches_euler_rate_kinematics_by_finite_differences():
    # ω is the body angular velocity of R(t); check T against R's derivative: S(ω) = Rᵀ Ṙ.
    phi, th, psi = 0.3, -0.7, 1.1
    rates = np.array([0.2, -0.4, 0.9])
    h = 1e-6
    Rp = R(phi + h * rates[0], th + h * rates[1], psi + h * rates[2])
    Rm = R(phi - h * rates[0], th - h * rates[1], psi - h * rates[2])
    S = R(phi, th, psi).T @ (Rp - Rm) / (2 * h)
    omega = np.array([S[2, 1], S[0, 2], S[1, 0]])
    np.testing.assert_allclose(T(phi, th) @ omega, rates, rtol=1e-8)


def test_eta_dot_equals_J_nu():
    for phi, th, psi in random_attitudes(20):
        eta = np.array([0.1, 0.2, 0.3, phi, th, psi])
        nu = rng.normal(size=6)
        np.testing.assert_allclose(eta_dot(eta, nu), J(eta) @ nu, atol=1e-12)


def test_skew_cross():
    a, b = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b))
    np.testing.assert_allclose(skew(a).T, -skew(a))


def test_wrap_angle_range():
    x = np.linspace(-20, 20, 1001)
    w = wrap_angle(x)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    np.testing.assert_allclose(np.sin(w), np.sin(x), atol=1e-12)
    np.testing.assert_allclose(np.cos(w), np.cos(x), atol=1e-12)
    assert wrap_angle(np.pi) == pytest.approx(-np.pi)


def test_atan2c_continuous_through_branch_cut():
    # A point circling the origin three times: atan2c unwraps, atan2 jumps.
    angles = np.linspace(0, 6 * np.pi, 500)
    prev = None
    out = []
    for a in angles:
        prev = atan2c(math.sin(a), math.cos(a), prev)
        out.append(prev)
    np.testing.assert_allclose(out, angles, atol=1e-12)
    assert atan2c(1.0, -1.0, None) == pytest.approx(3 * np.pi / 4)


def test_unwrap_to_nearest():
    assert unwrap_to(0.1, 2 * np.pi) == pytest.approx(2 * np.pi + 0.1)
    assert unwrap_to(-3.0, 3.0) == pytest.approx(2 * np.pi - 3.0)
