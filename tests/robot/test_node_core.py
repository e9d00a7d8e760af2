"""The transport-free controller node: the simulation's numbers, and its rules for bad samples.

Rejections (non-finite numbers), duplicates, out-of-order stamps and the timeout are driven with
a fake clock, so nothing here waits.
"""

from __future__ import annotations

import itertools
import logging

import numpy as np
import pytest

from remus_aware import RECOMMENDED
from vfoadr.errors import ParameterError
from vfoadr.robot.node import ControllerNode, Sample
from vfoadr.robot.sim_node import SimVehicle
from vfoadr.scenarios import load_scenario, parse_overrides, run_scenario

SETS = ["simulation.t_final=1.5", "simulation.decimation=1"]


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture(scope="module")
def scenario():
    sc = load_scenario("paper-helix", parse_overrides(SETS))
    return sc, sc.build()


def test_node_and_sim_vehicle_in_lockstep_reproduce_the_in_process_run(scenario):
    sc, b = scenario
    ref = run_scenario(sc, built=b).result
    node = ControllerNode.from_built(b)
    sim = SimVehicle(b)
    statuses = set()
    while not sim.done:
        cmd = node.on_sample(sim.measure())
        statuses.add(cmd.status)
        sim.apply(cmd.tau)
    res = sim.result()
    assert statuses == {"ok"} and res.status == "completed"
    assert np.array_equal(res.t, ref.t)
    # same compiled step and plant: only t = stamp / 1e9 vs k h may differ by an ulp
    assert np.allclose(res["eta"], ref["eta"], rtol=0, atol=1e-12)
    assert np.allclose(res["tau"], ref["tau"], rtol=0, atol=1e-9)
    assert np.allclose(res["nu"], ref["nu"], rtol=0, atol=1e-12)


def _samples(b, n):
    sim = SimVehicle(b)
    out = []
    for _ in range(n):
        s = sim.measure()
        out.append(s)
        sim.apply(np.zeros(6))
    return out


def test_nan_rejected_logged_and_last_good_command_held(scenario, caplog):
    _, b = scenario
    clock = Clock()
    node = ControllerNode.from_built(b, clock=clock)
    s = _samples(b, 4)
    assert node.on_sample(Sample(s[0].stamp_ns, np.full(6, np.nan))) is None  # nothing to hold
    good = node.on_sample(s[0])
    bad_eta = s[1].eta.copy()
    bad_eta[2] = np.nan
    with caplog.at_level(logging.WARNING, logger="vfoadr.robot"):
        held = node.on_sample(Sample(s[1].stamp_ns, bad_eta, s[1].nu))
        held_nu = node.on_sample(Sample(s[2].stamp_ns, s[2].eta, np.array([np.inf, 0, 0, 0, 0, 0])))
        # a second bad sample of an answered stamp: nothing new to answer
        assert node.on_sample(Sample(s[2].stamp_ns, bad_eta, s[2].nu)) is None
    assert "non-finite" in caplog.text
    assert held.status == held_nu.status == "held"
    assert held.stamp_ns == s[1].stamp_ns and held_nu.stamp_ns == s[2].stamp_ns
    assert np.array_equal(held.tau, good.tau)
    assert node.stats.rejected_nonfinite == 4 and node.stats.steps == 1
    # the rejected stamp is not taken: its good resend steps the controller, its answer
    # stamped 1 ns after the held one (that stamp went out already)
    resend = node.on_sample(s[2])
    assert resend.status == "ok" and node.stats.steps == 2
    assert resend.stamp_ns == s[2].stamp_ns + 1


def test_duplicates_counted_out_of_order_dropped(scenario):
    _, b = scenario
    node = ControllerNode.from_built(b, clock=Clock())
    s = _samples(b, 4)
    node.on_sample(s[0])
    c2 = node.on_sample(s[2])
    assert c2.stamp_ns == s[2].stamp_ns
    assert node.on_sample(s[2]) is None  # a duplicate: its command went out once
    assert node.on_sample(s[1]) is None  # older than the last: no answer
    assert node.stats.duplicates == 1 and node.stats.out_of_order == 1
    assert node.stats.steps == 2
    assert node.stats.irregular_intervals == 1  # s0 → s2 is 2 h


def test_timeout_zero_command_then_resume(scenario, caplog):
    _, b = scenario
    clock = Clock()
    node = ControllerNode.from_built(b, timeout=0.5, clock=clock)
    s = _samples(b, 1600)
    for smp in s[:1200]:  # past t_off = 1 s: the command is not zero
        last = node.on_sample(smp)
    assert np.any(last.tau != 0)
    clock.now += 0.4
    assert node.poll() is None and node.status == "ok"  # held, within the timeout
    clock.now += 0.2
    with caplog.at_level(logging.WARNING, logger="vfoadr.robot"):
        z = node.poll()
        z2 = node.poll()
    assert z.status == "timeout" and np.array_equal(z.tau, np.zeros(6))
    assert z2.status == "timeout" and node.stats.timeouts == 1  # reported once
    # on the measurements' time base, each 1 ns after the previous command: a consumer that
    # drops repeated stamps applies every zero command
    assert z.stamp_ns == s[1199].stamp_ns + 1 and z2.stamp_ns == s[1199].stamp_ns + 2
    assert "zero command" in caplog.text and node.status == "timeout"
    # a NaN while timed out holds the command in force: zero
    held = node.on_sample(Sample(s[1200].stamp_ns, np.full(6, np.nan)))
    assert np.array_equal(held.tau, np.zeros(6))
    with caplog.at_level(logging.WARNING, logger="vfoadr.robot"):
        back = node.on_sample(s[1200])
    assert back.status == "ok" and node.status == "ok" and "resumed" in caplog.text
    assert np.any(back.tau != 0)


def test_stamps_strictly_increase_through_timeout_and_resume(scenario):
    _, b = scenario
    clock = Clock()
    node = ControllerNode.from_built(b, timeout=0.5, clock=clock)
    s = _samples(b, 40)
    out = []

    def give(sample):
        c = node.on_sample(sample)
        if c is not None:
            out.append(c)
        return c

    def wait(seconds, polls=3):
        for _ in range(polls):
            clock.now += seconds / polls
            c = node.poll()
            if c is not None:
                out.append(c)

    for smp in s[:10]:
        give(smp)
    wait(2.0)  # timeout: zero commands for 2 s of the node's clock
    assert out[-1].status == "timeout" and out[-1].stamp_ns == s[9].stamp_ns + 3
    nan = np.full(6, np.nan)
    assert give(Sample(s[5].stamp_ns, nan)) is None  # a rejected old sample: no answer at all
    assert give(s[12]).status == "ok"  # resume
    give(Sample(s[15].stamp_ns, nan))  # held, under a newer stamp
    assert give(s[14]) is None  # good, but older than the held answer: dropped
    assert give(s[12]) is None  # a resend of an answered stamp after a newer answer: dropped
    resend = give(s[15])  # the good resend of the rejected stamp
    assert resend.status == "ok" and resend.stamp_ns == s[15].stamp_ns + 1
    wait(1.0)
    assert give(s[16]).status == "ok" and out[-1].stamp_ns == s[16].stamp_ns
    stamps = [c.stamp_ns for c in out]
    assert all(b > a for a, b in itertools.pairwise(stamps)), stamps
    assert {c.status for c in out} == {"ok", "timeout", "held"}


def test_bad_timeout_refused(scenario):
    _, b = scenario
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ParameterError, match="timeout"):
            ControllerNode.from_built(b, timeout=bad)


class Allocator:
    names = ("a", "b")

    def allocate(self, tau, nu):
        return np.array([tau[0], tau[5]])


def test_actuator_hook_carries_set_points(scenario):
    _, b = scenario
    node = ControllerNode.from_built(b, actuators=Allocator(), clock=Clock())
    s = _samples(b, 2)
    c = node.on_sample(s[0])
    assert np.array_equal(c.actuators, [c.tau[0], c.tau[5]])


def test_actuated_vehicle_gets_the_plants_allocation():
    # in calm water the plant allocates at the body velocity: the node, fed the simulated
    # samples, must give the set-points the simulation logged (bit for bit without the
    # actuator-aware options, whose blocks the node takes from its own actuator model: those are
    # compared within bounds below, _remus)
    from vfoadr.robot.node import PlantAllocator

    sc = load_scenario(
        "remus-helix",
        {
            "controller.preset": "remus100-legacy",
            "simulation.t_final": 20.0,
            "simulation.decimation": 1,
            "metrics.windows": [[5, 10], [10, 20]],
            "metrics.sup": [10, 20],
            "disturbances.current.speed": 0.0,
        },
    )
    b = sc.build()
    r = run_scenario(sc, built=b)
    node = ControllerNode.from_built(b, clock=Clock())
    assert isinstance(node.actuators, PlantAllocator)
    assert node.actuators.names == ("n_rpm", "delta_r", "delta_s")
    for k in range(0, 1000):
        stamp = round(float(r.result.t[k]) * 1e9)
        c = node.on_sample(Sample(stamp, r.result["eta"][k], r.result["nu"][k]))
        np.testing.assert_array_equal(c.tau, r.result["tau"][k])
        np.testing.assert_allclose(c.actuators, r.result["setpoints"][k], rtol=1e-12, atol=1e-12)
    assert np.ptp(r.result["setpoints"][:1000, 1]) > 0.01  # the rudder moved: not a trivial check


SHORT = [
    "simulation.t_final=20",
    "simulation.decimation=1",
    "metrics.windows=[[5, 10], [10, 20]]",
    "metrics.sup=[10, 20]",
]


def _remus(current: float):
    sets = [*RECOMMENDED, *SHORT, f"disturbances.current.speed={current}"]
    sc = load_scenario("remus-helix", parse_overrides(sets))
    b = sc.build()
    return b, run_scenario(sc, built=b).result


def _lockstep(b, **kwargs):
    node = ControllerNode.from_built(b, **kwargs)
    sim = SimVehicle(b)
    while not sim.done:
        sim.apply(node.on_sample(sim.measure()).tau)
    return node, sim.result()


@pytest.mark.slow
def test_actuator_model_reproduces_the_plants_actuators_in_calm_water():
    """Fed the simulation's samples, the node's model gives the plant's actuator states at every
    step (its lags integrated as the plant's RK4 integrates them), ``tau_act`` of the step before
    as τ_del and the plant's ``reach`` at the measured velocity; the loop's compiled run is the
    oracle (its logs), the node runs the plant module's functions from Python."""
    from vfoadr.core import remus_actuated
    from vfoadr.robot.node import PlantAllocator

    b, ref = _remus(0.0)
    node = ControllerNode.from_built(b, clock=Clock())
    model = node.actuators
    assert isinstance(model, PlantAllocator)
    P, _ = remus_actuated.pack(b.vehicle)
    for k in range(len(ref.t)):
        stamp = round(float(ref.t[k]) * 1e9)
        eta, nu = ref["eta"][k], ref["nu"][k]
        c = node.on_sample(Sample(stamp, eta, nu))
        assert model.x is not None
        np.testing.assert_allclose(model.x[12:], ref["actuators"][k], rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(c.actuators, ref["setpoints"][k], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(c.tau, ref["tau"][k], rtol=1e-12, atol=1e-9)
        if k:
            np.testing.assert_allclose(
                model.delivered, ref["tau_act"][k - 1], rtol=1e-12, atol=1e-9
            )
        box = np.zeros(12)
        remus_actuated.reach(P, np.concatenate([eta, nu]), box)
        np.testing.assert_array_equal(model.box, box)
    # not a trivial check: the fins saturated and lagged their set-points
    assert np.abs(ref["actuators"][:, 1]).max() >= b.vehicle.actuators.delta_max - 1e-9
    assert np.abs(ref["actuators"][:, 1] - ref["setpoints"][:, 1]).max() > 0.05


@pytest.mark.slow
def test_node_with_the_options_on_gives_the_simulations_commands():
    """Lock-step node + simulated vehicle against the in-process run, the recommended
    ``eso_delivered`` and ``command_limit`` on (SPEC §14.7, §14.8 node side).

    Without a current the node's actuator model sees the plant's own relative velocity: equal
    to 1e-9 (measured 1.6e-12 in Γτ, 4e-15 m; only t = stamp/10⁹ against k h differs). With the
    scenario's 0.1 m/s current the plant's ``tau_act`` is at its true velocity through the water
    and its allocation too, the node's at the measured velocity over ground: a bounded estimate,
    measured 0.012 m and 0.77 in Γτ over these 20 s (0.055 m over the full 300 s, SPEC §14.8).
    A node without the blocks (the options off in effect) is metres away: the test can fail.
    """
    b, ref = _remus(0.0)
    _, res = _lockstep(b)
    assert res.status == "completed" and np.array_equal(res.t, ref.t)
    assert np.abs(res["eta"] - ref["eta"]).max() < 1e-9
    assert np.abs(res["tau"] - ref["tau"]).max() < 1e-9

    # a plain allocator (no actuator model): the controller gets no DELIVERED/REACH block
    from vfoadr.robot.node import PlantAllocator

    plain = PlantAllocator(b.vehicle, b.params.u_d)
    _, off = _lockstep(b, actuators=_PlainOnly(plain))
    assert np.abs(off["eta"][:, :3] - ref["eta"][:, :3]).max() > 1.0

    bc, refc = _remus(0.1)
    _, resc = _lockstep(bc)
    gap = np.abs(resc["eta"][:, :3] - refc["eta"][:, :3]).max()
    assert 1e-6 < gap < 0.02  # the current enters the plant's τ_del only (measured 0.0123 m)
    assert np.abs(resc["tau"] - refc["tau"]).max() < 1.5  # measured 0.77


class _PlainOnly:
    """An allocator that only allocates (the ActuatorModel protocol not met)."""

    def __init__(self, inner):
        self.inner = inner
        self.names = inner.names

    def allocate(self, tau, nu):
        return self.inner.allocate(tau, nu)


def test_actuator_model_after_a_long_gap_settles_in_bounded_work():
    # 1000 s without a sample: the model integrates 20 lag time constants (not 50 000 steps)
    # and its actuators sit at the held set-points; the first sample starts them at trim
    from vfoadr.core import remus_actuated
    from vfoadr.robot.node import PlantAllocator

    b = load_scenario("remus-helix").build()
    model = PlantAllocator(b.vehicle, b.params.u_d, float(b.params.h))
    eta, nu = np.array(b.eta0, dtype=float), np.array(b.nu0, dtype=float)
    delivered, box = model.observe(eta, nu, 0.0)
    assert delivered is None and box[10] > 0.0 > box[4]
    x0 = np.r_[eta, nu, np.zeros(3)]
    P, grid = remus_actuated.pack(b.vehicle)
    remus_actuated.init(P, grid, x0)
    assert model.x is not None and np.array_equal(model.x[12:], x0[12:])
    sp = model.commit(np.array([40.0, 0, 0, 0, 30.0, -30.0]), 0.0)
    assert model._max_steps == 50 * 20  # T_n = 1 s, h = 0.02 s
    delivered, _ = model.observe(eta, nu, 1000.0)
    assert delivered is not None and np.isfinite(delivered).all()
    np.testing.assert_allclose(model.x[12:], sp, rtol=1e-8, atol=1e-8)
    with pytest.raises(ParameterError, match="h"):
        PlantAllocator(b.vehicle, b.params.u_d).observe(eta, nu, 0.0)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ParameterError, match="h"):
            PlantAllocator(b.vehicle, b.params.u_d, bad)


def test_a_controller_that_reads_nu_is_handed_the_measured_velocity():
    # the velocity-aided observer through the node: its commands are the face's fed the same ν;
    # a measurement without ν is rejected (held), not a crash
    from vfoadr.control import VfoAdrController

    sets = [*SETS, "controller.observer=2", "controller.omega_o=40"]
    sc = load_scenario("paper-helix", parse_overrides(sets))
    b = sc.build()
    ref = run_scenario(sc, built=b).result
    clock = Clock()
    node = ControllerNode.from_built(b, clock=clock)
    assert node.reads_nu
    face = VfoAdrController(b.params, b.path, b.vehicle.gamma, ref["eta"][0])
    for k in range(50):
        eta, nu = ref["eta"][k], ref["nu"][k]
        cmd = node.on_sample(Sample(int(k * b.params.h * 1e9), eta, nu))
        want = face.update(eta, k * b.params.h, nu)
        assert cmd is not None and cmd.status == "ok"
        np.testing.assert_allclose(cmd.tau, want, rtol=1e-12, atol=1e-12)
        clock.now += b.params.h
    held = node.on_sample(Sample(int(50 * b.params.h * 1e9), ref["eta"][50]))
    assert held is not None and held.status == "held"
    assert node.stats.rejected_nonfinite == 1


def test_pose_input_is_refused_for_a_controller_that_reads_nu(tmp_path, capsys):
    from vfoadr.cli import main

    argv = ["node", "paper-helix", "--input", "pose", "--set", "controller.observer=2"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("vfoadr: error")]
    assert len(lines) == 1 and "--input" in lines[0] and "Odometry" in lines[0], err


def test_the_warm_up_of_a_controller_that_reads_nu_hands_it_the_start_velocity():
    # prepare() evaluated the step without ν and raised for measured_nu / observer = 2
    sc = load_scenario("paper-helix", parse_overrides([*SETS, "controller.observer=2"]))
    node = ControllerNode.from_built(sc.build())
    assert node.reads_nu and node.start_nu is not None
    node.prepare()
    node.start_nu = None
    node.prepare()  # at rest when the start velocity is not known


def test_the_node_notes_an_acceleration_its_input_does_not_carry():
    from vfoadr.robot.cli import input_note

    assert input_note(load_scenario("paper-helix").build()) is None
    note = input_note(load_scenario("remus-helix-waves").build())
    assert note is not None and "\n" not in note
    assert "accel_bandwidth = 2" in note and "nav_msgs/Odometry" in note
    sets = ["controller.accel_bandwidth=0"]
    assert input_note(load_scenario("remus-helix-waves", parse_overrides(sets)).build()) is None
