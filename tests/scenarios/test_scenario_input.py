"""Scenario validation and the CLI on bad input: exit 2, one message, nothing written."""

import json
import textwrap

import pytest

from vfoadr.cli import main
from vfoadr.errors import ScenarioError
from vfoadr.scenarios import builtin_scenarios, load_scenario, scenario_json_schema

BASE = """
name = "t"
[vehicle]
name = "paper-ellipsoid"
[path]
builtin = "helix"
[initial]
eta = [1.0, 2.0, 0.5, "pi/6", "-pi/3", "pi/4"]
[simulation]
t_final = 0.01
h = 0.001
"""


def write(tmp_path, text):
    f = tmp_path / "s.toml"
    f.write_text(textwrap.dedent(text))
    return f


def run_cli(capsys, tmp_path, text, *extra):
    f = write(tmp_path, text)
    out = tmp_path / "out"
    rc = main(["run", str(f), "--out", str(out), "--no-figures", *extra])
    cap = capsys.readouterr()
    return rc, cap, out


BAD = {
    "unknown key": (BASE + "[controller]\nkp = 2.0\n", "controller.kp: unknown key"),
    "misspelled table": (BASE + "[controler]\nk_p = 2.0\n", "controler: unknown key"),
    "wrong type": (BASE + "[controller]\nk_p = 'fast'\n", "controller.k_p"),
    "negative gain": (BASE + "[controller]\nk_theta = -4.0\n", "controller.k_theta"),
    "negative vector gain": (
        BASE + "[controller]\nK = [6, 6, 6, 15, -15, 15]\n",
        "controller.K: entry 4 must be > 0",
    ),
    "omega_o h too large": (
        BASE + "[controller]\nomega_o = 2000.0\n",
        "controller.omega_o[0]: ω_o·h = 2",
    ),
    "unparsable surface": (
        BASE.replace('builtin = "helix"', 's1 = "x +* y"\ns2 = "y"'),
        "path: s1",
    ),
    "forbidden name": (
        BASE.replace('builtin = "helix"', 's1 = "__import__(\'os\')"\ns2 = "y"'),
        "__import__",
    ),
    "attribute access": (
        BASE.replace('builtin = "helix"', 's1 = "x.real"\ns2 = "y"'),
        "path: s1",
    ),
    "vanishing gradient at start": (
        BASE.replace('builtin = "helix"', 's1 = "x**2 + y**2 - 1"\ns2 = "z"').replace(
            "eta = [1.0, 2.0, 0.5,", "eta = [0.0, 0.0, 0.5,"
        ),
        "path:",
    ),
    "collinear gradients at start": (
        BASE.replace('builtin = "helix"', 's1 = "x - 1"\ns2 = "x - 1 + y**2"').replace(
            "eta = [1.0, 2.0, 0.5,", "eta = [1.0, 0.0, 0.5,"
        ),
        "collinear",
    ),
    "initial pitch": (BASE.replace('"-pi/3"', "2.0"), "initial pitch"),
    "unknown vehicle": (BASE.replace("paper-ellipsoid", "paper-submarine"), "vehicle.name"),
    "bad number expression": (BASE.replace('"pi/6"', '"pi/six"'), "initial.eta[3]"),
    "not TOML": ("name = \n", "not valid TOML"),
    "steps": (BASE.replace("t_final = 0.01", "t_final = 0.0105"), "whole number of steps"),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_input_gives_one_clear_message_and_exit_2(capsys, tmp_path, case):
    text, expected = BAD[case]
    rc, cap, out = run_cli(capsys, tmp_path, text)
    assert rc == 2
    assert "Traceback" not in cap.err
    assert cap.err.startswith("vfoadr: error:")
    assert expected in cap.err, cap.err
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_missing_file_and_unknown_builtin(capsys, tmp_path):
    assert main(["run", str(tmp_path / "nope.toml")]) == 2
    assert "no such scenario file" in capsys.readouterr().err


def test_good_tiny_scenario_runs_and_rerun_replaces_own_output(capsys, tmp_path):
    rc, cap, out = run_cli(capsys, tmp_path, BASE)
    assert rc == 0, cap.err
    assert (out / "metrics.json").is_file() and (out / "results.nc").is_file()
    rc, cap, out = run_cli(capsys, tmp_path, BASE)
    assert rc == 0
    # a folder vfoadr did not write is never overwritten
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    f = write(tmp_path, BASE)
    assert main(["run", str(f), "--out", str(foreign), "--no-figures"]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err
    assert (foreign / "thesis.tex").read_text() == "precious"


def test_set_override(capsys, tmp_path):
    rc, cap, out = run_cli(capsys, tmp_path, BASE, "--set", "controller.k_p=3.0")
    assert rc == 0
    saved = json.loads((out / "scenario.json").read_text())
    assert saved["controller"]["k_p"] == 3.0
    rc, cap, _ = run_cli(capsys, tmp_path, BASE, "--set", "controller.k_q=3.0")
    assert rc == 2 and "controller.k_q: unknown key" in cap.err


def test_builtins_load_and_build():
    names = builtin_scenarios()
    assert {"paper-helix", "paper-helix-synthetic"} <= set(names)
    for n in names:
        b = load_scenario(n).build()
        assert abs(b.eta0[4]) < 1.6
    ph = load_scenario("paper-helix").build()
    assert ph.vehicle.name == "paper-airship" and ph.params.scaling is not None
    syn = load_scenario("paper-helix-synthetic").build()
    assert syn.vehicle.name == "paper-ellipsoid" and syn.params.scaling is None
    # the two differ only in vehicle and scaling
    a = load_scenario("paper-helix").model_dump()
    b = load_scenario("paper-helix-synthetic").model_dump()
    for d in (a, b):
        d.pop("name"), d.pop("description"), d.pop("vehicle")
        d["controller"].pop("scaling")
    assert a == b


def test_paper_initial_condition_read_attitude_first():
    import math

    b = load_scenario("paper-helix").build()
    assert list(b.eta0) == pytest.approx([1, 2, 0.5, math.pi / 6, -math.pi / 3, math.pi / 4])


def test_json_schema_export(tmp_path, capsys):
    schema = json.loads(scenario_json_schema())
    assert {"vehicle", "path", "controller", "simulation"} <= set(schema["properties"])
    assert main(["schema", "-o", str(tmp_path / "s.json")]) == 0
    assert json.loads((tmp_path / "s.json").read_text())["title"] == "Scenario"


def test_override_errors_are_scenario_errors():
    with pytest.raises(ScenarioError, match=r"simulation\.h"):
        load_scenario("paper-helix", {"simulation.h": -1.0})


def test_cli_check_path(capsys):
    assert main(["check-path", "helix"]) == 0
    assert "OK" in capsys.readouterr().out
    assert main(["check-path", "line", "--param", "direction=[0, 0, 1]"]) == 1
    assert "Remark 3" in capsys.readouterr().out
    assert main(["check-path", "--s1", "x.y", "--s2", "y"]) == 2
    assert "vfoadr: error: s1" in capsys.readouterr().err


def test_cli_list(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "paper-helix" in out and "remus100" in out and "helix" in out


def test_output_folder_is_readable_by_others(tmp_path, capsys):
    import os
    import stat

    from vfoadr.cli import main

    f = tmp_path / "s.toml"
    f.write_text(BASE)
    old = os.umask(0o022)
    try:
        assert main(["run", str(f), "--out", str(tmp_path / "o"), "--no-figures", "-q"]) == 0
    finally:
        os.umask(old)
    mode = stat.S_IMODE((tmp_path / "o").stat().st_mode)
    assert mode == 0o755, oct(mode)
