"""REMUS 100 with propeller and fins (``remus100-actuated``, :mod:`vfoadr.core.remus_actuated`).

The oracle below is an independent numpy transcription of the actuator terms of Fossen's
``remus100.py`` (PythonVehicleSimulator, file revision 7e1db8e): propeller thrust and torque,
fin lift and drag, the generalised force τ, the zeroed added-mass Coriolis entries and the
first-order actuator lags, with saturation of the actual states. The hull is the tests' frozen
numpy rigid body (``tests/oracle/plant.py``); nothing of :mod:`vfoadr.core` is used by it.
"""

import math

import numpy as np
import pytest

from oracle.plant import m2c, vehicle_dynamics
from vfoadr.core import remus_actuated as ra
from vfoadr.geometry import eta_dot
from vfoadr.vehicles import b_hat_of, get_vehicle, remus100, remus100_actuated

RHO = 1026.0
D_PROP = 0.14
DEG = math.pi / 180


def fossen_tau(nu, nu_r, n_rpm, delta_r, delta_s, delta_max=15 * DEG, n_max=1525.0):
    """τ of remus100.py ``dynamics`` for the actual actuator states (saturated as there)."""
    if abs(delta_r) >= delta_max:
        delta_r = np.sign(delta_r) * delta_max
    if abs(delta_s) >= delta_max:
        delta_s = np.sign(delta_s) * delta_max
    if abs(n_rpm) >= n_max:
        n_rpm = np.sign(n_rpm) * n_max
    t_prop = 0.1
    n_rps = n_rpm / 60
    U = math.sqrt(nu[0] ** 2 + nu[1] ** 2 + nu[2] ** 2)
    Va = 0.944 * U
    Ja_max = 0.6632
    KT_0, KQ_0, KT_max, KQ_max = 0.4566, 0.0700, 0.1798, 0.0312
    if n_rps > 0:
        X_prop = (
            RHO
            * D_PROP**4
            * (KT_0 * abs(n_rps) * n_rps + (KT_max - KT_0) / Ja_max * (Va / D_PROP) * abs(n_rps))
        )
        K_prop = (
            RHO
            * D_PROP**5
            * (KQ_0 * abs(n_rps) * n_rps + (KQ_max - KQ_0) / Ja_max * (Va / D_PROP) * abs(n_rps))
        )
    else:
        X_prop = RHO * D_PROP**4 * KT_0 * abs(n_rps) * n_rps
        K_prop = RHO * D_PROP**5 * KQ_0 * abs(n_rps) * n_rps
    S_fin = 0.00665
    A_r = A_s = 2 * S_fin
    CL_delta_r, CL_delta_s = 0.5, 0.7
    x_r = x_s = -0.8
    U_rh = math.sqrt(nu_r[0] ** 2 + nu_r[1] ** 2)
    U_rv = math.sqrt(nu_r[0] ** 2 + nu_r[2] ** 2)
    X_r = -0.5 * RHO * U_rh**2 * A_r * CL_delta_r * delta_r**2
    X_s = -0.5 * RHO * U_rv**2 * A_s * CL_delta_s * delta_s**2
    Y_r = -0.5 * RHO * U_rh**2 * A_r * CL_delta_r * delta_r
    Z_s = -0.5 * RHO * U_rv**2 * A_s * CL_delta_s * delta_s
    return np.array(
        [(1 - t_prop) * X_prop + X_r + X_s, Y_r, Z_s, K_prop / 10, -1 * x_s * Z_s, x_r * Y_r]
    )


def zeroed_coriolis(M_A, nu_r):
    """The part of C_A(ν_r) ν_r that remus100.py removes (its CA[i][j] = 0 lines)."""
    CA = m2c(M_A, nu_r)
    keep = np.zeros((6, 6))
    for i, j in ((4, 0), (0, 4), (4, 2), (2, 4), (5, 0), (0, 5), (5, 1), (1, 5)):
        keep[i, j] = CA[i, j]
    return keep @ nu_r


def oracle_rhs(x, setpoints, v):
    """ẋ of [η, ν, n, δ_r, δ_s] in calm water: Fossen's actuators on the oracle hull (Γ = I)."""
    eta, nu = x[:6], x[6:12]
    hull = v.with_(gamma=np.ones(6))
    tau = fossen_tau(nu, nu, x[12], x[13], x[14]) + zeroed_coriolis(v.M_A, nu)
    out = np.empty(15)
    out[:6] = eta_dot(eta, nu)
    out[6:12] = vehicle_dynamics(0.0, eta, nu, tau, hull)
    out[12] = (setpoints[0] - x[12]) / 1.0
    out[13] = (setpoints[1] - x[13]) / 0.1
    out[14] = (setpoints[2] - x[14]) / 0.1
    return out


def rk4(f, x, h, n):
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def plant_rhs(v, env=None, t_final=0.0):
    P, grid = ra.pack(v, env, 0.05, t_final)
    work = np.empty(5 * ra.NX)

    def f(x, ua, t=0.0):
        d = np.empty(ra.NX)
        ra.rhs(P, grid, t, x, 0, ua, d, 0, work)
        return d

    return P, grid, f


@pytest.mark.slow
@pytest.mark.parametrize(
    ("n", "dr", "ds"),
    [(1525.0, 5 * DEG, 0.0), (1300.0, 0.0, -5 * DEG), (1000.0, -10 * DEG, 8 * DEG)],
)
def test_open_loop_steady_motion_matches_fossens_model(n, dr, ds):
    v = remus100_actuated()
    _, _, f = plant_rhs(v)
    ua = np.array([n, dr, ds])
    x0 = np.zeros(15)
    x0[6] = 1.0
    x0[12] = n
    h, steps = 0.05, 1200  # 60 s: steady
    x = rk4(lambda x: f(x, ua), x0, h, steps)
    xo = rk4(lambda x: oracle_rhs(x, ua, v), x0, h, steps)
    # steady surge speed, turn rate, pitch and the whole state agree with Fossen's terms
    assert x[6] == pytest.approx(xo[6], rel=1e-9)
    assert x[11] == pytest.approx(xo[11], rel=1e-8, abs=1e-12)
    assert x[10] == pytest.approx(xo[10], abs=1e-10)
    np.testing.assert_allclose(
        x[[3, 4, 6, 7, 8, 9, 10, 11]], xo[[3, 4, 6, 7, 8, 9, 10, 11]], rtol=1e-8, atol=1e-10
    )
    # and it is steady: the derivative of ν has vanished
    assert np.abs(f(x, ua)[6:12]).max() < 1e-6
    if dr:
        assert np.sign(x[11]) == np.sign(dr)  # positive rudder, positive yaw rate (Fossen)
    if ds:
        assert np.sign(x[4]) == -np.sign(ds)  # positive stern plane, nose down


def test_full_rpm_gives_about_2_5_m_per_s_in_calm_water():
    v = remus100_actuated()
    _, _, f = plant_rhs(v)
    ua = np.array([1525.0, 0.0, 0.0])
    x0 = np.zeros(15)
    x = rk4(lambda x: f(x, ua), x0, 0.05, 2400)
    assert x[6] == pytest.approx(2.5, rel=0.03)  # 2.554 m/s (PVS: 2.554; its docstring: 2.5)
    assert abs(x[3]) == pytest.approx(1.0 * DEG, rel=0.1)  # the propeller torque heels ≈ 1°


def _flow_states(rng, n_states):
    for _ in range(n_states):
        x = np.zeros(15)
        x[3:6] = rng.uniform(-0.1, 0.1, 3)
        x[6] = rng.uniform(1.0, 2.5)
        x[7:9] = rng.uniform(-0.1, 0.1, 2)
        x[9:12] = rng.uniform(-0.05, 0.05, 3)
        yield x


def test_allocation_produces_the_commanded_forces_inside_the_envelope():
    from vfoadr.environment import ConstantCurrent, Environment

    rng = np.random.default_rng(3)
    v = remus100_actuated()
    env = Environment(current=ConstantCurrent(np.array([0.2, -0.1, 0.05])))
    P, grid = ra.pack(v, env, 0.05, 1.0)
    ua, lg = np.zeros(ra.NA), np.zeros(ra.LOGGED)
    checked = 0
    for x in _flow_states(rng, 40):
        # ν_r as the oracle forms it: ν − Rᵀ V_c
        from vfoadr.geometry import R as rot

        nu_r = x[6:12].copy()
        nu_r[:3] -= rot(*x[3:6]).T @ env.current(0.0)[0]
        U2h, U2v = nu_r[0] ** 2 + nu_r[1] ** 2, nu_r[0] ** 2 + nu_r[2] ** 2
        n_lim = 0.8 * 0.5 * RHO * 2 * 0.00665 * 0.8 * 15 * DEG
        N_c = rng.uniform(-1, 1) * n_lim * 0.5 * U2h
        M_c = rng.uniform(-1, 1) * n_lim * 0.7 * U2v
        X_c = rng.uniform(-2.0, 30.0)
        u = np.zeros(40)
        u[0], u[4], u[5] = X_c, M_c, N_c
        ra.command(P, grid, 0.0, x, u, ua, lg)
        if abs(ua[0]) >= 1525.0:
            continue
        tau = fossen_tau(x[6:12], nu_r, ua[0], ua[1], ua[2])
        assert tau[0] == pytest.approx(X_c, abs=1e-9)
        assert tau[4] == pytest.approx(M_c, abs=1e-9)
        assert tau[5] == pytest.approx(N_c, abs=1e-9)
        assert not lg[17:21].any()  # nothing saturated, nothing dropped
        checked += 1
    assert checked >= 30


def test_allocation_saturates_and_drops_what_it_cannot_produce_and_logs_it():
    v = remus100_actuated()
    P, grid = ra.pack(v, None, 0.05, 1.0)
    ua, lg = np.zeros(ra.NA), np.zeros(ra.LOGGED)
    x = np.zeros(15)
    x[6] = 1.5
    u = np.zeros(40)
    u[0], u[3], u[4], u[5] = 500.0, 0.3, -20.0, 20.0  # far beyond 1.5 m/s authority; roll
    ra.command(P, grid, 0.0, x, u, ua, lg)
    names = [s[0] for s in ra.SIGNALS]
    assert names == [
        "actuators",
        "setpoints",
        "requested",
        "tau_act",
        "crab",
        "alloc",
        "tau_dropped",
    ]
    assert ua[0] == 1525.0 and ua[1] == pytest.approx(15 * DEG) and ua[2] == pytest.approx(15 * DEG)
    assert lg[6] > 1525.0 and lg[7] > 15 * DEG and lg[8] > 15 * DEG  # requested beyond limits
    np.testing.assert_array_equal(lg[17:21], [1.0, 1.0, 1.0, 1.0])
    np.testing.assert_array_equal(lg[21:24], [0.0, 0.0, 0.3])  # the roll request, dropped
    # at rest the fins have no authority at all: any moment request saturates
    x[6] = 0.0
    u[3] = 0.0
    ra.command(P, grid, 0.0, x, u, ua, lg)
    assert abs(ua[1]) == pytest.approx(15 * DEG) and lg[18] == 1.0 and lg[20] == 0.0


def test_yaw_damping_at_rest_and_roll_pitch_frequencies():
    v = remus100_actuated()
    assert v.D_l[5, 5] == pytest.approx(v.M[5, 5]) and v.D_l[5, 5] == pytest.approx(7.454, abs=1e-3)
    # the ideal-τ built-in has the same hull (the 5 s of an older revision is an option)
    np.testing.assert_array_equal(remus100().D_l, v.D_l)
    assert remus100(yaw_time_constant=5.0).D_l[5, 5] == pytest.approx(7.454 / 5, abs=1e-3)
    # the modes of the plant at rest: |λ| of roll and pitch, the yaw pole −1/T_yaw
    _, _, f = plant_rhs(v)
    x0, ua = np.zeros(15), np.zeros(3)
    J = np.empty((15, 15))
    for i in range(15):
        e = np.zeros(15)
        e[i] = 1e-6
        J[:, i] = (f(x0 + e, ua) - f(x0 - e, ua)) / 2e-6
    # restoring stiffness the plant applies, M ∂ν̇/∂(φ, θ), over Fossen's M₄₄, M₅₅:
    # ω = √(W·BG / M_ii) (remus100.py's w_roll, w_pitch)
    stiff = -(v.M @ J[6:12, 3:5])
    w_roll = math.sqrt(stiff[3, 0] / v.M[3, 3])
    w_pitch = math.sqrt(stiff[4, 1] / v.M[4, 4])
    assert w_roll == pytest.approx(6.21, abs=5e-3)
    assert w_pitch == pytest.approx(0.903, abs=5e-4)
    assert stiff[3, 0] == pytest.approx(v.W * 0.02, rel=1e-6)
    # yaw alone: ṙ = −(D₆₆ / M₆₆) r, the 1-s time constant
    assert (v.M @ J[6:12, 11])[5] / v.M[5, 5] == pytest.approx(-1.0, rel=1e-4)


def test_the_controller_gets_gamma_without_roll_and_b_hat_from_the_inertia():
    v = get_vehicle("remus100-actuated")
    np.testing.assert_array_equal(v.gamma, [1, 0, 0, 0, 1, 1])
    assert v.plant_module == "vfoadr.core.remus_actuated"
    np.testing.assert_allclose(b_hat_of(v) * np.diag(v.M), 1.0)
    # scaling keeps the actuators; a MSS-like 20° limit is an option
    assert v.with_(W=v.W).actuators == v.actuators
    assert remus100_actuated(delta_max=20 * DEG).actuators.delta_max == pytest.approx(20 * DEG)
