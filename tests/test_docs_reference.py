"""The generated reference pages cover what they are generated from.

The docs build writes the CLI page from the console script's parsers and the scenario-file page
from the schema (``docs/_ext/vfoadr_reference.py``); here every command and every key is checked
to appear, so a new command or key cannot be missing from the site.
"""

import importlib.util
import json
from pathlib import Path

from vfoadr.cli import _parser
from vfoadr.scenarios import scenario_json_schema

EXT = Path(__file__).resolve().parent.parent / "docs" / "_ext" / "vfoadr_reference.py"
_spec = importlib.util.spec_from_file_location("vfoadr_reference", EXT)
assert _spec is not None and _spec.loader is not None
ref = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ref)


def test_cli_page_has_every_command_and_option():
    text = ref.cli_markdown()
    stack = [("vfoadr", _parser())]
    seen = 0
    while stack:
        name, parser = stack.pop()
        assert f"`{name}`" in text or name == "vfoadr", name
        for action in parser._actions:
            for flag in action.option_strings:
                assert flag in text, (name, flag)
        for sub_name, sub in ref._subcommands(parser):
            stack.append((f"{name} {sub_name}", sub))
            seen += 1
    assert seen >= 10  # run, check-path, schema, study ..., compare, list, tune, node, sil


def test_scenario_page_has_every_table_and_key():
    schema = json.loads(scenario_json_schema())
    text = ref.scenario_markdown()
    for node in [schema, *schema["$defs"].values()]:
        for key, prop in node.get("properties", {}).items():
            assert f"| `{key}` |" in text, key
            if prop.get("description"):
                assert ref._plain(prop["description"]) in text, key
    for table in ("`[controller]`", "`[sensors.imu]`", "`[navigation]`", "`[controller.scaling]`"):
        assert f"## {table}" in text or f"{table}," in text, table


def test_scenario_page_shows_ranges_and_defaults():
    text = ref.scenario_markdown()
    row = next(line for line in text.splitlines() if line.startswith("| `t_final` |"))
    assert "`100.0`" in row and "> 0" in row and "≤ 1e+07" in row and "(s)" in row
