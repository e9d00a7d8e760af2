"""A second controller and a second plant, each one module, run by the unchanged loop.

``tests/contracts/`` holds a toy PD controller and a rigid body behind first-order actuators
(18 states), written only against the contracts of :mod:`vfoadr.core`. These tests run them
through the same batches, Python loop and results as VFO-ADR, with no edit of the core.
"""

import numpy as np
import pytest

from contracts.pd_controller import PdParams
from vfoadr.control import ControllerParams
from vfoadr.core._jit import JIT
from vfoadr.engine import Case, Components, run_batch
from vfoadr.errors import ParameterError
from vfoadr.paths import line
from vfoadr.simulation.metrics import Windows
from vfoadr.vehicles import paper_ellipsoid

PD = Components(controller="contracts.pd_controller")
LAGGED = Components(plant="contracts.lagged_plant")
W = Windows(averages=((0.5, 1.0),), sup=(0.5, 1.0))


@pytest.mark.slow
def test_a_second_controller_runs_in_the_unchanged_loop():
    v = paper_ellipsoid()
    p = PdParams(h=1e-3, k_p=2.0, k_d=3.0)
    eta0 = np.array([0.3, -0.2, 0.1, 0.05, 0.02, 0.1])
    case = Case(v, line(), p, eta0, t_final=1.0, windows=W, components=PD)
    fast, slow = (run_batch([case], log=True, decimation=1, engine=e) for e in ("auto", "python"))
    r = fast.results[0]
    # compiled unless the whole core runs as plain Python (VFOADR_JIT=0)
    assert fast.engines == ["fast" if JIT else "python"] and slow.engines == ["python"]
    assert "rate" in r and "eps_hat" not in r  # the controller's own log
    # the logged command is the PD law of the logged η, sample by sample
    eta = r["eta"]
    prev = np.vstack([eta[:1], eta[:-1]])
    u = v.gamma * (-p.k_p * eta - p.k_d * (eta - prev) / p.h)
    np.testing.assert_allclose(r["tau"], u, rtol=1e-12, atol=1e-15)
    # common metrics come from the common head of its output
    m = fast.metrics[0]["window_means"]["(0.5, 1]"]
    assert m["tau"] == pytest.approx(np.linalg.norm(r["tau"][501:], axis=1).mean(), rel=1e-12)
    np.testing.assert_allclose(slow.results[0]["eta"], r["eta"], rtol=0, atol=1e-12)


@pytest.mark.slow
def test_a_plant_with_actuator_states_runs_in_the_unchanged_loop():
    from vfoadr.scenarios import load_scenario

    b = load_scenario("paper-helix").build()
    args = (b.vehicle, b.path, b.params, b.eta0, b.nu0, 2.0, None, W)
    ideal = run_batch([Case(*args)], log=True).results[0]
    lagged = run_batch([Case(*args, components=LAGGED)], log=True, decimation=1).results[0]
    assert lagged.status == "completed"
    assert np.all(np.isfinite(lagged["eta"]))
    # the 0.2 s actuator lag changes the motion, but not the first sample's command
    np.testing.assert_array_equal(lagged["tau"][0], ideal["tau"][0])
    assert np.abs(lagged["eta"][-1] - ideal["eta"][-1]).max() > 1e-4
    # its own logged signal (the lag states at t_k) follows the commands with T = 0.2 s
    f, tau = lagged["f_lag"], lagged["tau"]
    np.testing.assert_array_equal(f[0], 0.0)
    assert "f_lag" not in ideal
    decay = np.exp(-(lagged.t[1] - lagged.t[0]) / 0.2)  # the command is held over each step
    np.testing.assert_allclose(f[1:], tau[:-1] + (f[:-1] - tau[:-1]) * decay, rtol=1e-9, atol=1e-9)


def test_components_are_checked_before_anything_runs():
    with pytest.raises(ParameterError, match="dotted module name"):
        Components(plant="os; rm -rf /")
    case = Case(
        paper_ellipsoid(),
        line(),
        ControllerParams(),
        np.zeros(6),
        t_final=0.1,
        components=Components(controller="contracts"),
    )
    with pytest.raises(ParameterError, match="does not meet the controller contract"):
        run_batch([case])
    case = Case(
        paper_ellipsoid(),
        line(),
        ControllerParams(),
        np.zeros(6),
        t_final=0.1,
        components=Components(sensor="contracts.no_such_module"),
    )
    with pytest.raises(ParameterError, match="cannot import"):
        run_batch([case])


@pytest.mark.slow
def test_a_sensor_with_its_own_rate_and_delay_runs_in_the_unchanged_loop():
    from contracts.held_sensor import HeldParams

    v = paper_ellipsoid()
    p = PdParams(h=1e-3, k_p=2.0, k_d=0.01)
    eta0 = np.array([0.3, -0.2, 0.1, 0.05, 0.02, 0.1])
    comp = Components(controller="contracts.pd_controller", sensor="contracts.held_sensor")
    case = Case(v, line(), p, eta0, t_final=0.2, measurement=HeldParams(5, 2), components=comp)
    r = run_batch([case], log=True, decimation=1).results[0]
    eta, tau, rate = r["eta"], r["tau"], r["rate"]
    moving = np.abs(rate).max(axis=1) > 0
    assert set(np.flatnonzero(moving)) <= set(range(0, len(r.t), 5))  # new samples every 5th
    for k in range(10, len(r.t), 5):
        held, prev = eta[k - 2], eta[k - 7]  # two steps late
        u = v.gamma * (-p.k_p * held - p.k_d * (held - prev) / p.h)
        np.testing.assert_allclose(tau[k], u, rtol=1e-12, atol=1e-15)
