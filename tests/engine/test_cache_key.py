"""The compiled loop's cache key covers the code a process has loaded, not only the files' text.

A process that imported a module before its file was edited must not store its (old) machine code
under the key of the new text: the key includes a fingerprint of the loaded functions and
layouts, which such a process computes differently from a fresh one.
"""

import os
import subprocess
import sys
import types

import pytest

from vfoadr.core import remus_actuated
from vfoadr.core.layout import Layout
from vfoadr.engine._components import loaded_fingerprint


@pytest.mark.slow
def test_fingerprint_is_the_same_in_a_fresh_process():
    # two fresh processes with different hash seeds: no address or hash order enters the key
    # (this process may have loaded other code by now: a long test session patches modules)
    code = (
        "from vfoadr.core import remus_actuated as m\n"
        "from vfoadr.engine._components import loaded_fingerprint as f\n"
        "print(f(m))"
    )
    keys = []
    for seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
        )
        keys.append(out.stdout.strip())
    assert keys[0] == keys[1] and len(keys[0]) == 64


def test_fingerprint_follows_the_loaded_code_and_layouts(monkeypatch):
    before = loaded_fingerprint(remus_actuated)

    def command(P, grid, t, x, u, ua, lg):  # another body under the same name
        ua[0] = 0.0

    command.__module__ = remus_actuated.__name__
    monkeypatch.setattr(remus_actuated, "command", command)
    changed_code = loaded_fingerprint(remus_actuated)
    assert changed_code != before
    monkeypatch.undo()
    assert loaded_fingerprint(remus_actuated) == before
    monkeypatch.setattr(remus_actuated, "ROW", Layout("X", [("A", 1)]))
    assert loaded_fingerprint(remus_actuated) != before


def test_functions_of_other_modules_do_not_count():
    m = types.ModuleType("fake_mod")
    m.f = len  # a builtin imported by name: not this module's code
    empty = loaded_fingerprint(types.ModuleType("fake_mod"))
    assert loaded_fingerprint(m) == empty
