"""``vfoadr node`` / ``vfoadr sil`` start where ``vfoadr run`` starts, on every built-in scenario.

The node's warm-up evaluates the controller at the scenario's start pose (where the run first
evaluates it), never at a made-up one (η = 0 is the centre of ``circle-synthetic``, where the
path has no tangent). Over the list of built-ins: the node prepares, its first answers in
lock-step with the simulated vehicle (what ``vfoadr sil`` runs) give the in-process run (for
the actuated REMUS too: the vehicle is stepped with its own plant and allocation), and
``vfoadr node NAME`` comes up and exits cleanly. A scenario with a navigation filter is a vehicle
with its own navigation: the simulated vehicle sends the filter's estimate, as the in-process
controller reads it.
"""

from __future__ import annotations

import numpy as np
import pytest

from vfoadr.robot.node import ControllerNode
from vfoadr.robot.sim_node import SimVehicle
from vfoadr.scenarios import builtin_scenarios, load_scenario, parse_overrides, run_scenario

STEPS = 20


#: Scenarios whose own controller block (remus100-aware: eso_delivered, command_limit) takes the
#: node's actuator model in MSS's 0.5 m/s current, which the node does not know: its delivered
#: force is then an estimate (SPEC §14.9; measured 5.6e-4 and 8.1e-4 m in η over the 20 steps).
#: The lock-step premise is checked exactly on their block without those options.
#: The sea scenarios' velocity-aided observer reads the measured acceleration, which the node's
#: Odometry input does not carry, and the node's actuator model does not know the sea (measured
#: 4.4e-4 and 4.0e-4 m); their exact check also sets the paper's observer.
ESTIMATED = {
    "remus-waypoints": 1e-2,
    "remus-waypoints-nav": 1e-2,
    "remus-helix-waves": 1e-3,
    "remus-helix-waves-nav": 1e-3,
}
EXACT = {
    "remus-helix-waves": ["controller.observer=0", "controller.accel_bandwidth=0"],
    "remus-helix-waves-nav": ["controller.observer=0", "controller.accel_bandwidth=0"],
}


def _short(name, extra=()):
    h = load_scenario(name).build().params.h
    T = STEPS * h
    sets = [f"simulation.t_final={T!r}", "simulation.decimation=1", *extra]
    sets += [f"metrics.windows=[[0.0, {T / 2!r}], [{T / 2!r}, {T!r}]]", f"metrics.sup=[0.0, {T!r}]"]
    return load_scenario(name, parse_overrides(sets))


def _lockstep(sc):
    b = sc.build()
    node = ControllerNode.from_built(b)
    sim = SimVehicle(b)
    while not sim.done:
        sim.apply(node.on_sample(sim.measure()).tau)
    return sim.result(), run_scenario(sc, built=b).result


@pytest.mark.slow
@pytest.mark.parametrize("name", builtin_scenarios())
def test_the_node_starts_where_run_starts(name):
    if name in ESTIMATED:
        got, ref = _lockstep(_short(name))
        assert np.abs(got["eta"] - ref["eta"]).max() < ESTIMATED[name]
    exact = ["controller.preset=remus100-legacy", *EXACT.get(name, [])]
    sc = _short(name, exact if name in ESTIMATED else [])
    b = sc.build()
    node = ControllerNode.from_built(b)
    assert node.start_eta is not None and np.array_equal(node.start_eta, b.eta0)
    node.prepare()  # refused circle-synthetic before: evaluated at η = 0
    sim = SimVehicle(b)  # the sim-node's vehicle (remus: the actuated plant, allocation included)
    while not sim.done:
        cmd = node.on_sample(sim.measure())
        assert cmd is not None and cmd.status == "ok", name
        sim.apply(cmd.tau)
    got = sim.result()
    ref = run_scenario(sc, built=b).result
    assert np.array_equal(got.t, ref.t)
    # lock-step node and vehicle are the in-process run (SIL's premise), on every built-in
    np.testing.assert_allclose(got["eta"], ref["eta"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got["tau"], ref["tau"], rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", builtin_scenarios())
def test_vfoadr_node_accepts_every_builtin_scenario(name, capsys):
    pytest.importorskip("cyclonedds")
    from _procs import domain

    from vfoadr.cli import main

    rc = main(["node", name, "--duration", "0.1", "--domain", str(domain())])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "ready" in err
