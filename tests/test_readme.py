"""The README and the docs pages run as printed: every ``vfoadr`` command of their shell blocks.

Each command is taken from the page's text itself and run in a scratch folder (one per page, the
commands in order, so a resume follows its run) holding a copy of ``examples/``, so a command that
stops working, or an example that drifts from the page, fails here. The README's commands are in
the contributor suite; the guide pages' (studies, comparisons, tunings: minutes) are marked slow
and run by CI's second step. A ``text`` block holds commands that are shown, not run.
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
# the pages whose shell blocks are run (SPEC and the generated references hold none)
PAGES = sorted(
    p
    for p in (ROOT / "docs").rglob("*.md")
    if "_build" not in p.parts and p.name != "SPEC.md" and "reference" not in p.parts
)


def _blocks(lang: str, text: str = README) -> list[str]:
    parts = text.split(f"```{lang}\n")[1:]
    return [p.split("```", 1)[0] for p in parts]


def _commands(text: str = README) -> list[str]:
    cmds = []
    for block in _blocks("bash", text):
        for line in block.splitlines():
            for piece in line.split("&&"):
                words = shlex.split(piece, comments=True)
                if words and words[0] == "vfoadr":
                    cmds.append(shlex.join(words))
    return cmds


COMMANDS = _commands()


PAGE_COMMANDS = [
    (page.relative_to(ROOT).as_posix(), cmd)
    for page in PAGES
    for cmd in _commands(page.read_text("utf-8"))
]


def test_the_readme_has_commands():
    assert len(COMMANDS) >= 5
    assert "vfoadr run paper-helix" in COMMANDS
    assert len(README.splitlines()) <= 150  # two screens; the rest lives in the docs pages


def test_the_pages_have_commands():
    pages = {page for page, _ in PAGE_COMMANDS}
    assert {"docs/guide/studies.md", "docs/comparisons.md", "docs/guide/robot.md"} <= pages


def _run_in(work_name: str, cmd: str, tmp_path_factory, monkeypatch, capsys) -> None:
    work = tmp_path_factory.getbasetemp() / work_name
    if not work.exists():
        work.mkdir()
        shutil.copytree(ROOT / "examples", work / "examples")
    monkeypatch.chdir(work)
    rc = main(shlex.split(cmd)[1:])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "Traceback" not in cap.err


@pytest.mark.parametrize("cmd", COMMANDS)
def test_readme_command_runs_as_printed(cmd, tmp_path_factory, monkeypatch, capsys):
    _run_in("readme", cmd, tmp_path_factory, monkeypatch, capsys)


@pytest.mark.slow
@pytest.mark.parametrize(("page", "cmd"), PAGE_COMMANDS)
def test_page_command_runs_as_printed(page, cmd, tmp_path_factory, monkeypatch, capsys):
    name = "page-" + page.replace("/", "-").removesuffix(".md")
    _run_in(name, cmd, tmp_path_factory, monkeypatch, capsys)


def test_readme_scenario_file_is_the_shipped_example_and_valid():
    jsonschema = pytest.importorskip("jsonschema")
    import tomllib

    block = _blocks("toml")[0]
    assert block in (ROOT / "examples" / "my-circle.toml").read_text("utf-8")
    data = tomllib.loads(block)
    jsonschema.validate(data, json.loads(scenario_json_schema()))
    assert scenario_from_dict(data).build().t_final == 60.0
