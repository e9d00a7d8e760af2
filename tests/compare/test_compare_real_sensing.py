"""The built-in comparisons under real sensing (remus-compare-nav, paper-compare-mocap).

Each is its ideal-sensing twin's settings on the scenario with real sensors and the navigation
filter: the table names the sensing and shows the filter's floor, every controller reads the
filter's estimate and nothing of the truth (the perturb-the-truth probe of
``tests/sensors/test_no_truth_leak.py``), and the study comparison that goes with each gives
every controller, run by run, the same drawn scenario and the same navigation.
"""

import dataclasses
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from vfoadr.cli import main
from vfoadr.compare import load_comparison
from vfoadr.compare.baselines import get_baseline
from vfoadr.compare.compare import reference_twin, sensing_of, study_cases
from vfoadr.engine import run_batch
from vfoadr.errors import ParameterError
from vfoadr.scenarios import load_scenario
from vfoadr.studies import load_study

#: name → (ideal twin, scenario, sensing, study of the same sensing)
REAL = {
    "remus-compare-nav": (
        "remus-compare",
        "remus-helix-nav",
        "sensors: auv-nav; navigation filter: eskf",
        "remus-robustness-nav",
    ),
    "paper-compare-mocap": (
        "paper-compare",
        "paper-helix-mocap",
        "sensors: mocap-imu; navigation filter: eskf",
        "paper-robustness-mocap-nav",
    ),
}
#: short runs: remus-helix's windows are fixed, the paper's scale with the horizon
SHORT = {
    "remus-compare-nav": {
        "simulation.t_final": 10.0,
        "metrics.windows": [[5.0, 10.0]],
        "metrics.sup": [5.0, 10.0],
    },
    "paper-compare-mocap": {"simulation.t_final": 1.0},
}
#: 500 steps of each (h = 0.02 s and 0.001 s), short enough for the Python loop
PROBE = {**SHORT, "paper-compare-mocap": {"simulation.t_final": 0.5}}
FIVE = ["vfo-adr", "vfo", "vfo-measured-nu", "alos", "gvf"]


def _toml(name):
    text = (resources.files("vfoadr.compare") / "builtin" / f"{name}.toml").read_text("utf-8")
    return tomllib.loads(text)


@pytest.mark.parametrize("name", REAL)
def test_it_loads_is_listed_and_keeps_its_ideal_twins_settings(name, capsys):
    twin, scenario, _, _ = REAL[name]
    spec, scen = load_comparison(name)
    assert spec.name == name and scen == scenario
    ideal, real = _toml(twin), _toml(name)
    for key in ("threshold", "set", "tuning", "controllers"):
        assert real.get(key) == ideal.get(key), key
    assert main(["list"]) == 0
    assert name in capsys.readouterr().out


def _short_run(name, tmp_path):
    sets = [f"{k}={v}" for k, v in SHORT[name].items()]
    argv = ["compare", name, "--no-figures", "-o", str(tmp_path / "o")]
    for s in sets:
        argv += ["--set", s]
    return main(argv)


@pytest.mark.parametrize("name", REAL)
def test_a_short_run_gives_every_controller_the_sensing_and_the_floor(name, tmp_path, capsys):
    assert _short_run(name, tmp_path) == 0
    out, err = capsys.readouterr()
    sensing = REAL[name][2]
    assert sensing in err.splitlines()[0]
    head, _, *rows = out.splitlines()
    assert "RMS nav δp" in head
    assert [r.split()[0] for r in rows] == FIVE
    md = (tmp_path / "o" / "compare.md").read_text("utf-8")
    assert sensing in md and "RMS nav δp" in md
    import pandas as pd

    table = pd.read_csv(tmp_path / "o" / "compare.csv")
    assert list(table["controller"]) == FIVE and list(table["status"]) == ["ok"] * 5
    floor = table["nav_position_rms"].astype(float)
    assert np.all((floor > 1e-6) & (floor < 5.0))  # a real filter: neither exact nor lost


def _probe_pairs(name):
    spec, scen = load_comparison(name)
    built = load_scenario(scen, {**spec.set, **PROBE[name]}).build()
    twin = reference_twin(built)
    pairs = []
    for ctrl in FIVE:
        comp, params = get_baseline(ctrl).make(built, twin, spec.tuning.get(ctrl))
        honest = built.case(params, comp)
        probed = dataclasses.replace(
            honest, components=dataclasses.replace(honest.components, sensor="nu_garbage_sensor")
        )
        pairs.append((ctrl, honest, probed))
    return built, pairs


@pytest.mark.parametrize("name", REAL)
def test_every_controller_reads_the_filters_estimate_and_no_truth(name, monkeypatch):
    # the true ν the loop hands the sensors replaced by garbage: no command changes, bit for bit
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parent.parent / "sensors"))
    built, pairs = _probe_pairs(name)
    assert built.navigation is not None and sensing_of(built) == REAL[name][2]
    br = run_batch(
        [c for _, h, p in pairs for c in (h, p)], log=True, decimation=1, engine="python"
    )
    assert br.status == ["completed"] * 10, br.reasons
    taus = [np.asarray(r["tau"]) for r in br.results]
    for i, (ctrl, _, _) in enumerate(pairs):
        honest, probed = taus[2 * i], taus[2 * i + 1]
        assert honest.shape[0] == 501 and np.all(np.isfinite(honest))
        np.testing.assert_array_equal(probed, honest, err_msg=f"{ctrl} in {name}")
        view = np.asarray(br.results[2 * i]["nav_error"])[1:, :3]
        assert np.abs(view).max() > 0  # the controller read an estimate, not the true pose


@pytest.mark.parametrize("name", REAL)
def test_its_study_gives_every_controller_the_same_draws_and_navigation(name):
    _, scen, sensing, study_name = REAL[name]
    spec, _ = load_comparison(name)
    study = load_study(study_name)
    assert study.study.base == scen
    planned = study_cases(study, FIVE, tuning=spec.tuning, draws=2)
    assert planned.sensing() == (sensing,) and len(planned.runs) == 2
    for k, b in enumerate(planned.built):
        assert b.navigation is not None
        for ctrl in FIVE:
            case = planned.cases[ctrl][k]
            assert case.navigation is b.navigation
            assert repr(case.measurement) == repr(b.measurement_model())  # suite, seed alike
    seeds = [planned.cases["vfo-adr"][k].measurement.seed for k in range(2)]
    assert seeds[0] != seeds[1]  # each draw its own sensor seed, the same for every controller


def test_draws_is_checked_and_the_cli_needs_a_study(tmp_path, capsys):
    study = load_study("remus-robustness-nav-aware")
    with pytest.raises(ParameterError, match="draws"):
        study_cases(study, "vfo-adr", draws=0)
    argv = ["compare", "remus-compare-nav", "--draws", "3", "-o", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "--draws" in capsys.readouterr().err
    argv += ["--study", "remus-robustness-nav-aware", "--draws", "201"]
    assert main(argv) == 2
    assert not (tmp_path / "o").exists()


def test_the_eta_noise_study_is_refused_for_the_readers_of_nu_before_any_run(tmp_path, capsys):
    # paper-robustness measures η with the paper's white noise: the baselines and
    # vfo-measured-nu would read the true ν, so the study comparison is refused, nothing written
    out = tmp_path / "o"
    argv = ["compare", "paper-compare", "--study", "paper-robustness", "--draws", "1"]
    argv += ["--no-figures", "-o", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "disturbances.noise" in err[-1] and "mocap-imu" in err[-1]
    assert "ran" not in "\n".join(err)  # refused before the comparison's own runs
    assert not out.exists()


@pytest.mark.parametrize(
    ("scenario", "noted"), [("circle-synthetic", True), ("line-synthetic", False)]
)
def test_the_cli_says_when_the_study_is_not_the_comparisons_scenario(
    scenario, noted, tmp_path, capsys
):
    # the study runs its own base (line-synthetic): said on a comparison of another scenario
    out = tmp_path / "o"
    argv = ["compare", scenario, "--controllers", "vfo-adr", "--set", "simulation.t_final=3"]
    study = Path(__file__).resolve().parents[2] / "examples" / "small-study.toml"
    argv += ["--study", str(study), "--draws", "2", "--no-figures", "-o", str(out)]
    assert main(argv) == 0
    err = capsys.readouterr().err
    note = "note: the study runs its own base scenario (line-synthetic; sensors: ideal;"
    assert (note in err) is noted
    md = (out / "compare_study.md").read_text("utf-8")
    assert md.startswith("# small: 2 runs per controller")
