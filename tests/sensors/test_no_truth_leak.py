"""No controller reads the true state unless the sensors are ideal (SPEC §19.1).

Perturb the truth after the sensors: the loop's true ν, handed to the sensor stage in the
measured vector, is replaced by garbage (``nu_garbage_sensor``) before the suite measures. Under
a real suite (and with a filter) every controller's command sequence must be unchanged, bit for
bit: the ν block holds only what the DVL and gyros measured or the filter's ν̂. Under ``ideal``
sensing the same garbage must change the commands of every controller that reads ν — the
positive control that shows the probe reaches the controllers (this is the leak the test
catches when it is re-introduced under a real suite).
"""

import dataclasses

import numpy as np
import pytest

from vfoadr.compare.baselines import get_baseline
from vfoadr.compare.compare import reference_twin
from vfoadr.engine import run_batch
from vfoadr.errors import ParameterError
from vfoadr.scenarios import load_scenario

#: 500 steps of 0.02 s, short enough for the Python loop; the drift compensation switched in
#: early so that ``vfo-measured-nu``'s measured ε reaches its command within the horizon.
SHORT = {
    "simulation.t_final": 10.0,
    "simulation.decimation": 1,
    "metrics.windows": [[5.0, 10.0]],
    "metrics.sup": [5.0, 10.0],
    "controller.schedule.t_switch": 1.0,
    "controller.schedule.time_constant": 1.0,
}
#: (sensor suite, navigation filter) of real sensing; ``mocap`` measures η only, so its filter
#: runs on ``mocap-imu`` (the filter needs something to propagate with).
REAL = [("mocap-imu", "eskf"), ("auv-nav", "none"), ("auv-nav", "eskf")]
CONTROLLERS = ("vfo-adr", "vfo-measured-nu", "alos", "gvf")
READS_NU = ("vfo-measured-nu", "alos", "gvf")
GARBAGE = "nu_garbage_sensor"


#: The REMUS block before the actuator-aware one: the default's command_limit reads ν, so where
#: nothing measures ν VFO-ADR with it is refused (the command_limit cases below check that).
LEGACY = {"controller.preset": "remus100-legacy"}


def _cases(suite, nav):
    b = load_scenario(
        "remus-helix-nav", {**SHORT, **LEGACY, "sensors.suite": suite, "navigation.filter": nav}
    ).build()
    twin = reference_twin(b)
    pairs = []
    for name in CONTROLLERS:
        comp, params = get_baseline(name).make(b, twin)
        honest = b.case(params, comp)
        probed = dataclasses.replace(
            honest,
            components=dataclasses.replace(honest.components, sensor=GARBAGE),
        )
        pairs.append((name, honest, probed))
    return pairs


def _commands(cases, complete=True):
    br = run_batch(cases, log=True, decimation=1, engine="python")
    if complete:
        assert br.status == ["completed"] * len(cases), br.reasons
    return [np.asarray(r["tau"]) for r in br.results], br.status


@pytest.mark.parametrize(("suite", "nav"), REAL)
def test_perturbing_the_truth_after_the_sensors_changes_no_command(suite, nav):
    pairs = _cases(suite, nav)
    taus, _ = _commands([c for _, h, p in pairs for c in (h, p)])
    for i, (name, _, _) in enumerate(pairs):
        honest, probed = taus[2 * i], taus[2 * i + 1]
        assert honest.shape[0] == 501 and np.all(np.isfinite(honest))
        np.testing.assert_array_equal(probed, honest, err_msg=f"{name} under {suite}+{nav}")


def test_a_suite_that_measures_no_velocity_passes_none_even_past_the_preflight(monkeypatch):
    # mocap measures η only: a controller that reads ν is refused before the run (below);
    # with that refusal bypassed the suite itself must still hand over no truth (ν read as 0),
    # so the garbage changes nothing (the runs may stop: what matters is that both are alike)
    import vfoadr.engine._run as run_mod

    monkeypatch.setattr(run_mod, "check_velocity_source", lambda case: None)
    pairs = _cases("mocap", "none")
    taus, status = _commands([c for _, h, p in pairs for c in (h, p)], complete=False)
    for i, (name, _, _) in enumerate(pairs):
        assert status[2 * i] == status[2 * i + 1], name
        assert taus[2 * i].shape[0] > 1
        np.testing.assert_array_equal(taus[2 * i + 1], taus[2 * i], err_msg=name)


@pytest.mark.parametrize("name", READS_NU)
def test_a_controller_that_reads_nu_is_refused_where_nothing_measures_it(name):
    pairs = dict((n, h) for n, h, _ in _cases("mocap", "none"))
    with pytest.raises(ParameterError) as err:
        run_batch([pairs[name]], engine="python")
    assert err.value.name == "navigation.filter"
    assert 'filter = "eskf"' in str(err.value) and "dvl" in str(err.value)
    run_batch([pairs["vfo-adr"]], engine="python")  # VFO-ADR reads η only: it runs


def test_the_command_limit_reads_nu_so_it_is_refused_where_nothing_measures_it():
    # its box is taken at the measured ν (SPEC §14.8): under mocap that would be ν = 0, no fins
    pairs = dict((n, h) for n, h, _ in _cases("mocap", "none"))
    limited = dataclasses.replace(
        pairs["vfo-adr"], params=dataclasses.replace(pairs["vfo-adr"].params, command_limit=1.0)
    )
    with pytest.raises(ParameterError) as err:
        run_batch([limited], engine="python")
    assert err.value.name == "navigation.filter"


def test_under_ideal_sensing_the_probe_reaches_every_controller_that_reads_nu():
    pairs = _cases("ideal", "none")
    taus, _ = _commands([c for _, h, p in pairs for c in (h, p)])
    for i, (name, _, _) in enumerate(pairs):
        honest, probed = taus[2 * i], taus[2 * i + 1]
        if name in READS_NU:
            assert np.abs(probed - honest).max() > 1e-6, name
        else:  # VFO-ADR reads η only
            np.testing.assert_array_equal(probed, honest)


#: The paper's noise model: white noise on η only (0.1 mm / 0.05 mrad, paper-robustness's).
ETA_NOISE = {"disturbances.noise.white_std": [1e-4, 1e-4, 1e-4, 5e-5, 5e-5, 5e-5]}


def _noise_cases(names=CONTROLLERS):
    b = load_scenario("remus-helix", {**SHORT, **ETA_NOISE, **LEGACY}).build()
    twin = reference_twin(b)
    out = {}
    for name in names:
        comp, params = get_baseline(name).make(b, twin)
        honest = b.case(params, comp)
        probed = dataclasses.replace(
            honest,
            components=dataclasses.replace(honest.components, sensor="nu_garbage_eta_noise"),
        )
        out[name] = (honest, probed)
    return out


@pytest.mark.parametrize("name", [*READS_NU, "command_limit"])
def test_under_the_eta_noise_model_a_controller_that_reads_nu_is_refused(name):
    # the noise model measures η only and the loop would hand the true ν: refused before the run
    cases = _noise_cases(["vfo-adr", "vfo-measured-nu", "alos", "gvf"])
    if name == "command_limit":
        honest = cases["vfo-adr"][0]
        case = dataclasses.replace(
            honest, params=dataclasses.replace(honest.params, command_limit=1.0)
        )
    else:
        case = cases[name][0]
    with pytest.raises(ParameterError) as err:
        run_batch([case], engine="python")
    assert err.value.name == "disturbances.noise"
    msg = str(err.value)
    assert "mocap-imu" in msg and 'filter = "eskf"' in msg and "\n" not in msg
    run_batch([cases["vfo-adr"][0]], engine="python")  # VFO-ADR reads η only: it runs


def test_a_noise_free_noise_table_is_ideal_sensing_and_refuses_nothing():
    zero = {"disturbances.noise.white_std": [0.0] * 6}
    b = load_scenario("remus-helix", {**SHORT, **zero}).build()
    comp, params = get_baseline("alos").make(b, reference_twin(b))
    br = run_batch([b.case(params, comp)], engine="python")
    assert br.status == ["completed"]


def test_under_the_eta_noise_model_the_controllers_that_run_read_no_true_nu(monkeypatch):
    # VFO-ADR (and its ablation vfo) read η only: the garbage in the ν block changes nothing,
    # bit for bit; a reader, with the preflight that refuses it bypassed, sees it (positive
    # control: under the noise model the block the probe writes is the truth ALOS would read)
    import vfoadr.engine._run as run_mod

    monkeypatch.setattr(run_mod, "check_velocity_source", lambda case: None)
    cases = _noise_cases(("vfo-adr", "vfo", "alos"))
    taus, _ = _commands([c for pair in cases.values() for c in pair])
    for i, name in enumerate(cases):
        honest, probed = taus[2 * i], taus[2 * i + 1]
        assert honest.shape[0] == 501 and np.all(np.isfinite(honest))
        if name == "alos":
            assert np.abs(probed - honest).max() > 1e-6
        else:
            np.testing.assert_array_equal(probed, honest, err_msg=name)
