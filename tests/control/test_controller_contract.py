"""``VfoAdrController.update`` refuses contradictions and a refused call changes nothing.

Each refusal is a :class:`ParameterError` naming the argument; after it (and after a step
whose output is not finite) the controller continues exactly as a twin that never saw the
failed call.
"""

from __future__ import annotations

import numpy as np
import pytest

from vfoadr.control.controller import VfoAdrController, controller_step, initial_state
from vfoadr.errors import DivergenceError, ParameterError
from vfoadr.scenarios import load_scenario


@pytest.fixture(scope="module")
def built():
    return load_scenario("paper-helix").build()


def _pair(b):
    eta0 = np.array(b.eta0, dtype=float)
    a = VfoAdrController(b.params, b.path, b.vehicle.gamma, eta0)
    twin = VfoAdrController(b.params, b.path, b.vehicle.gamma, eta0)
    return a, twin, eta0


def _same(a, twin):
    assert a.state.array.tobytes() == twin.state.array.tobytes()
    assert a.last.tau_applied.tobytes() == twin.last.tau_applied.tobytes()
    assert a.t == twin.t


BAD_ETA = [
    (["1", "2", "3", "4", "5", "6"], "numbers \\(real"),  # strings numpy would convert
    ([True] * 6, "numbers \\(real"),
    ([1 + 0j] * 6, "numbers \\(real"),
    ([[0.0] * 6], "shape"),
    (np.zeros(5), "shape"),
    ([0, 0, 0, np.nan, 0, 0], "finite"),
    ([0, 0, np.inf, 0, 0, 0], "finite"),
    (None, "numbers \\(real"),
]


@pytest.mark.parametrize(("bad", "what"), BAD_ETA)
def test_a_bad_measurement_is_refused_by_name_and_changes_nothing(built, bad, what):
    a, twin, eta0 = _pair(built)
    for c in (a, twin):
        c.update(eta0, 0.0)
    eta1 = eta0 + np.array([0.0, 0.5, 0.3, 0.0, 0.05, 0.1])
    with pytest.raises(ParameterError, match=f"^eta: .*{what}"):
        a.update(bad, 0.01)
    _same(a, twin)
    assert a.update(eta1, 0.01).tobytes() == twin.update(eta1, 0.01).tobytes()


@pytest.mark.parametrize(
    ("t", "what"),
    [
        (float("nan"), "finite"),
        (float("inf"), "finite"),
        ("0.02", "real number"),
        (True, "real number"),
        (None, "real number"),
        (0.01, "later than the previous"),  # the same time again
        (0.0, "later than the previous"),  # backwards
    ],
)
def test_a_time_not_after_the_previous_is_refused_and_changes_nothing(built, t, what):
    a, twin, eta0 = _pair(built)
    for c in (a, twin):
        c.update(eta0, 0.0)
        c.update(eta0, 0.01)
    with pytest.raises(ParameterError, match=f"^t: .*{what}"):
        a.update(eta0, t)
    _same(a, twin)
    assert a.update(eta0, 0.02).tobytes() == twin.update(eta0, 0.02).tobytes()


def test_numpy_scalars_and_integers_are_times(built):
    a, _, eta0 = _pair(built)
    a.update(eta0, 0)
    a.update(eta0, np.float64(0.01))
    a.update(list(eta0), np.int64(1))
    assert a.t == 1.0


def test_blocks_refused_by_name_reach_may_hold_inf(built):
    a, twin, eta0 = _pair(built)
    for c in (a, twin):
        c.update(eta0, 0.0)
    with pytest.raises(ParameterError, match=r"^delivered: .*finite"):
        a.update(eta0, 0.01, delivered=[np.nan] * 6)
    with pytest.raises(ParameterError, match=r"^reach: .*no NaN"):
        a.update(eta0, 0.01, reach=[np.nan] * 12)
    with pytest.raises(ParameterError, match=r"^nu: .*\(real"):
        a.update(eta0, 0.01, nu=["x"] * 6)
    _same(a, twin)
    box = np.r_[np.full(6, -np.inf), np.full(6, np.inf)]
    assert a.update(eta0, 0.01, reach=box).tobytes() == twin.update(eta0, 0.01).tobytes()


def test_a_failed_step_leaves_the_controller_as_it_was(built, monkeypatch):
    # a step whose output is not finite: the compiled step has written the state in place by
    # then; the controller puts it back, so the next call continues from the last good one
    a, twin, eta0 = _pair(built)
    for c in (a, twin):
        c.update(eta0, 0.0)
    real = a._update

    def poisoned(P, t, e, pe, cs, out):
        real(P, t, e, pe, cs, out)
        cs[:] = np.nan
        out[:] = np.nan
        return 99  # not STATUS_OK

    monkeypatch.setattr(a, "_update", poisoned)
    with pytest.raises(DivergenceError):
        a.update(eta0, 0.01)
    monkeypatch.setattr(a, "_update", real)
    _same(a, twin)
    assert a.update(eta0, 0.01).tobytes() == twin.update(eta0, 0.01).tobytes()


def test_the_pure_step_refuses_the_same_contradictions(built):
    b = built
    st = initial_state(b.eta0)
    with pytest.raises(ParameterError, match=r"^eta_meas: .*finite"):
        controller_step(b.params, b.path, b.vehicle.gamma, st, [np.nan] * 6, 0.0)
    with pytest.raises(ParameterError, match=r"^eta_meas: .*shape"):
        controller_step(b.params, b.path, b.vehicle.gamma, st, [0.0] * 5, 0.0)
    with pytest.raises(ParameterError, match=r"^t: .*finite"):
        controller_step(b.params, b.path, b.vehicle.gamma, st, b.eta0, float("nan"))
