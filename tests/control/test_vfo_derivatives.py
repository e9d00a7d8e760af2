"""Appendix-A derivatives and eqs. (51)-(54) against central finite differences."""

import math

import numpy as np
import pytest

from oracle.vfo import (
    auxiliary_orientation,
    auxiliary_orientation_rates,
    desired_orientation,
    field_derivative,
    path_frame,
)
from vfoadr.paths import ExpressionPath, circle, helix

PATHS = [
    helix(4.0),
    circle(radius=3.0, depth=1.0),
    ExpressionPath("x**2/4 + y**2 + z - 1", "sin(a*x) + y - z", {"a": 0.7}, sigma=-1),
]
U_D, K_P = 0.3, 2.0


def h_p(path, p):
    s, g, H = path.evaluate(p)
    f = path_frame(s, g, H, path.sigma)
    return U_D * f.tangent + K_P * (s[0] * f.theta[0] + s[1] * f.theta[1]), f


@pytest.mark.parametrize("path", PATHS, ids=lambda p: p.name)
def test_field_derivative_matches_finite_differences(path):
    rng = np.random.default_rng(3)
    for _ in range(10):
        p0 = rng.normal(size=3) * 0.5 + np.array([0.9, 0.3, 0.2])
        v = rng.normal(size=3)
        _, frame = h_p(path, p0)
        analytic = field_derivative(frame, v, U_D, K_P)
        dt = 1e-5
        numeric = (h_p(path, p0 + dt * v)[0] - h_p(path, p0 - dt * v)[0]) / (2 * dt)
        np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-8 * np.abs(numeric).max())


@pytest.mark.parametrize("path", PATHS, ids=lambda p: p.name)
def test_appendix_a_pieces_match_finite_differences(path):
    # ŝ̇_j = ∇s_jᵀ v, ϑ̇_j and ϑ̇⊥ separately (a compensating error in ḣ_p would hide otherwise)
    rng = np.random.default_rng(4)
    p0 = np.array([0.8, 0.4, 0.3])
    v = rng.normal(size=3)
    dt = 1e-5

    def pieces(p):
        s, g, H = path.evaluate(p)
        f = path_frame(s, g, H, path.sigma)
        return s, f.theta, f.tangent

    (sp, thp, tp), (sm, thm, tm) = pieces(p0 + dt * v), pieces(p0 - dt * v)
    s, g, H = path.evaluate(p0)
    f = path_frame(s, g, H, path.sigma)
    np.testing.assert_allclose(g @ v, (sp - sm) / (2 * dt), rtol=1e-6, atol=1e-9)
    # with k_p only one term survives when u_d = 0 and s is replaced: isolate via linearity
    only_tangent = field_derivative(f, v, 1.0, 0.0)
    np.testing.assert_allclose(only_tangent, (tp - tm) / (2 * dt), rtol=1e-6, atol=1e-9)
    zero_s = path_frame(np.zeros(2), g, H, path.sigma)
    # s = 0: ḣ_p / k_p = ŝ̇₁ϑ₁ + ŝ̇₂ϑ₂
    np.testing.assert_allclose(
        field_derivative(zero_s, v, 0.0, 1.0), (g @ v) @ f.theta, rtol=1e-12, atol=1e-14
    )
    unit_s1 = path_frame(np.array([1.0, 0.0]), g, H, path.sigma)
    theta_dot_1 = field_derivative(unit_s1, v, 0.0, 1.0) - (g @ v) @ f.theta
    np.testing.assert_allclose(theta_dot_1, (thp[0] - thm[0]) / (2 * dt), rtol=1e-6, atol=1e-9)


def test_auxiliary_rates_match_finite_differences():
    rng = np.random.default_rng(5)
    for _ in range(20):
        h0, h1, h2 = rng.normal(size=(3, 3))

        def h(t, h0=h0, h1=h1, h2=h2):
            return h0 + h1 * t + h2 * t * t

        dt = 1e-6
        _th0, ps0 = auxiliary_orientation(h(0.0), 1.0, None)
        thp, psp = auxiliary_orientation(h(dt), 1.0, ps0)
        thm, psm = auxiliary_orientation(h(-dt), 1.0, ps0)
        th_dot, ps_dot = auxiliary_orientation_rates(h(0.0), h1, ps0)
        assert th_dot == pytest.approx((thp - thm) / (2 * dt), rel=1e-6, abs=1e-9)
        assert ps_dot == pytest.approx((psp - psm) / (2 * dt), rel=1e-6, abs=1e-9)


def test_auxiliary_orientation_points_x_axis_along_h():
    from vfoadr.geometry import R

    rng = np.random.default_rng(6)
    for xi in (1.0, -1.0):
        for _ in range(10):
            hv = rng.normal(size=3)
            th, ps = auxiliary_orientation(hv, xi, None)
            x_b = R(0.0, th, ps)[:, 0]
            np.testing.assert_allclose(xi * x_b, hv / np.linalg.norm(hv), atol=1e-12)


def test_atan2c_branch_in_auxiliary_yaw():
    prev = 3.0
    _th, ps = auxiliary_orientation(np.array([-1.0, -0.01, 0.0]), 1.0, prev)
    assert ps == pytest.approx(math.pi + math.atan2(0.01, 1.0), abs=1e-12)


def test_desired_orientation_of_helix_tangent():
    from vfoadr.geometry import R

    path = helix(4.0)
    t = path.tangent(np.array([0.0, 1.0, 0.0]))
    th_d, ps_d = desired_orientation(t, 1.0)
    np.testing.assert_allclose(R(0.0, th_d, ps_d)[:, 0], t, atol=1e-12)
