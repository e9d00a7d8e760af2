"""The README runs as printed: every ``vfoadr`` command of its shell blocks, its scenario file.

Each command is taken from the README text itself and run in a scratch folder holding a copy of
``examples/``, so a command that stops working, or an example that drifts from the README, fails
here.
"""

import json
import shlex
import shutil
from pathlib import Path

import pytest

from vfoadr.cli import main
from vfoadr.scenarios import scenario_json_schema
from vfoadr.scenarios.loader import scenario_from_dict

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text("utf-8")


def _blocks(lang: str) -> list[str]:
    parts = README.split(f"```{lang}\n")[1:]
    return [p.split("```", 1)[0] for p in parts]


def _commands() -> list[str]:
    cmds = []
    for block in _blocks("bash"):
        for line in block.splitlines():
            for piece in line.split("&&"):
                words = shlex.split(piece, comments=True)
                if words and words[0] == "vfoadr":
                    cmds.append(shlex.join(words))
    return cmds


COMMANDS = _commands()


def test_the_readme_has_commands():
    assert len(COMMANDS) >= 9
    assert "vfoadr run paper-helix" in COMMANDS


@pytest.mark.slow
@pytest.mark.parametrize("cmd", COMMANDS)
def test_readme_command_runs_as_printed(cmd, tmp_path_factory, monkeypatch, capsys):
    # one scratch folder for all commands, in order: a resume follows its run
    work = tmp_path_factory.getbasetemp() / "readme"
    if not work.exists():
        work.mkdir()
        shutil.copytree(ROOT / "examples", work / "examples")
    monkeypatch.chdir(work)
    rc = main(shlex.split(cmd)[1:])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "Traceback" not in cap.err


def test_readme_scenario_file_is_the_shipped_example_and_valid():
    jsonschema = pytest.importorskip("jsonschema")
    import tomllib

    block = _blocks("toml")[0]
    assert block in (ROOT / "examples" / "my-circle.toml").read_text("utf-8")
    data = tomllib.loads(block)
    jsonschema.validate(data, json.loads(scenario_json_schema()))
    assert scenario_from_dict(data).build().t_final == 60.0
