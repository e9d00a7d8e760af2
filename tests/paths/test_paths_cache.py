"""The symbolic work of an expression path is done once per (s1, s2, params) in a process."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import sympy

from vfoadr.errors import PathError
from vfoadr.paths import ExpressionPath, _expression, _numeric_cache, helix

S1, S2 = "-x + sin(q*z) + w*y", "-y + cos(q*z)"


@pytest.fixture
def counted(monkeypatch: pytest.MonkeyPatch, tmp_path) -> dict[str, int]:
    """Counts sympy.diff and sympy.lambdify calls made by the path module (caches emptied)."""
    monkeypatch.setenv("VFOADR_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(_numeric_cache, "_MEMO", {})
    calls = {"diff": 0, "lambdify": 0}
    diff, lambdify = sympy.diff, sympy.lambdify

    def counting_diff(*args, **kwargs):
        calls["diff"] += 1
        return diff(*args, **kwargs)

    def counting_lambdify(*args, **kwargs):
        calls["lambdify"] += 1
        return lambdify(*args, **kwargs)

    monkeypatch.setattr(sympy, "diff", counting_diff)
    monkeypatch.setattr(sympy, "lambdify", counting_lambdify)
    _expression._compiled.cache_clear()
    yield calls
    _expression._compiled.cache_clear()


def test_the_same_path_twice_does_the_sympy_work_once(counted: dict[str, int]) -> None:
    a = ExpressionPath(S1, S2, {"q": 3.0, "w": 0.5}, name="a")
    work = dict(counted)
    # the math and the numpy functions, both kept for later processes
    assert work["diff"] > 0 and work["lambdify"] == 2
    b = ExpressionPath(S1, S2, {"w": 0.5, "q": 3.0}, name="b", sigma=-1)  # other order, name
    assert counted == work  # nothing redone
    assert a.sympy_derivatives == b.sympy_derivatives
    assert (b.name, b.sigma) == ("b", -1) and (a.name, a.sigma) == ("a", 1)
    p = np.array([0.3, -0.2, 0.7])
    for x, y in zip(a.evaluate(p), b.evaluate(p), strict=True):
        np.testing.assert_array_equal(x, y)
    pts = np.random.default_rng(0).standard_normal((5, 3))
    a.evaluate_many(pts)
    assert counted["lambdify"] == 2  # the numpy function, made once for both
    for x, y in zip(a.evaluate_many(pts), b.evaluate_many(pts), strict=True):
        np.testing.assert_array_equal(x, y)
    assert counted["lambdify"] == 2


def test_other_text_or_parameters_are_other_entries(counted: dict[str, int]) -> None:
    a = ExpressionPath(S1, S2, {"q": 3.0, "w": 0.5})
    b = ExpressionPath(S1, S2, {"q": 3.0, "w": 0.25})
    c = ExpressionPath(S1 + " + 0", S2, {"q": 3.0, "w": 0.5})
    assert counted["lambdify"] == 6  # two functions each
    p = [0.1, 0.2, 0.3]
    assert a.evaluate(p)[0][0] != b.evaluate(p)[0][0]
    np.testing.assert_array_equal(a.evaluate(p)[0], c.evaluate(p)[0])


def test_errors_are_not_cached(counted: dict[str, int]) -> None:
    for _ in range(2):
        with pytest.raises(PathError, match="s2"):
            ExpressionPath("-x", "import os", {})
    assert _expression._compiled.cache_info().currsize == 0


def test_built_in_paths_share_and_still_pickle() -> None:
    a, b = helix(4.0), helix(4.0)
    assert a._scalar is b._scalar
    back = pickle.loads(pickle.dumps(a))
    assert back._scalar is a._scalar and back.name == "helix"


def test_a_later_process_builds_the_path_without_sympy(tmp_path) -> None:
    import os
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from vfoadr.paths import ExpressionPath\n"
        f"p = ExpressionPath({S1!r}, {S2!r}, {{'q': 3.0, 'w': 0.5}})\n"
        "s, g, h = p.evaluate([0.3, -0.2, 0.7])\n"
        "m = p.evaluate_many([[0.3, -0.2, 0.7]])\n"
        "print(repr([float(v) for v in g.ravel()]), 'sympy' in sys.modules)\n"
    )
    env = dict(os.environ, VFOADR_CACHE_DIR=str(tmp_path))
    first, second = (
        subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        for _ in range(2)
    )
    assert first.returncode == 0 and second.returncode == 0, first.stderr + second.stderr
    assert first.stdout.split()[-1] == "True"  # built with sympy, then kept
    assert second.stdout.split()[-1] == "False"  # loaded: no sympy import at all
    assert first.stdout.rsplit(" ", 1)[0] == second.stdout.rsplit(" ", 1)[0]  # same numbers


def test_cached_functions_equal_fresh_ones_and_damage_is_a_miss(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("VFOADR_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(_numeric_cache, "_MEMO", {})
    texts = ("abs(x) - sqrt(y**2 + 1) + atan2(z, 2)", "exp(-z) * log(2 + y) - x")
    fresh = ExpressionPath(*texts)
    monkeypatch.setattr(_numeric_cache, "_MEMO", {})
    loaded = ExpressionPath(*texts)
    assert loaded._compiled is None  # from disk, no symbolic work
    pts = np.random.default_rng(1).standard_normal((7, 3))
    for p in pts:
        for x, y in zip(fresh.evaluate(p), loaded.evaluate(p), strict=True):
            np.testing.assert_array_equal(x, y)
    for x, y in zip(fresh.evaluate_many(pts), loaded.evaluate_many(pts), strict=True):
        np.testing.assert_array_equal(x, y)
    assert loaded.sympy_expressions == fresh.sympy_expressions  # rebuilt on demand
    for f in (tmp_path / "paths").iterdir():
        f.write_text("{ damaged")
    monkeypatch.setattr(_numeric_cache, "_MEMO", {})
    again = ExpressionPath(*texts)
    assert again._compiled is not None  # a damaged entry is rebuilt, not trusted
    np.testing.assert_array_equal(again.evaluate(pts[0])[1], fresh.evaluate(pts[0])[1])
