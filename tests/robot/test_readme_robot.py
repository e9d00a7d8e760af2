"""The robot guide's two-terminal software-in-the-loop commands run as printed, side by side.

``tests/test_readme.py`` runs the pages' ``bash`` blocks one after the other; the ``sh`` block
of the robot guide (``docs/guide/robot.md``) is a node that runs until Ctrl-C and a vehicle that
needs it, so it runs here: both commands at once, as printed, then SIGINT to the node.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds")
pytest.importorskip("mcap_ros2")

from _procs import interrupt, kill, spawn

GUIDE = (Path(__file__).resolve().parents[2] / "docs" / "guide" / "robot.md").read_text("utf-8")


def _sh_commands() -> list[list[str]]:
    blocks = [b.split("```", 1)[0] for b in GUIDE.split("```sh\n")[1:]]
    return [shlex.split(line) for b in blocks for line in b.splitlines() if line.strip()]


def test_the_sh_block_is_a_node_and_a_sim_node():
    cmds = _sh_commands()
    assert [c[:2] for c in cmds] == [["vfoadr", "node"], ["vfoadr", "sim-node"]]


@pytest.mark.slow
def test_readme_two_terminal_sil_runs_as_printed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    node_cmd, sim_cmd = _sh_commands()
    node = spawn(*node_cmd[1:])
    sim = spawn(*sim_cmd[1:])
    try:
        out, err = sim.communicate(timeout=90)
        rc, _, nerr = interrupt(node)
    finally:
        kill(sim)
        kill(node)
    assert sim.returncode == 0, err
    assert rc == 0, nerr
    assert json.loads(out.strip().splitlines()[-1])["stopped"] is None
    assert (tmp_path / "sil.nc").is_file() and (tmp_path / "sil.mcap").is_file()
