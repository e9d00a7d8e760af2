"""``eso_delivered``: the ESO fed the generalised force the plant delivered (SPEC §14.7)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario

#: Weights of the fins' moments (pitch, yaw), the recommendation of docs/guide/remus.md.
MN = (0.0, 0.0, 0.0, 0.0, 1.0, 1.0)


def _runs(name, changes, t_final):
    # a REMUS scenario from its block before the actuator-aware one (the changes are from it)
    base = {"controller.preset": "remus100-legacy"} if name.startswith("remus") else {}
    b = load_scenario(name, base).build()
    cases = [
        dataclasses.replace(b.case(b.params.with_(**ch)), t_final=t_final, windows=None)
        for ch in changes
    ]
    res = run_batch(cases, log=True, decimation=1)
    assert list(res.status) == ["completed"] * len(cases)
    return b, res.results


@pytest.mark.slow
def test_rigid_body_delivers_the_command_so_the_option_changes_nothing_bit_for_bit():
    # the rigid body's actuators never saturate: delivered = commanded, every signal identical
    _, (off, on) = _runs("paper-helix", [{}, {"eso_delivered": (1.0,) * 6}], 20.0)
    assert off.signals.keys() == on.signals.keys()
    for name in off.signals:
        a, b = np.asarray(off[name]), np.asarray(on[name])
        assert a.tobytes() == b.tobytes(), name
    assert np.asarray(off.t).tobytes() == np.asarray(on.t).tobytes()


def _yaw_channel(r, bh, w):
    """The ESO's yaw channel: d̂_ψ and the true lumped disturbance of its model, from the log.

    ε_ψ = ψ̇_c − ψ̇ = [J(η)(ν_c − ν)]_ψ; its model is ε̇ = d − [J B̂ u_in]_ψ with the known input
    u_in = w τ_act + (1 − w) Γτ, so d = ε̇ + [J B̂ u_in]_ψ, ε̇ by central differences.
    """
    t = np.asarray(r.t)
    eta, nu, nuc = np.asarray(r["eta"]), np.asarray(r["nu"]), np.asarray(r["nu_c"])
    phi, th = eta[:, 3], eta[:, 4]

    def psi_dot(q, rr):
        return (np.sin(phi) * q + np.cos(phi) * rr) / np.cos(th)

    eps = psi_dot(nuc[:, 4], nuc[:, 5]) - psi_dot(nu[:, 4], nu[:, 5])
    w = np.asarray(w, dtype=float)
    u_in = w * np.asarray(r["tau_act"]) + (1.0 - w) * np.asarray(r["tau"])
    d = np.gradient(eps, t) + psi_dot(bh[4] * u_in[:, 4], bh[5] * u_in[:, 5])
    return t, np.asarray(r["d_hat"])[:, 5], d


@pytest.fixture(scope="module")
def remus_start():
    omega = (2.0,) * 3 + (8.0,) * 3
    return _runs("remus-helix", [{"omega_o": omega}, {"omega_o": omega, "eso_delivered": MN}], 10.0)


@pytest.mark.slow
def test_saturated_fins_leave_the_disturbance_estimate_bounded_and_true(remus_start):
    b, (off, on) = remus_start
    bh = np.asarray(b.params.B_hat)
    t, dh_on, d_on = _yaw_channel(on, bh, MN)
    _, dh_off, _ = _yaw_channel(off, bh, (0.0,) * 6)
    m = (t > 2.0) & (t <= 10.0)  # after the start's transient of the ESO (x̂₁(0) = −η(0))
    sat_off = (np.asarray(off["alloc"])[m, 1:3] != 0.0).any(axis=1).mean()
    sat_on = (np.asarray(on["alloc"])[m, 1:3] != 0.0).any(axis=1).mean()
    assert sat_off > 0.99  # today: the fins sit at their limits the whole window
    assert sat_on > 0.05  # the option's run saturates too: a saturated step, not a trivial one
    # today's estimate books the moment the fins cannot give as disturbance and grows
    assert np.max(np.abs(dh_off[m])) > 8.0
    # the option's stays bounded, an order of magnitude below
    assert np.max(np.abs(dh_on[m])) < 2.0
    # and matches the true lumped disturbance of its model (known input: the logged tau_act)
    # within 0.3 rad/s² rms, against a scale of 10 rad/s² of today's
    assert np.sqrt(np.mean((dh_on[m] - d_on[m]) ** 2)) < 0.3


@pytest.mark.slow
def test_zero_weights_are_off_bit_for_bit_on_the_actuated_plant(remus_start):
    _, (off, _) = remus_start
    ch = {"omega_o": (2.0,) * 3 + (8.0,) * 3, "eso_delivered": 0.0}
    _, (zero,) = _runs("remus-helix", [ch], 10.0)
    for name in ("d_hat", "eps_hat", "tau", "eta"):
        assert np.asarray(zero[name]).tobytes() == np.asarray(off[name]).tobytes(), name
