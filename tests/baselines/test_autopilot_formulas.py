"""Formulas of the baselines' building blocks against closed forms and independent arithmetic.

Reference model (step response of (s + ω)³), the integral sliding mode on an exact Nomoto plant
(σ decays at (1 + K_d + K_σ/φ_b)/T inside the boundary layer, the heading settles with the
double pole at −λ), the smooth projection (identity inside, bounded), the LOS observer (tracks a
ramp with the true rate), the vehicle-relative gains, and the GVF heading/pitch rates against
finite differences of the field along the motion.
"""

import math

import numpy as np
import pytest

from vfoadr.core import alos, autopilots, gvf
from vfoadr.core.autopilots import AutopilotParams
from vfoadr.errors import ParameterError
from vfoadr.paths import ExpressionPath, circle
from vfoadr.vehicles import paper_airship, remus100


def test_reference_model_step_response_is_the_triple_pole_closed_form():
    w, h = 0.5, 1e-3
    x = v = a = 0.0
    ts = np.arange(0, 20000) * h
    xs = np.empty_like(ts)
    for k in range(ts.size):
        xs[k] = x
        x, v, a = autopilots.ref_model3(x, v, a, 1.0, w, 1.0, 1e9, h)
    wt = w * ts
    exact = 1.0 - np.exp(-wt) * (1.0 + wt + 0.5 * wt * wt)  # ζ = 1: (s + ω)³
    assert np.abs(xs - exact).max() < 1e-3  # forward Euler: O(h)
    # the velocity limit holds
    x = v = a = 0.0
    for _ in range(5000):
        x, v, a = autopilots.ref_model3(x, v, a, 10.0, 2.0, 1.0, 0.1, 1e-3)
        assert abs(v) <= 0.1


def test_ism_law_is_fossens_formula():
    args = (0.3, -0.02, 0.1 + 2 * math.pi, 0.01, 0.002, 0.05, 0.7, 2.0, 0.05, 0.1, 5.0, 0.6)
    N, sigma, e_psi = autopilots.ism_heading(*args)
    psi, r, psi_d, r_d, a_d, z, lam, K_d, K_s, phi_b, T, K = args
    e = (psi - psi_d + math.pi) % (2 * math.pi) - math.pi
    assert e_psi == pytest.approx(0.2)
    r_r = r_d - 2 * lam * e - lam**2 * z
    rr_dot = a_d - 2 * lam * (r - r_d) - lam**2 * e
    s = r - r_r
    sat = np.clip(s / phi_b, -1, 1)
    assert sigma == pytest.approx(s, abs=1e-15)
    assert N == pytest.approx((T * rr_dot + r_r - K_d * s - K_s * sat) / K, rel=1e-14)


def test_ism_on_an_exact_nomoto_plant_slides_at_the_stated_rate():
    # m ṙ + d r = N is T ṙ + r = K N with T = m/d, K = 1/d: inside the boundary layer
    # T σ̇ = −(1 + K_d + K_σ/φ_b) σ exactly (continuous time; here RK-free small steps)
    m, d = 7.0, 1.4
    T, K = m / d, 1 / d
    lam, K_d, K_s, phi_b, h = 0.5, 3.0, 0.05, 10.0, 1e-4
    psi, r, z = 0.2, 0.0, 0.0
    _, s0, _ = autopilots.ism_heading(psi, r, 0.0, 0.0, 0.0, z, lam, K_d, K_s, phi_b, T, K)
    rate = (1 + K_d + K_s / phi_b) / T
    for k in range(1, 20001):
        N, _, e = autopilots.ism_heading(psi, r, 0.0, 0.0, 0.0, z, lam, K_d, K_s, phi_b, T, K)
        z += h * e
        psi, r = psi + h * r, r + h * (N - d * r) / m
        if k % 5000 == 0:
            _, s, _ = autopilots.ism_heading(psi, r, 0.0, 0.0, 0.0, z, lam, K_d, K_s, phi_b, T, K)
            assert s == pytest.approx(s0 * math.exp(-rate * k * h), rel=2e-3)


def test_smooth_projection_is_identity_inside_and_keeps_the_bound():
    M, eps = 0.35, 0.01
    for th in np.linspace(-M, M, 41):
        for tau in (-3.0, -1e-3, 0.0, 2.0):
            assert alos.smooth_projection(th, tau, M, eps) == tau
    # outside the bound, only the update that pushes further out is scaled
    assert alos.smooth_projection(M + 0.5 * eps, -1.0, M, eps) == -1.0
    mid = alos.smooth_projection(M + 0.5 * eps, 1.0, M, eps)
    Mh = M + eps
    assert mid == pytest.approx(1.0 - ((M + 0.5 * eps) ** 2 - M**2) / (Mh**2 - M**2))
    assert alos.smooth_projection(M + 2 * eps, 1.0, M, eps) == 0.0
    # θ̂̇ = γ Proj(θ̂, τ) under a large constant push stays within M̂ (small steps)
    th, h = 0.0, 1e-3
    for _ in range(20000):
        th += h * 5.0 * alos.smooth_projection(th, 1.0, M, eps)
        assert th <= Mh + 1e-12
    assert th > M  # it did reach the boundary layer


def test_los_observer_tracks_a_ramp_with_the_true_rate():
    K_f, h, w = 0.5, 0.01, 0.05
    T_f = 1 / (K_f + 2 * math.sqrt(K_f) + 1)
    a, xi = 0.0, 0.0
    for k in range(20000):
        c = w * k * h
        a, xi, rate = alos.los_observer(a, xi, c, h, K_f, T_f)
    assert rate == pytest.approx(w, rel=1e-6)
    # MSS's loop lags a ramp: ωh = h (ρ + K_f e) with its internal ρ = ωh/(1 − e^{−h/T_f})
    rho = w * h / (1 - math.exp(-h / T_f))
    assert w * 20000 * h - a == pytest.approx((w - rho) / K_f, rel=1e-6)
    # a step: the angle converges, the rate returns to zero
    a, xi = 0.0, 0.0
    for _ in range(6000):
        a, xi, rate = alos.los_observer(a, xi, 0.4, h, K_f, T_f)
    assert a == pytest.approx(0.4, abs=1e-6) and abs(rate) < 1e-5


def test_for_vehicle_gains_follow_the_stated_rules():
    v = paper_airship()
    p = AutopilotParams.for_vehicle(v, speed=0.3, omega_theta=1.2, omega_u=0.4, zeta_u=0.9)
    M, D = v.M, v.D_l
    assert p.T_yaw == pytest.approx(M[5, 5] / D[5, 5])
    assert p.K_yaw == pytest.approx(1 / D[5, 5])
    munk = max(0.0, M[2, 2] - M[0, 0]) * 0.3**2
    assert p.Kp_theta == pytest.approx(M[4, 4] * 1.44 + munk)
    assert p.Kd_theta == pytest.approx(2 * 0.8 * 1.2 * M[4, 4])
    assert p.Ki_theta == pytest.approx(p.Kp_theta * 0.12)
    assert p.Kp_u == pytest.approx(2 * 0.9 * 0.4 * M[0, 0])
    assert p.Ki_u == pytest.approx(0.16 * M[0, 0])
    T = p.T_yaw
    yaw_munk = max(0.0, M[1, 1] - M[0, 0]) * 0.09 / (1.0 * D[5, 5])
    assert p.K_d_yaw == pytest.approx(max(2 * T - 1 - 0.5, yaw_munk))
    # the class defaults are REMUS 100 with the 5-s yaw of an older revision at 1.5 m/s (rounded)
    ref = AutopilotParams.for_vehicle(remus100(yaw_time_constant=5.0), speed=1.5)
    dflt = AutopilotParams()
    for name in ("T_yaw", "K_yaw", "K_d_yaw", "Kp_theta", "Kd_theta", "Ki_theta", "Kp_u", "Ki_u"):
        assert getattr(dflt, name) == pytest.approx(getattr(ref, name), rel=1e-3), name
    assert AutopilotParams.for_vehicle(remus100(), lam=2.0).lam == 2.0
    with pytest.raises(ParameterError, match="omega_u"):
        AutopilotParams.for_vehicle(v, omega_u=0.0)
    with pytest.raises(ParameterError, match="unknown autopilot field"):
        AutopilotParams.for_vehicle(v, lamda=1.0)
    with pytest.raises(ParameterError, match="K_sigma"):
        AutopilotParams(K_sigma=-1.0)


def _pe(path, p):
    s, g, H = path.evaluate(p)
    return np.concatenate([s, g.reshape(-1), H.reshape(-1)])


@pytest.mark.parametrize("sig", [1.0, -1.0])
def test_gvf_rates_are_the_derivatives_of_its_angles_along_the_motion(sig):
    path = ExpressionPath(
        "x**2/9 + y**2/4 - 1 + 0.1*z + 0.05*x*y", "z - 0.3*x + 0.2*y*y + 0.1*x*z + 0.05*z*z"
    )
    p = np.array([2.2, 1.1, 0.4])
    vel = np.array([0.3, -0.5, 0.2])
    k1, k2 = 0.7, 1.3
    psi, th, psi_dot, th_dot, rho2 = gvf.field_angles(_pe(path, p), sig, k1, k2, *vel)
    e = 1e-6
    a = gvf.field_angles(_pe(path, p + e * vel), sig, k1, k2, 0.0, 0.0, 0.0)
    b = gvf.field_angles(_pe(path, p - e * vel), sig, k1, k2, 0.0, 0.0, 0.0)
    dpsi = (a[0] - b[0] + math.pi) % (2 * math.pi) - math.pi
    assert psi_dot == pytest.approx(dpsi / (2 * e), rel=1e-6)
    assert th_dot == pytest.approx((a[1] - b[1]) / (2 * e), rel=1e-6)
    # the angles are those of χ = σ ∇s₁ × ∇s₂ − k₁ s₁ ∇s₁ − k₂ s₂ ∇s₂ (NED: up is +pitch)
    s, g, _ = path.evaluate(p)
    chi = sig * np.cross(g[0], g[1]) - k1 * s[0] * g[0] - k2 * s[1] * g[1]
    assert psi == pytest.approx(math.atan2(chi[1], chi[0]))
    assert th == pytest.approx(-math.atan2(chi[2], math.hypot(chi[0], chi[1])))
    assert rho2 == pytest.approx(chi[0] ** 2 + chi[1] ** 2)


def test_gvf_points_along_the_circle_on_it_and_towards_it_off_it():
    c = circle(radius=5.0, depth=2.0)
    psi, th, *_ = gvf.field_angles(_pe(c, [5.0, 0.0, 2.0]), 1.0, 1.0, 1.0, 0, 0, 0)
    assert psi == pytest.approx(-math.pi / 2) and th == pytest.approx(0.0)  # tangent (0, -1, 0)
    # outside and above the circle: heading turns inwards (−x component), pitch down (+z)
    psi, th, *_ = gvf.field_angles(_pe(c, [7.0, 0.0, 0.0]), 1.0, 1.0, 1.0, 0, 0, 0)
    assert -math.pi < psi < -math.pi / 2 and th < 0.0


@pytest.mark.parametrize("ref_model", [0.0, 1.0])
def test_autopilot_step_composes_the_laws_with_gamma(ref_model):
    ap = AutopilotParams.for_vehicle(paper_airship(), speed=0.3, ref_model=ref_model)
    gamma = np.array([1.0, 0, 0, 1.0, 1.0, 1.0])
    P = gvf.pack(gvf.GvfParams(h=0.01, autopilot=ap), 1.0, gamma)
    cs = np.zeros(gvf.STATE.size)
    base = gvf.S.AP
    Z = autopilots.STATE.at
    cs[base + Z.PSI_INT : base + Z.PSI_INT + 3] = (0.02, -0.01, 0.03)
    cs[base + Z.REF : base + Z.REF + 3] = (0.25, 0.01, -0.002)
    eta = np.array([1.0, 2.0, 3.0, 0.05, -0.1, 0.3, 0.28, 0.01, 0.02, 0.03, -0.04, 0.05])
    before = cs.copy()
    out = np.zeros(gvf.OUT.size)
    refs = (0.5, 0.02, 0.0, 0.2, 0.01, 0.3)  # ψ_d, r_d, a_d, θ_d, q_d, u_d
    psi_r, r_r, th_r = autopilots.step(P, gvf.AP_AT, gvf.R.GAMMA, cs, base, eta, *refs, 0.01, out)
    psi_d, r_d, a_d, th_d, q_d, u_d = refs
    if ref_model:
        x, v, a = before[base + Z.REF : base + Z.REF + 3]
        psi_d, r_d, a_d = x, v, a
        w, z = ap.omega_ref, ap.zeta_ref
        j = w**3 * (0.5 - x) - (2 * z + 1) * w**2 * v - (2 * z + 1) * w * a
        np.testing.assert_allclose(
            cs[base + Z.REF : base + Z.REF + 3], (x + 0.01 * v, v + 0.01 * a, a + 0.01 * j)
        )
    assert (psi_r, r_r, th_r) == (psi_d, r_d, th_d)
    ip, it, iu = before[base + Z.PSI_INT : base + Z.PSI_INT + 3]
    N, _, e_psi = autopilots.ism_heading(
        0.3,
        0.05,
        psi_d,
        r_d,
        a_d,
        ip,
        ap.lam,
        ap.K_d_yaw,
        ap.K_sigma,
        ap.phi_b,
        ap.T_yaw,
        ap.K_yaw,
    )
    M = -ap.Kp_theta * (-0.1 - th_d) - ap.Kd_theta * (-0.04 - q_d) - ap.Ki_theta * it
    X = -ap.Kp_u * (0.28 - u_d) - ap.Ki_u * iu
    K = -ap.Kp_phi * 0.05 - ap.Kd_phi * 0.03
    np.testing.assert_allclose(out[:6], [X, 0, 0, K, M, N], rtol=1e-13)
    np.testing.assert_allclose(
        cs[base + Z.PSI_INT : base + Z.PSI_INT + 3],
        (ip + 0.01 * e_psi, it + 0.01 * (-0.1 - th_d), iu + 0.01 * (0.28 - u_d)),
        rtol=1e-13,
    )
    # an unactuated axis gets nothing
    P2 = gvf.pack(gvf.GvfParams(h=0.01, autopilot=ap), 1.0, [1, 0, 0, 0, 1, 1])
    autopilots.step(P2, gvf.AP_AT, gvf.R.GAMMA, before.copy(), base, eta, *refs, 0.01, out)
    assert out[3] == 0.0


def test_a_controllers_depends_join_the_loop_key():
    from vfoadr.engine import Components

    src = Components(controller="vfoadr.core.alos").sources()
    assert "def ism_heading" in src and "def table_locate" in src


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def test_path_frame_errors_are_the_rotated_offset():
    d = np.array([1.3, -0.7, 2.1])
    for pi_h, pi_v in ((0.3, 0.2), (-2.5, -0.4), (3.0, 1.0)):
        e = (_ry(pi_v).T @ _rz(pi_h).T) @ d
        np.testing.assert_allclose(alos.path_frame_errors(*d, pi_h, pi_v), e, rtol=1e-14)
    # below a level path heading north: positive z_e; right of it (east): positive y_e
    assert alos.path_frame_errors(0.0, 1.0, 2.0, 0.0, 0.0) == (0.0, 1.0, 2.0)


@pytest.mark.slow
def test_alos_step_gives_the_guidance_law_on_an_inclined_leg():
    from vfoadr.paths.twin import ParametricTwin

    a, b = np.array([0.0, 0.0, 0.0]), np.array([60.0, 40.0, -15.0])
    twin = ParametricTwin.from_waypoints([a, b])
    ap = AutopilotParams.for_vehicle(remus100())
    prm = alos.AlosParams(
        twin=twin, h=0.05, delta_h=7.0, delta_v=9.0, gamma_h=0.3, gamma_v=0.2, autopilot=ap
    )
    P = alos.pack(prm, 1.0, [1, 0, 0, 0, 1, 1])
    eta = np.array([20.0, 18.0, -2.0, 0.0, 0.05, 0.4, 1.5, 0, 0, 0, 0, 0])
    cs = np.zeros(alos.STATE.size)
    alos.init(P, eta, cs)
    cs[alos.S.BETA_HAT], cs[alos.S.ALPHA_HAT] = 0.05, -0.03
    out = np.zeros(alos.OUT.size)
    alos.step(P, 0.0, eta, np.zeros(26), cs, out)
    # independent: the foot point on the segment, the leg's angles, the rotated errors
    t = (b - a) / np.linalg.norm(b - a)
    p = eta[:3]
    s_star = (p - a) @ t
    pi_h = math.atan2(t[1], t[0])
    pi_v = math.atan2(-t[2], math.hypot(t[0], t[1]))
    e = (_ry(pi_v).T @ _rz(pi_h).T) @ (p - (a + s_star * t))
    assert abs(e[0]) < 1e-9
    psi_ref = pi_h - 0.05 - math.atan(e[1] / 7.0)
    theta_ref = pi_v - 0.03 + math.atan(e[2] / 9.0)
    beta = 0.05 + 0.05 * 0.3 * 7.0 / math.hypot(7.0, e[1]) * e[1]
    alpha = -0.03 + 0.05 * 0.2 * 9.0 / math.hypot(9.0, e[2]) * e[2]
    got = out[alos.O.ALOS : alos.O.ALOS + 9]
    want = [s_star, np.linalg.norm(p - (a + s_star * t)), *e, beta, alpha, psi_ref, theta_ref]
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(out[alos.O.E_O : alos.O.E_O + 3], [0.0, pi_v - 0.05, pi_h - 0.4])
