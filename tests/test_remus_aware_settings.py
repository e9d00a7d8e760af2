"""The recommended actuator-aware REMUS settings say the same wherever they are written.

They live in the benchmark that measured them (``benchmarks/eso_delivered.py``: RECOMMENDED), the
comparison files ``remus-compare`` and ``remus-compare-nav`` ([set]), the built-in study
``remus-robustness-nav-aware`` ([overrides]) and the REMUS guide's command; each is compared with
``tests/remus_aware.py``.
"""

import importlib.util
import shlex
import tomllib
from pathlib import Path

from remus_aware import RECOMMENDED
from vfoadr.scenarios import parse_overrides

ROOT = Path(__file__).resolve().parent.parent
EXPECTED = parse_overrides(RECOMMENDED)


def _as_lists(d: dict) -> dict:
    return {k: list(v) if isinstance(v, list | tuple) else v for k, v in d.items()}


def test_comparison_study_and_guide_use_the_recommended_settings():
    builtin = ROOT / "src" / "vfoadr"
    for name in ("remus-compare", "remus-compare-nav"):  # ideal sensing, and auv-nav + eskf
        compare = tomllib.loads((builtin / f"compare/builtin/{name}.toml").read_text("utf-8"))
        assert _as_lists(compare["set"]) == _as_lists(EXPECTED), name
    study = tomllib.loads(
        (builtin / "studies/builtin/remus-robustness-nav-aware.toml").read_text("utf-8")
    )
    overrides = {k: v for k, v in study["overrides"].items() if k.startswith("controller.")}
    assert _as_lists(overrides) == _as_lists(EXPECTED)
    guide = (ROOT / "docs" / "guide" / "remus.md").read_text("utf-8")
    line = next(ln for ln in guide.splitlines() if ln.startswith("vfoadr run remus-helix --set"))
    words = shlex.split(line)
    sets = [words[i + 1] for i, w in enumerate(words) if w == "--set"]
    assert _as_lists(parse_overrides(sets)) == _as_lists(EXPECTED)


def test_the_benchmark_measured_the_recommended_settings():
    spec = importlib.util.spec_from_file_location("eso_bench", ROOT / "benchmarks/eso_delivered.py")
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    named = {
        f"controller.{k}" if k != "t_switch" else "controller.schedule.t_switch": v
        for k, v in bench.RECOMMENDED.items()
    }
    assert _as_lists(named) == _as_lists(EXPECTED)
