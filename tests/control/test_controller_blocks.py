"""``VfoAdrController.update``'s ``delivered`` and ``reach``: the loop's DELIVERED and REACH blocks
(SPEC §14.7-§14.8) through the stateful face."""

from __future__ import annotations

import numpy as np
import pytest

from remus_aware import RECOMMENDED as AWARE
from vfoadr.control import VfoAdrController
from vfoadr.core import remus_actuated
from vfoadr.errors import ParameterError
from vfoadr.scenarios import load_scenario, parse_overrides, run_scenario

#: The recommended settings (tests/remus_aware.py) on a short horizon, as overrides.
RECOMMENDED = [
    *AWARE,
    "simulation.t_final=15",
    "simulation.decimation=1",
    "metrics.windows=[[5, 10], [10, 15]]",
    "metrics.sup=[10, 15]",
]


@pytest.mark.slow
def test_the_face_fed_the_plants_blocks_gives_the_loops_commands_with_the_current():
    # the loop's compiled run is the oracle: the face, fed its logged η, ν, the plant's
    # tau_act of the step before and the plant's reach at ν, gives its commands (the current
    # on: with the plant's own τ_del nothing is estimated)
    sc = load_scenario("remus-helix", parse_overrides(RECOMMENDED))
    b = sc.build()
    ref = run_scenario(sc, built=b).result
    P, _ = remus_actuated.pack(b.vehicle)
    ctrl = VfoAdrController(b.params, b.path, b.vehicle.gamma, ref["eta"][0])
    plain = VfoAdrController(b.params, b.path, b.vehicle.gamma, ref["eta"][0])
    box = np.zeros(12)
    gap = 0.0
    for k in range(len(ref.t)):
        eta, nu = ref["eta"][k], ref["nu"][k]
        remus_actuated.reach(P, np.concatenate([eta, nu]), box)
        delivered = ref["tau_act"][k - 1] if k else None
        tau = ctrl.update(eta, float(ref.t[k]), nu, delivered=delivered, reach=box)
        np.testing.assert_allclose(tau, ref["tau"][k], rtol=1e-12, atol=1e-9)
        gap = max(gap, float(np.abs(plain.update(eta, float(ref.t[k]), nu) - tau).max()))
    assert gap > 1.0  # without the blocks the options are off: other commands


def test_blocks_off_by_default_and_checked():
    sc = load_scenario("remus-helix", parse_overrides(RECOMMENDED))
    b = sc.build()
    eta0 = np.array(b.eta0, dtype=float)
    a = VfoAdrController(b.params, b.path, b.vehicle.gamma, eta0)
    c = VfoAdrController(b.params, b.path, b.vehicle.gamma, eta0)
    d = VfoAdrController(b.params, b.path, b.vehicle.gamma, eta0)
    nu = np.array(b.nu0, dtype=float)
    for ctrl in (a, c, d):
        ctrl.update(eta0, 0.0, nu)
    eta1 = eta0 + np.array([0.0, 0.5, 0.3, 0.0, 0.05, 0.1])  # off the path: a command
    t1 = a.update(eta1, 0.02, nu)
    # an unbounded box limits nothing, bit for bit
    inf = np.r_[np.full(6, -np.inf), np.full(6, np.inf)]
    assert c.update(eta1, 0.02, nu, reach=inf).tobytes() == t1.tobytes()
    # a box clips the applied command per axis (command_limit = 1)
    tight = np.r_[np.full(6, -1.0), np.full(6, 1.0)]
    clipped = d.update(eta1, 0.02, nu, reach=tight)
    assert np.abs(t1).max() > 1.0
    np.testing.assert_array_equal(clipped, np.clip(t1, -1.0, 1.0))
    # given once, then None: the block is off again (the loop's ON flag)
    assert a.update(eta1, 0.04, nu).tobytes() == c.update(eta1, 0.04, nu).tobytes()
    with pytest.raises(ParameterError, match="reach"):
        a.update(eta0, 0.04, nu, reach=np.zeros(6))
    with pytest.raises(ParameterError, match="delivered"):
        a.update(eta0, 0.04, nu, delivered="x")


def test_the_pure_face_takes_the_blocks_as_the_stateful_one():
    from vfoadr.control import controller_step, initial_state

    sc = load_scenario("remus-helix", parse_overrides(RECOMMENDED))
    b = sc.build()
    eta0, nu = np.array(b.eta0, dtype=float), np.array(b.nu0, dtype=float)
    ctrl = VfoAdrController(b.params, b.path, b.vehicle.gamma, eta0)
    state = initial_state(eta0)
    box = np.r_[np.full(6, -5.0), np.full(6, 5.0)]
    for k, d in enumerate((None, np.full(6, 3.0), np.zeros(6))):
        eta = eta0 + k * np.array([0.0, 0.5, 0.3, 0.0, 0.05, 0.1])
        tau = ctrl.update(eta, 0.02 * k, nu, delivered=d, reach=box)
        out = controller_step(
            b.params, b.path, b.vehicle.gamma, state, eta, 0.02 * k, nu, delivered=d, reach=box
        )
        state = out.state
        assert out.tau_applied.tobytes() == tau.tobytes()
        assert np.abs(tau).max() <= 5.0
    assert np.abs(tau).max() > 1.0
