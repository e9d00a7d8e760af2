"""One version: pyproject.toml, ``vfoadr.__version__``, ``vfoadr --version`` and the changelog."""

import re
import tomllib
from pathlib import Path

import vfoadr
from vfoadr.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_the_version_is_one_number(capsys):
    project = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))["project"]
    assert project["version"] == vfoadr.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", vfoadr.__version__)
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"vfoadr {vfoadr.__version__}"


def test_the_changelog_names_the_version():
    text = (ROOT / "CHANGELOG.md").read_text("utf-8")
    released = re.findall(r"^## \[(\d+\.\d+\.\d+)\] - \d{4}-\d{2}-\d{2}$", text, flags=re.M)
    assert "## [Unreleased]" in text  # Keep a Changelog: the next changes go here
    assert released and released[0] == vfoadr.__version__  # the newest release first
