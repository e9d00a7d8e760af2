import math

import numpy as np
import pytest

from oracle.adr import adr_law
from oracle.eso import eso_derivative
from oracle.scaling import scale_command
from oracle.schedule import schedule
from vfoadr.control import (
    CommandScaling,
    ControllerParams,
    DeltaSchedule,
    VfoAdrController,
    controller_step,
    eso_gains,
    initial_state,
)
from vfoadr.errors import ParameterError
from vfoadr.geometry import J_inv
from vfoadr.paths import helix
from vfoadr.vehicles import paper_ellipsoid

ETA0 = np.array([1.0, 2.0, 0.5, math.pi / 6, -math.pi / 3, math.pi / 4])


def test_eso_tracks_double_integrator_with_unknown_constant_input():
    # ÿ = d − u with d unknown; the ESO must give x̂₂ → ẏ and x̂₃ → d, poles at −ω_o.
    w, h = 40.0, 1e-3
    gains = eso_gains(np.full(6, w))
    d = np.array([0.5, -1.0, 2.0, 0.1, -0.2, 0.3])
    u = np.array([0.2, 0.0, -0.5, 0.0, 0.1, 0.0])
    y, ydot = np.zeros(6), np.array([0.1, 0, 0, 0, 0, -0.1])
    x = np.zeros((6, 3))
    n_settle = round(15.0 / w / h)  # triple pole: ~15/ω_o to settle to 1e-3 of the error
    for k in range(n_settle + 200):
        xd = eso_derivative(x, y, u, gains)
        x = x + h * xd
        # exact double integrator over one step
        y = y + h * ydot + 0.5 * h * h * (d - u)
        ydot = ydot + h * (d - u)
        if k == 5:
            early = np.abs(x[:, 2] - d).max()
    np.testing.assert_allclose(x[:, 2], d, atol=2e-3 * np.abs(d).max())
    # explicit Euler lags a ramp by about h/2: allow one step of the ramp's slope
    np.testing.assert_allclose(x[:, 1], ydot, atol=h * np.abs(d - u).max())
    assert early > 0.1  # it did have to converge


def test_eso_error_dynamics_have_triple_pole_at_minus_omega():
    w = 7.0
    l1, l2, l3 = eso_gains(np.full(6, w))[0]
    A = np.array([[-l1, 1, 0], [-l2, 0, 1], [-l3, 0, 0]])
    np.testing.assert_allclose(np.linalg.eigvals(A), -w, atol=1e-3 * w)
    np.testing.assert_allclose(np.poly(A), np.poly([-w, -w, -w]), rtol=1e-12)


def test_adr_law_matches_paper_eq_28_form():
    rng = np.random.default_rng(0)
    eta = np.array([0, 0, 0, 0.2, -0.4, 1.0])
    eps, d = rng.normal(size=6), rng.normal(size=6)
    K = np.array([6, 6, 6, 15, 15, 15.0])
    B = np.array([2.5, 0.75, 0.75, 0.3, 0.3, 0.3])
    from vfoadr.geometry import J

    Jm, Ji = J(eta), J_inv(eta)
    K_eta = Jm @ np.diag(K) @ Ji
    ref = np.diag(1 / B) @ Ji @ (d + K_eta @ eps)
    np.testing.assert_allclose(adr_law(eps, d, Ji, K, B), ref, atol=1e-12)


def test_schedule_ramp():
    s = DeltaSchedule(0.8, 1.0, 50.0, 3.0)
    assert schedule(s, 50.0) == (0.0, 0.0)
    dp, _do = schedule(s, 53.0)
    assert dp == pytest.approx(0.8 * (1 - 2 * math.exp(-1)))
    assert schedule(s, 200.0)[1] == pytest.approx(1.0)
    # unit-step response of 1/(9s² + 6s + 1): check the ODE 9ÿ + 6ẏ + y = 1 numerically
    t, e = 55.0, 1e-3
    y = [schedule(s, t - e)[1], schedule(s, t)[1], schedule(s, t + e)[1]]
    ydd = (y[2] - 2 * y[1] + y[0]) / e**2
    yd = (y[2] - y[0]) / (2 * e)
    assert 9 * ydd + 6 * yd + y[1] == pytest.approx(1.0, abs=1e-5)


def test_scaling_keeps_direction_and_respects_limits():
    cfg = CommandScaling((0.3, 1.0, 1.0), (0.2, 0.5, 0.5), 0.05)
    nu = np.array([0.6, -0.5, 0.2])
    scaled, dot_f, s = scale_command(nu, nu, np.zeros(3), True, 1e-3, cfg)
    assert s == pytest.approx(2.0)
    np.testing.assert_allclose(scaled, nu / 2)
    np.testing.assert_array_equal(dot_f, 0)
    # a jump: filter updated first, then s from the updated derivative
    nu2 = np.array([0.1, 0.0, 0.0])
    prev = np.array([0.0, 0.0, 0.0])
    scaled, dot_f, s = scale_command(nu2, prev, np.zeros(3), False, 1e-3, cfg)
    assert dot_f[0] == pytest.approx((1e-3 / 0.05) * (0.1 / 1e-3))
    assert s == pytest.approx(math.sqrt(dot_f[0] / 0.2))
    vel_only = CommandScaling((0.3, 1.0, 1.0), None, 0.05)
    assert scale_command(nu2, prev, np.zeros(3), False, 1e-3, vel_only)[2] == 1.0


def test_stateful_face_equals_pure_step():
    params = ControllerParams(h=2e-3)
    path = helix()
    gamma = paper_ellipsoid().gamma
    ctrl = VfoAdrController(params, path, gamma, ETA0)
    state = initial_state(ETA0)
    rng = np.random.default_rng(1)
    eta = ETA0.copy()
    for k in range(600):
        t = k * params.h
        eta = eta + rng.normal(scale=1e-3, size=6)
        tau_obj = ctrl.update(eta, t)
        out = controller_step(params, path, gamma, state, eta, t)
        state = out.state
        np.testing.assert_array_equal(tau_obj, out.tau_applied)
    assert np.abs(out.tau_applied).max() > 0


def test_off_window_zeroes_only_applied_input():
    params = ControllerParams()
    out = controller_step(params, helix(), np.ones(6), initial_state(ETA0), ETA0, 0.0)
    np.testing.assert_array_equal(out.tau_applied, 0)
    # the ESO and η_c still advance
    assert not np.array_equal(out.state.x_hat, initial_state(ETA0).x_hat)
    assert not np.array_equal(out.state.eta_c, ETA0)
    on = controller_step(params, helix(), np.ones(6), out.state, ETA0, 1.0)
    np.testing.assert_array_equal(on.tau_applied, on.diagnostics.tau)


def test_wrapped_yaw_measurement_is_unwrapped():
    params = ControllerParams()
    path = helix()
    g = np.ones(6)
    eta = ETA0.copy()
    eta[5] = math.pi - 0.01
    s_a = initial_state(eta)
    s_b = initial_state(eta)
    a = controller_step(params, path, g, s_a, eta, 0.0)
    wrapped, cont = eta.copy(), eta.copy()
    cont[5] = math.pi + 0.01
    wrapped[5] = -math.pi + 0.01
    a2 = controller_step(params, path, g, a.state, cont, params.h)
    b = controller_step(params, path, g, s_b, eta, 0.0)
    b2 = controller_step(params, path, g, b.state, wrapped, params.h)
    np.testing.assert_allclose(a2.nu_c, b2.nu_c, atol=1e-12)
    assert b2.diagnostics.eta[5] == pytest.approx(math.pi + 0.01)


def test_remark8_freeze_holds_previous_auxiliary_orientation():
    # A vertical path tangent at the vehicle makes ĥ*_xy vanish: the freeze must hold.
    class Vertical:
        sigma = 1.0
        name = "vertical"

        calls = 0

        def evaluate(self, p):
            # tilted on the first call (a freeze needs a previous value), vertical afterwards
            tilt = 0.5 if self.calls == 0 else 0.0
            self.calls += 1
            s = np.array([p[0], p[1]])
            g = np.array([[1.0, 0, tilt], [0, 1.0, 0]])
            return s, g, np.zeros((2, 3, 3))

    params = ControllerParams()
    st = initial_state(np.zeros(6))
    path = Vertical()
    first = controller_step(params, path, np.ones(6), st, np.zeros(6), 0.0)
    assert not first.diagnostics.frozen  # the first call computes normally
    second = controller_step(params, path, np.ones(6), first.state, np.zeros(6), 1e-3)
    assert second.diagnostics.frozen
    assert second.state.psi_a == first.state.psi_a
    assert second.state.theta_a == first.state.theta_a


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"omega_o": 1500.0}, "omega_o[0]"),
        ({"k_p": -1.0}, "k_p"),
        ({"K": [6, 6, 6, 15, 0, 15]}, "K[4]"),
        ({"B_hat": [1, 2]}, "B_hat"),
        ({"xi_d": 0.5}, "xi_d"),
        ({"h": 0.0}, "h"),
        ({"eps_freeze": -1.0}, "eps_freeze"),
        ({"t_off": float("nan")}, "t_off"),
        ({"u_d": float("inf")}, "u_d"),
    ],
)
def test_bad_controller_parameters(kw, field):
    with pytest.raises(ParameterError) as info:
        ControllerParams(**kw)
    assert info.value.name == field
    if field.startswith("omega_o"):
        assert "ω_o·h" in str(info.value) and "< 1" in str(info.value)


@pytest.mark.parametrize(
    ("key", "value"),
    [("k_p", -1.0), ("eps_freeze", -1.0), ("K", [6, 6, 6, 15, 0, 15]), ("xi_d", 0.5)],
)
def test_python_and_scenario_files_give_the_same_message(key, value):
    # one declaration, one check: the constructor and the TOML schema say the same thing
    from vfoadr.errors import ScenarioError
    from vfoadr.scenarios import load_scenario

    with pytest.raises(ParameterError) as py_err:
        ControllerParams(**{key: value})
    with pytest.raises(ScenarioError) as file_err:
        load_scenario("paper-helix", {f"controller.{key}": value})
    problem = py_err.value.problem
    assert problem in str(file_err.value), (problem, str(file_err.value))


def test_row_sections_hold_the_declared_values():
    from vfoadr.core.vfo_adr_params import ROW, pack_params

    p = ControllerParams(
        K=(1, 2, 3, 4, 5, 6),
        k_theta=3.5,
        schedule=DeltaSchedule(0.5, 0.25, float("inf"), 2.0),
        scaling=CommandScaling((0.1, 0.2, 0.3), None, 0.07),
    )
    row = pack_params(p, -1.0, np.ones(6))
    np.testing.assert_array_equal(row[ROW.slice("K")], [1, 2, 3, 4, 5, 6])
    assert row[ROW.at.K_THETA] == 3.5 and row[ROW.at.DELTA_O] == 0.25
    assert row[ROW.at.T_SWITCH] == 1e300  # inf kept finite, compares the same
    assert row[ROW.at.SCALING_ON] == 1.0 and row[ROW.at.A_MAX_ON] == 0.0
    assert row[ROW.at.T_F] == 0.07 and row[ROW.at.SIGMA] == -1.0
    np.testing.assert_allclose(row[ROW.slice("L3")], 80.0**3)
    off = pack_params(ControllerParams(), 1.0, np.ones(6))
    assert off[ROW.at.SCALING_ON] == 0.0


def test_schema_keys_are_the_declared_fields():
    import dataclasses

    from vfoadr.scenarios.schema import ControllerSpec

    declared = {f.name for f in dataclasses.fields(ControllerParams) if f.init} - {"h"}
    # and the table's own key: the named block it starts from (vfoadr.scenarios.presets)
    assert set(ControllerSpec.model_fields) == declared | {"preset"}
