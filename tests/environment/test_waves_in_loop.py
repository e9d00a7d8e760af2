"""A sea in the closed loop (SPEC §22.3-22.4): engines, switches, the depth sensor, the table.

Expected values come from the sea's own definition (its realisation and the kinematics of
``vfoadr.waves``) or from runs without a sea, never from the run under test alone.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vfoadr import waves
from vfoadr.core import sensor_suite as sm
from vfoadr.core.measured import N_MEASURED, SEA
from vfoadr.engine._run import run_batch, run_case
from vfoadr.errors import ScenarioError
from vfoadr.scenarios import load_scenario
from vfoadr.sensors import SensorChannel, SensorSuite

SHORT = {
    "simulation.t_final": 30.0,
    "metrics.windows": [[10.0, 20.0], [20.0, 30.0]],
    "metrics.sup": [20.0, 30.0],
}


def _case(**more):  # type: ignore[no-untyped-def]
    return load_scenario("remus-helix-waves", overrides={**SHORT, **more}).build().case()


def _same(a, b) -> bool:  # type: ignore[no-untyped-def]
    return all(np.array_equal(a.signals[k], b.signals[k]) for k in a.signals)


def _with_sea(case, **changes):  # type: ignore[no-untyped-def]
    w = case.env.waves
    sea = dataclasses.replace(w.sea, **changes.pop("sea", {}))
    return dataclasses.replace(
        case, env=dataclasses.replace(case.env, waves=dataclasses.replace(w, sea=sea, **changes))
    )


@pytest.fixture(scope="module")
def case():  # type: ignore[no-untyped-def]
    return _case()


@pytest.fixture(scope="module")
def calm(case):  # type: ignore[no-untyped-def]
    # the same run without a sea
    return run_case(dataclasses.replace(case, env=dataclasses.replace(case.env, waves=None)))


def test_the_batch_engine_runs_each_sea_as_a_single_run_does(case):  # type: ignore[no-untyped-def]
    other = _with_sea(case, sea={"seed": 5})
    one = run_case(case)
    b = run_batch([case, other, case], log=True, decimation=1)
    assert _same(b.results[0], one)
    assert _same(b.results[2], one)
    assert not _same(b.results[1], one)


def test_a_sea_moves_the_vehicle(case, calm):  # type: ignore[no-untyped-def]
    r = run_case(case)
    dz = np.abs(r.signals["eta"][:, 2] - calm.signals["eta"][:, 2]).max()
    assert dz > 0.05


def test_loads_with_every_part_off_leave_the_run_as_in_calm_water(case, calm):  # type: ignore[no-untyped-def]
    # the sums are formed but nothing applies them: the run is the calm one, bit for bit
    off = _with_sea(case, model="loads", froude_krylov=False, diffraction=False)
    assert _same(run_case(off), calm)


def test_each_part_of_the_loads_acts(case, calm):  # type: ignore[no-untyped-def]
    runs = {
        "fk": _with_sea(case, model="loads", diffraction=False),
        "diffraction": _with_sea(case, model="loads", froude_krylov=False),
        "relative-without-fk": _with_sea(case, froude_krylov=False),
    }
    seen = []
    for name, c in runs.items():
        r = run_case(c)
        assert not _same(r, calm), name
        seen.append(r.signals["eta"][-1])
    assert len({tuple(v) for v in seen}) == 3


def test_the_compiled_and_plain_python_loops_agree_with_a_sea(case):  # type: ignore[no-untyped-def]
    assert _same(run_case(case, engine="python"), run_case(case))


def test_a_pressure_depth_sensor_reads_the_incident_waves_head() -> None:
    # the loop's SEA block (on, head) is what the depth channel adds to the true depth
    s = SensorSuite(h=0.01, depth=SensorChannel())
    P = sm.pack(s)
    ss = np.zeros(sm.STATE.size)
    x = np.zeros(12)
    x[2] = 3.0
    sm.init(P, x, ss)
    eta = np.zeros(N_MEASURED)
    heads = [0.31, -0.2, 0.0]
    for k, head in enumerate(heads):
        eta[SEA], eta[SEA + 1] = 1.0, head
        sm.measure(P, k, k * 0.01, x, ss, eta)
        assert eta[2] == 3.0 + head
        assert eta[0] == 0.0  # the position channel is off: exact, no head
    eta[SEA] = 0.0  # no sea: the head is not read
    eta[SEA + 1] = 5.0
    sm.measure(P, 3, 0.03, x, ss, eta)
    assert eta[2] == 3.0


def test_the_loop_hands_the_sensor_the_head_of_the_sea_at_the_hull(case) -> None:  # type: ignore[no-untyped-def]
    # a depth channel with no noise under a sea: measured − true depth = Σ a e^{−kz} cos θ at
    # the logged true position, from the realisation itself
    suite = SensorSuite(
        h=case.params.h, depth=SensorChannel(), dvl=SensorChannel(), gyro=SensorChannel()
    )
    r = run_case(dataclasses.replace(case, measurement=suite))
    comp = case.env.waves.components
    eta = r.signals["eta"]
    t = np.asarray(r.t)
    th = (
        comp.k * (eta[:, 0, None] * np.cos(comp.heading) + eta[:, 1, None] * np.sin(comp.heading))
        - comp.omega * t[:, None]
        + comp.phase
    )
    head = np.sum(comp.amplitude * np.exp(-comp.k * eta[:, 2, None]) * np.cos(th), axis=1)
    seen = r.signals["eta_view"][:, 2] - eta[:, 2]
    assert np.abs(head).max() > 0.1
    np.testing.assert_allclose(seen, head, atol=1e-9)
    np.testing.assert_array_equal(r.signals["eta_view"][:, :2], eta[:, :2])


def test_the_table_checks_each_spectrums_parameters() -> None:
    with pytest.raises(ScenarioError, match="needs hs"):
        load_scenario("remus-helix-waves", overrides={"disturbances.waves.hs": None})
    with pytest.raises(ScenarioError, match="takes hs, tp, gamma, not v20"):
        load_scenario("remus-helix-waves", overrides={"disturbances.waves.v20": 10.0})
    with pytest.raises(ScenarioError, match="either tp or w0"):
        load_scenario("remus-helix-waves", overrides={"disturbances.waves.w0": 0.9})
    for key, bad in (("hs", 31.0), ("hs", 0.0), ("tp", 0.1), ("gamma", 0.5), ("components", 1)):
        with pytest.raises(ScenarioError, match=f"disturbances.waves.{key}"):
            load_scenario("remus-helix-waves", overrides={f"disturbances.waves.{key}": bad})


def test_the_table_builds_the_sea_it_names() -> None:
    s = load_scenario(
        "remus-helix-waves",
        overrides={"disturbances.waves.tp": None, "disturbances.waves.w0": 0.8},
    )
    w = s.build().env.waves
    assert w.sea.kind == "jonswap"
    assert w.sea.params == (1.0, 0.8, 3.3)
    assert w.sea.heading == pytest.approx(math.pi / 4)
    t = load_scenario(
        "remus-helix-waves",
        overrides={
            "disturbances.waves.spectrum": "ittc-t0",
            "disturbances.waves.gamma": 3.3,
        },
    ).build()
    assert t.env.waves.sea.params == (1.0, 7.0)
    assert t.env.waves.components.variance == pytest.approx(waves.realise(t.env.waves.sea).variance)


def test_a_vehicle_without_a_submerged_hull_refuses_a_sea() -> None:
    with pytest.raises(ScenarioError, match=r"disturbances\.waves: vehicle 'paper-airship' has no"):
        load_scenario(
            "paper-helix",
            overrides={"disturbances.waves.hs": 1.0, "disturbances.waves.tp": 7.0},
        ).build()


def test_the_sea_state_study_runs_every_combination_once() -> None:
    from vfoadr.studies import load_study, plan_study

    plan = plan_study(load_study("remus-sea-states"))
    combos = {
        (
            r.inputs["disturbances.waves.hs"],
            r.inputs["disturbances.waves.heading"],
            r.inputs["disturbances.waves.seed"],
        )
        for r in plan.runs
    }
    assert len(plan.runs) == 60 and len(combos) == 60
    assert {c[1] for c in combos} == {0.0, math.pi / 4, math.pi / 2, math.pi}


def test_a_study_list_of_arithmetic_text_is_numbers_and_a_mixed_list_is_refused() -> None:
    from vfoadr.studies import study_from_dict

    base = {"study": {"name": "s", "base": "remus-helix-waves", "runs": 2}}
    spec = study_from_dict(
        {
            **base,
            "vary": [
                {"param": "disturbances.waves.heading", "dist": "list", "values": ["pi/2", 1]}
            ],
        }
    )
    assert spec.vary[0].values == [math.pi / 2, 1]
    inf = study_from_dict(
        {**base, "vary": [{"param": "controller.schedule.t_switch", "dist": "list",
                           "values": ["1e400", 50]}]}
    )  # fmt: skip
    assert inf.vary[0].values == [math.inf, 50]  # "never", as the scenario key takes it
    with pytest.raises(ScenarioError, match="all numbers or all names"):
        study_from_dict(
            {**base, "vary": [{"param": "sensors.suite", "dist": "list", "values": ["auv-nav", 2]}]}
        )


def test_the_sea_at_the_hull_is_the_sums_in_body_axes(case) -> None:  # type: ignore[no-untyped-def]
    from vfoadr.core import sea as sea_core

    loads = case.env.waves
    hull = case.vehicle.spheroid
    eta = np.array([[3.0, 1.0, 2.5, 0.0, 0.0, math.pi / 2], [0.0, 0.0, 4.0, 0.0, 0.0, 0.0]])
    s = waves.sea_at_hull(loads, (hull.a, hull.b), hull.rho, [5.0, 6.0], eta)
    c = loads.components
    blk = sea_core.block(
        c.omega, c.k, c.amplitude, c.heading, c.phase, (hull.a, hull.b), hull.rho, waves.G, 256
    )
    w0 = sea_core.exact_sums(blk, 5.0, eta[0])
    w1 = sea_core.exact_sums(blk, 6.0, eta[1])
    # heading east: x_B = east, y_B = south, z_B = down
    np.testing.assert_allclose(s["force"][0], [w0[7], -w0[6], w0[8]], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(s["moment"][0], [w0[10], -w0[9], w0[11]], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(s["force"][1], w1[6:9], rtol=1e-12)
    assert s["head"][1] == w1[12]
    np.testing.assert_allclose(s["elevation"], waves.elevation(c, eta[:, 0], eta[:, 1], [5.0, 6.0]))


def test_a_run_in_a_sea_writes_the_sea_figure(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from vfoadr.cli import main

    rc = main(
        ["run", "remus-helix-waves", "-o", str(tmp_path / "o"), "-q"]
        + [
            f"--set={k}={v}"
            for k, v in (
                ("simulation.t_final", 20),
                ("metrics.windows", "[[10,20]]"),
                ("metrics.sup", "[10,20]"),
            )
        ]
    )
    assert rc == 0
    png = (tmp_path / "o" / "sea.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_the_simulated_vehicle_of_sil_carries_the_sea_as_the_loop_does() -> None:
    # the ideal-actuation hull (the Python Plant, not the actuated module) in lock-step with the
    # node is the in-process run, bit for bit; before, its sea never moved
    from vfoadr.robot.node import ControllerNode
    from vfoadr.robot.sim_node import SimVehicle
    from vfoadr.scenarios import run_scenario, scenario_from_dict

    d = load_scenario("remus-helix-waves", overrides=SHORT).model_dump()
    d["vehicle"] = {"name": "remus100"}
    d["controller"] = {"u_d": 1.5, "omega_o": [2, 2, 2, 16, 16, 16]}
    d["simulation"]["t_final"] = 2.0
    d["metrics"] = {"windows": [[0.0, 1.0], [1.0, 2.0]], "sup": [0.0, 2.0]}
    sc = scenario_from_dict(d)
    b = sc.build()
    node = ControllerNode.from_built(b)
    sim = SimVehicle(b)
    while not sim.done:
        sim.apply(node.on_sample(sim.measure()).tau)
    got, ref = sim.result(), run_scenario(sc, built=b).result
    calm = run_case(dataclasses.replace(b.case(), env=None))
    assert not np.array_equal(ref["eta"], calm.signals["eta"])
    np.testing.assert_allclose(got["eta"], ref["eta"], rtol=0, atol=1e-12)
