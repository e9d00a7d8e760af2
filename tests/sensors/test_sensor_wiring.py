"""Sensor suites in the closed loop: Case/Components, scenarios, --set, [[vary]], the CLI.

``ideal`` must leave every run as it was (bit for bit); a suite must run the same in batches as
alone and in the Python loop as compiled; scenario files, ``--set`` and a study's ``[[vary]]``
must reach the suite; bad values get one line naming the field.
"""

import dataclasses

import numpy as np
import pytest

from vfoadr.cli import main
from vfoadr.engine import Components, run_batch
from vfoadr.errors import ParameterError, ScenarioError
from vfoadr.scenarios import load_scenario
from vfoadr.sensors import SensorChannel, SensorSuite, suite

SUITE = Components(sensor="vfoadr.core.sensor_suite")
SHORT = {"simulation.t_final": 3.0}


def built(**over):
    return load_scenario("paper-helix", {**SHORT, **over}).build()


def test_ideal_reproduces_the_default_runs_bit_for_bit():
    base = built()
    ref = run_batch([base.case()], log=True, decimation=1)
    # the scenario's ideal suite is the default sensor itself
    b = built(**{"sensors.suite": "ideal"})
    assert b.sensors is None and b.components == Components()
    same = run_batch([b.case()], log=True, decimation=1)
    # the multi-channel sensor with no channel on gives the same numbers
    c = dataclasses.replace(base.case(), measurement=suite("ideal", base.params.h))
    multi = run_batch([c], log=True, decimation=1)
    assert c.components == Components()  # the suite's sensor is implied by the measurement
    for r in (same, multi):
        for name in ("eta", "nu", "tau", "eps_hat"):
            np.testing.assert_array_equal(r.results[0][name], ref.results[0][name])
        assert r.metrics == ref.metrics


@pytest.mark.slow
def test_a_suite_changes_the_run_and_is_selected_from_python():
    b = built()
    m = suite("mocap", b.params.h, seed=1)
    base = b.case()
    c1 = dataclasses.replace(base, measurement=m)  # implied sensor module
    c2 = dataclasses.replace(base, measurement=m, components=SUITE)  # named
    r = run_batch([base, c1, c2], log=True, decimation=1)
    assert r.status == ["completed"] * 3
    e0, e1, e2 = (x["eta"] for x in r.results)
    np.testing.assert_array_equal(e1, e2)
    assert np.abs(e1 - e0).max() > 1e-6


def test_the_suite_h_must_be_the_controllers():
    b = built()
    c = dataclasses.replace(b.case(), measurement=suite("mocap", 2e-3))
    with pytest.raises(ParameterError, match=r"measurement\.h"):
        run_batch([c])


def test_the_default_sensor_refuses_a_suite_and_the_suite_a_noise_model():
    from vfoadr.measurement import MeasurementNoise

    b = built()
    noise = MeasurementNoise(np.full(6, 1e-4), np.zeros(6), 0, b.params.h)
    c = dataclasses.replace(b.case(), measurement=noise, components=SUITE)
    with pytest.raises(ParameterError, match="takes a SensorSuite"):
        run_batch([c])


@pytest.mark.slow
def test_a_batch_of_suites_runs_as_the_runs_alone_and_as_the_python_loop():
    b = built(**{"simulation.t_final": 1.0})
    cases = [
        dataclasses.replace(b.case(), measurement=suite(n, b.params.h, seed=s))
        for n, s in (("mocap", 1), ("mocap", 2), ("auv-nav", 3))
    ]
    batch = run_batch(cases, log=True, decimation=1)
    assert batch.engines == ["fast"] * 3
    for j, c in enumerate(cases):
        alone = run_batch([c], log=True, decimation=1)
        np.testing.assert_array_equal(alone.results[0]["eta"], batch.results[j]["eta"])
        assert alone.metrics[0] == batch.metrics[j]
    py = run_batch(cases[:1], log=True, decimation=1, engine="python")
    assert py.engines == ["python"]
    np.testing.assert_allclose(py.results[0]["tau"], batch.results[0]["tau"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(py.results[0]["eta"], batch.results[0]["eta"], rtol=0, atol=1e-12)
    # seeds 1 and 2 differ
    assert np.abs(batch.results[0]["tau"] - batch.results[1]["tau"]).max() > 0


def test_paper_scenario_with_mocap_runs_to_the_end():
    from vfoadr.scenarios.runner import run_scenario

    sc = load_scenario("paper-helix", {"sensors.suite": "mocap"})
    run = run_scenario(sc)
    assert run.completed and run.engine == "fast"
    assert run.result.t[-1] == pytest.approx(100.0)
    m = run.metrics["window_means"]["(90, 100]"]
    assert np.isfinite(m["e_p"]) and np.isfinite(m["tau"])


def test_a_scenario_file_selects_a_suite_and_changes_one_channel(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(
        'name = "t"\n[initial]\neta = [0.5, 0.5, 0.0, 0.0, 0.0, 0.0]\n'
        "[simulation]\nt_final = 1.0\n"
        '[sensors]\nsuite = "auv-nav"\nseed = 7\nscale = 0.5\n'
        "[sensors.position]\nstd = [0.1, 0.1, 0.2]\ndelay = 10\n"
        "[sensors.gyro]\nenabled = false\n"
        "[sensors.depth]\nevery = 3\n"
    )
    b = load_scenario(f).build()
    s = b.sensors
    assert isinstance(s, SensorSuite) and s.name == "auv-nav"
    assert (s.seed, s.scale) == (7.0, 0.5)
    np.testing.assert_array_equal(s.position.std, [0.1, 0.1, 0.2])
    assert s.position.delay == 10.0
    assert s.position.every == 1000.0 and s.position.dropout == 0.1  # the suite's, kept
    assert s.gyro is None
    assert s.depth.every == 3.0
    np.testing.assert_array_equal(s.depth.std, 0.02)
    assert b.components == SUITE and b.case().components == SUITE
    assert b.measurement_model() is s
    # a channel the suite lacks starts exact
    b2 = built(**{"sensors.dvl.every": 4})
    dvl, exact = b2.sensors.dvl, SensorChannel()
    assert dvl.every == 4.0 and (dvl.delay, dvl.dropout) == (0.0, 0.0)
    for f in ("std", "bias", "drift"):
        np.testing.assert_array_equal(getattr(dvl, f), getattr(exact, f))


def test_ideal_with_wrapped_yaw_runs_the_suite_and_wraps():
    b = built(**{"sensors.wrap_yaw": True, "initial.eta": [0.5, 0.5, 0.0, 0.0, 0.0, 4.0]})
    assert b.sensors is not None and b.sensors.wrap_yaw and b.sensors.channels() == {}
    from vfoadr.core import sensor_suite as sm

    eta = np.zeros(16)
    x = np.zeros(12)
    x[5] = 4.0
    sm.measure(sm.pack(b.sensors), 0, 0.0, x, np.zeros(sm.STATE.size), eta)
    assert eta[5] == pytest.approx(4.0 - 2 * np.pi)


def test_components_that_keep_the_default_sensor_get_the_scenarios():
    b = built(**{"sensors.suite": "mocap"})
    c = b.case(components=Components(controller="vfoadr.core.vfo_adr"))
    assert c.components.sensor == SUITE.sensor
    other = Components(sensor="contracts.held_sensor")
    assert b.case(components=other).components == other


def test_set_on_the_command_line_runs_a_suite(tmp_path, capsys):
    out = tmp_path / "o"
    args = ["run", "paper-helix", "-o", str(out), "--no-figures", "-q"]
    sets = ["--set", "simulation.t_final=1.0", "--set", "sensors.suite=mocap"]
    assert main(args + sets) == 0
    assert main(args + sets + ["--set", "sensors.suite=vicon"]) == 2
    err = capsys.readouterr().err
    assert (
        "sensors.suite: unknown suite 'vicon'; choose from ideal, mocap, auv-nav, mocap-imu" in err
    )
    assert "Traceback" not in err


def test_cli_list_shows_the_suites(capsys):
    assert main(["list"]) == 0
    line = [x for x in capsys.readouterr().out.splitlines() if x.startswith("sensors:")]
    assert line and "ideal, mocap, auv-nav, mocap-imu" in line[0]


def test_a_study_can_vary_the_noise_scale():
    from vfoadr.scenarios.loader import scenario_from_dict
    from vfoadr.studies import plan_study, study_from_dict

    spec = study_from_dict(
        {
            "study": {"name": "t", "base": "paper-helix", "runs": 3, "seed": 1},
            "overrides": {"sensors.suite": "mocap", "simulation.t_final": 1.0},
            "vary": [{"param": "sensors.scale", "dist": "list", "values": [0.0, 1.0, 4.0]}],
        }
    )
    plan = plan_study(spec)
    scales = []
    for run in plan.runs:
        b = scenario_from_dict(plan.base, run.overrides).build()
        scales.append(b.sensors.scale)
        assert b.sensors.position.every == 8.0  # the suite survives the plan's round trip
    assert scales == [0.0, 1.0, 4.0]
    from vfoadr.studies.spec import check_param

    for p in ("sensors.seed", "sensors.position.std.0", "sensors.attitude.delay"):
        check_param(p)
    with pytest.raises(ScenarioError, match="allowed here: attitude, depth, dvl"):
        check_param("sensors.camera")


@pytest.mark.parametrize(
    ("over", "message"),
    [
        ({"sensors.suite": "vicon"}, "sensors.suite: unknown suite 'vicon'"),
        ({"sensors.scale": -1.0}, "sensors.scale: must be >= 0"),
        ({"sensors.seed": -2}, "sensors.seed: "),
        ({"sensors.position.std": [0.1, -1.0, 0.0]}, "sensors.position.std: entry 1 must be >= 0"),
        ({"sensors.position.delay": 600}, "sensors.position.delay: must be an integer >= 0 and"),
        ({"sensors.attitude.every": 0.5}, "sensors.attitude.every: must be >= 1"),
        ({"sensors.depth.every": 2.5}, "sensors.depth.every: must be an integer >= 1"),
        ({"sensors.dvl.dropout": 1.0}, "sensors.dvl.dropout: must be < 1"),
        ({"sensors.gyro.speed": 1.0}, "sensors.gyro.speed: unknown key"),
        (
            {"sensors.suite": "mocap", "disturbances.noise.white_std": 1e-4},
            "sensors: give either [sensors] or [disturbances.noise], not both",
        ),
        ({"sensors.suite": "auv-nav", "simulation.h": 1e-4}, "sensors.position.latency: "),
    ],
)
def test_bad_sensor_settings_get_one_line_naming_the_field(over, message):
    with pytest.raises(ScenarioError) as exc:
        load_scenario("paper-helix", over).build()
    text = str(exc.value)
    assert message in text, text
    assert len(text.splitlines()) == 1
