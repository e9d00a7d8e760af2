"""VFO-ADR on the actuated REMUS 100: the built-in scenarios, both engines, the figures."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from vfoadr.engine import Case, run_batch
from vfoadr.errors import ScenarioError
from vfoadr.scenarios import load_scenario, run_scenario
from vfoadr.scenarios.loader import scenario_from_dict
from vfoadr.simulation.metrics import Windows
from vfoadr.vehicles import b_hat_of, get_vehicle


def helix_distance(p, R, k):
    """Euclidean distance from p to the helix (R sin kz, R cos kz, z), by 1-D minimisation."""

    def d(z):
        return float(np.linalg.norm(p - np.array([R * math.sin(k * z), R * math.cos(k * z), z])))

    zs = p[2] + np.linspace(-math.pi / k, math.pi / k, 73)
    z0 = zs[int(np.argmin([d(z) for z in zs]))]
    step = 2 * math.pi / k / 72
    return minimize_scalar(d, bounds=(z0 - step, z0 + step), method="bounded").fun


def test_remus_helix_converges_on_the_compiled_engine():
    sc = load_scenario("remus-helix")
    run = run_scenario(sc)
    assert run.completed and run.engine == "fast"
    r = run.result
    R, k = sc.path.params["R"], sc.path.params["k"]
    late = r.t >= 150.0
    dist = np.array([helix_distance(p, R, k) for p in r["eta"][late, :3]])
    # stated bound: closer than 0.5 m to the helix for t >= 150 s (with the scenario's
    # actuator-aware block, remus100-aware: 0.049 m measured; with remus100-legacy about 0.13 m)
    assert dist.max() < 0.5
    assert helix_distance(r["eta"][0, :3], R, k) == pytest.approx(3.0, abs=1e-6)
    # what it took: the rudder saturated during the approach, roll was never asked for
    alloc = r["alloc"]
    assert alloc[~late, 1].any() and not alloc[:, 3].any()
    # the propeller never at its limit, the stern planes off theirs once on the path; the rudder
    # off its limit over (200, 300] s with the drift feed filtered (T_eps = 1 s; without it, 4.5 %
    # of the logged samples: the command box is taken at the measured velocity, without the
    # current)
    assert not alloc[:, 0].any() and not alloc[late, 2].any()
    assert np.mean(alloc[r.t >= 200.0, 1] != 0.0) < 0.01
    assert np.abs(r["eta"][:, 3]).max() < 0.1  # roll held by the restoring moment
    assert np.all(np.abs(r["actuators"][:, 1:]) <= math.radians(15.0) + 1e-12)


def test_the_scenarios_controller_uses_b_hat_of_the_vehicle():
    v = get_vehicle("remus100-actuated")
    for name in ("remus-helix", "remus-waypoints"):
        b = load_scenario(name).build()
        assert b.vehicle.name == "remus100-actuated"
        np.testing.assert_allclose(b.params.B_hat, b_hat_of(v), rtol=1e-4)


def test_remus_waypoints_builds_mss_route_and_current_and_runs_a_short_horizon():
    sc = load_scenario("remus-waypoints")
    b = sc.build()
    assert b.t_final == 1400.0 and b.params.h == 0.05
    # the path passes every waypoint within |Δm| r / 2 and starts at the first
    wp = np.array([sc.path.waypoints.x, sc.path.waypoints.y, sc.path.waypoints.z], dtype=float).T
    s, _, _ = b.path.evaluate(wp[0])
    np.testing.assert_allclose(s, 0.0, atol=1e-9)
    # MSS's current schedule: 0.5 m/s from 150°, 0.1 m/s down; 0.65 m/s from 160° long after
    v0, _ = b.env.current(0.0)
    v1, _ = b.env.current(1400.0)
    np.testing.assert_allclose(
        v0, [0.5 * math.cos(math.radians(150)), 0.5 * math.sin(math.radians(150)), 0.1], atol=1e-12
    )
    assert np.linalg.norm(v1[:2]) == pytest.approx(0.65, abs=2e-3)
    assert math.degrees(math.atan2(v1[1], v1[0])) == pytest.approx(160.0, abs=1e-3)
    d = sc.model_dump()
    d["simulation"]["t_final"] = 120.0
    d["metrics"] = {}
    run = run_scenario(scenario_from_dict(d))
    assert run.completed and run.engine == "fast"
    assert np.abs(run.result["e_p"][run.result.t >= 60.0]).max() < 1.0


def test_python_and_compiled_loops_agree_on_the_actuated_plant():
    b = load_scenario("remus-helix").build()
    w = Windows(averages=((1.0, 2.0),), sup=(1.0, 2.0))
    case = Case(b.vehicle, b.path, b.params, b.eta0, b.nu0, 2.0, b.env, w)
    fast, slow = (run_batch([case], log=True, decimation=1, engine=e) for e in ("auto", "python"))
    assert fast.engines == ["fast"] and slow.engines == ["python"]
    for name in ("eta", "nu", "actuators", "setpoints", "tau_act", "alloc"):
        np.testing.assert_allclose(
            slow.results[0][name], fast.results[0][name], rtol=1e-10, atol=1e-10
        )
    # the plant's own signals are in the log, after the controller's
    assert fast.results[0].specs["actuators"].units == ("rpm", "rad", "rad")


def test_vehicle_delta_max_is_an_option_of_actuated_vehicles_only():
    from vfoadr.errors import ScenarioError

    d = load_scenario("remus-helix").model_dump()
    d["vehicle"]["delta_max"] = "pi/9"
    v = scenario_from_dict(d).build().vehicle
    assert v.actuators.delta_max == pytest.approx(math.radians(20.0))
    d["vehicle"]["name"] = "remus100"
    with pytest.raises(ScenarioError, match=r"vehicle\.delta_max: 'remus100' has no fins"):
        scenario_from_dict(d).build()


@pytest.mark.slow
def test_cli_run_writes_the_actuator_figures(tmp_path):
    from vfoadr.cli import main

    rc = main(
        [
            "run",
            "remus-helix",
            "-o",
            str(tmp_path / "o"),
            "-q",
            "--set",
            "simulation.t_final=20",
            "--set",
            "metrics.windows=[[10,20]]",
            "--set",
            "metrics.sup=[10,20]",
        ]
    )
    assert rc == 0
    for name in ("actuators.png", "crab_angles.png"):
        assert (tmp_path / "o" / name).stat().st_size > 1000


def test_crab_angles_of_simple_motions():
    from vfoadr.plots_actuated import crab_angles

    eta = np.zeros((3, 6))
    nu = np.array([[1.0, 0.0, 0.0, 0, 0, 0], [1.0, 1.0, 0.0, 0, 0, 0], [1.0, 0.0, 1.0, 0, 0, 0]])
    a, b = crab_angles(eta, nu)
    np.testing.assert_allclose(b, [0.0, math.pi / 4, 0.0], atol=1e-15)
    np.testing.assert_allclose(a, [0.0, 0.0, math.pi / 4], atol=1e-15)
    # pitched up by θ while moving along x_B: climbing at θ, no vertical crab
    eta[0, 4] = 0.3
    a, b = crab_angles(eta[:1], nu[:1])
    assert a[0] == pytest.approx(0.0, abs=1e-15) and b[0] == pytest.approx(0.0, abs=1e-15)


def test_propeller_schedule_ramps_open_loop_and_drops_the_surge_force():
    sc = load_scenario(
        "remus-waypoints",
        {
            "simulation.t_final": 60.0,
            "simulation.decimation": 1,
            "metrics.windows": [[20.0, 40.0], [40.0, 60.0]],
            "metrics.sup": [40.0, 60.0],
            "vehicle.propeller_schedule": [1000.0, 1300.0, 2.0],
        },
    )
    r = run_scenario(sc)
    t = r.result.t
    n_c = r.result["setpoints"][:, 0]
    np.testing.assert_allclose(n_c, np.minimum(1300.0, 1000.0 + 2.0 * t), rtol=0, atol=1e-9)
    assert r.result["actuators"][0, 0] == 1000.0  # starts where the schedule does
    # a first-order lag T_n = 1 s behind a ramp held over each step h = 0.05 s: after the
    # start-up n trails the set-point by rate · (T_n + h/2) = 2.05 rpm
    late = t > 20.0
    np.testing.assert_allclose(r.result["actuators"][late, 0], n_c[late] - 2.05, atol=0.01)
    surge = r.result["tau"][:, 0] != 0.0
    assert surge.any() and np.all(r.result["alloc"][surge, 3] == 1.0)  # reported as dropped
    for bad, what in (
        ([1000.0, 1300.0, 0.0], "rate must be > 0"),
        ([1000.0, 2000.0, 2.0], "n_max"),
    ):
        with pytest.raises(ScenarioError, match=what):
            load_scenario("remus-waypoints", {"vehicle.propeller_schedule": bad}).build()
    with pytest.raises(ScenarioError, match="has no propeller"):
        load_scenario(
            "remus-helix", {"vehicle.name": "remus100", "vehicle.propeller_schedule": [1, 2, 3]}
        ).build()


@pytest.mark.slow
def test_mss_demo_alos_follows_the_waypoints_with_the_propeller_ramp():
    from vfoadr.compare import compare, load_comparison

    spec, scen = load_comparison("remus-waypoints-mss")
    b = load_scenario(scen, spec.set).build()
    cmp = compare(b, spec.controllers, threshold=spec.threshold, tuning=spec.tuning)
    (run,) = cmp.runs
    assert run.error is None
    # the last leg, (1000, 1100] s, up to the goal at about 1080 s, where the run ends (SPEC
    # §6.2): within 0.3 m of the route (measured 0.243; the polyline there is straight)
    assert run.metrics["distance_max"] < 0.3, run.metrics
    assert run.metrics["status"] == "ok" and 1070 < run.result.attrs["arrived_time"] < 1090
    # it reached the last leg: along-track speed about the ramped propeller's 2 m/s
    assert 1.8 < run.metrics["along_track_speed"] < 2.2
    n = run.result["actuators"][:, 0]
    assert n[0] == 1000.0 and abs(n[-1] - 1300.0) < 1e-6
    assert np.all(run.result["tau"][:, 0] == 0.0)  # no surge loop: the propeller is open loop
