"""The actuator-aware REMUS settings have one source: the preset registry.

``remus100-aware`` and ``remus100-legacy`` live in :mod:`vfoadr.scenarios.presets`. The REMUS
scenarios name the first and repeat none of its keys; the comparison files ``remus-compare`` and
``remus-compare-nav`` set no controller key; the study ``remus-robustness-nav-aware`` is now
``remus-robustness-nav`` under its old name and ``remus-robustness-nav-legacy`` names the second;
the benchmark that measured the settings (``benchmarks/eso_delivered.py``) starts its rows from
the legacy preset and its ``RECOMMENDED`` row is the aware one. The presets' values are written
out here a second time, as the old scenario files and the issue gave them, so that a changed
preset fails.
"""

import dataclasses
import importlib.util
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from remus_aware import LEGACY, RECOMMENDED
from vfoadr.scenarios import load_scenario, parse_overrides, scenario_from_dict
from vfoadr.scenarios.presets import CONTROLLER_PRESETS

ROOT = Path(__file__).resolve().parent.parent
BUILTIN = ROOT / "src" / "vfoadr"
REMUS = ("remus-helix", "remus-helix-nav", "remus-waypoints", "remus-waypoints-nav")

#: The [controller] block every REMUS scenario file carried before the presets, as written there.
OLD_BLOCK: dict[str, Any] = {
    "B_hat": ["1/31.868", "1/60.467", "1/60.467", "1/0.15803", "1/7.4664", "1/7.4540"],
    "K": [2.0, 2.0, 2.0, 2.0, 2.0, 2.0],
    "omega_o": 2.0,
    "k_phi": 1.0,
    "k_p": 0.2,
    "k_theta": 1.0,
    "k_psi": 1.0,
    "u_d": 1.5,
    "t_off": 0.0,
    "schedule": {"delta_p": 1.0, "delta_o": 0.0, "t_switch": 20.0, "time_constant": 3.0},
}
#: The actuator-aware settings as issue 28 and the old ``--set`` lists gave them, and the drift
#: feed filtered over one USBL fix period (T_eps = 1 s, measured over sensor seeds: SPEC §14.5).
AWARE_SETS = [
    "controller.eso_delivered=[0, 0, 0, 0, 1, 1]",
    "controller.command_limit=1",
    "controller.omega_o=[2, 2, 2, 16, 16, 16]",
    "controller.k_p=0.7",
    "controller.k_psi=2",
    "controller.schedule.t_switch=10",
    "controller.T_eps=1",
]
#: The waypoint routes' speed (m/s), the one key their files keep.
U_D = {"remus-waypoints": 2.0, "remus-waypoints-nav": 2.0}


def flat(params: Any) -> dict[str, Any]:
    """Every field of a parameter object, arrays as bytes (nested objects with dotted names)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        if dataclasses.is_dataclass(v):
            out.update({f"{f.name}.{k}": x for k, x in flat(v).items()})
        elif isinstance(v, np.ndarray):
            out[f.name] = (v.dtype.str, v.shape, v.tobytes())
        else:
            out[f.name] = v
    return out


def _file(name: str) -> dict[str, Any]:
    return tomllib.loads((BUILTIN / f"scenarios/builtin/{name}.toml").read_text("utf-8"))


def _old(name: str) -> dict[str, Any]:
    # the scenario as its file was before the presets: the old block written out
    data = _file(name)
    block = {**OLD_BLOCK, "schedule": dict(OLD_BLOCK["schedule"])}
    if name in U_D:
        block["u_d"] = U_D[name]
    data["controller"] = block
    return data


@pytest.mark.parametrize("name", REMUS)
def test_the_remus_scenarios_name_the_aware_preset_and_repeat_none_of_it(name):
    block = _file(name)["controller"]
    assert block == ({"preset": "remus100-aware"} | ({"u_d": U_D[name]} if name in U_D else {}))


@pytest.mark.parametrize("name", REMUS)
def test_the_legacy_preset_gives_the_old_files_parameters_bit_for_bit(name):
    old = scenario_from_dict(_old(name)).build().params
    legacy = load_scenario(name, parse_overrides(LEGACY)).build().params
    assert flat(legacy) == flat(old)


@pytest.mark.parametrize("name", REMUS)
def test_the_default_is_the_old_block_with_the_aware_settings(name):
    aware = scenario_from_dict(_old(name), parse_overrides(AWARE_SETS)).build().params
    assert flat(load_scenario(name).build().params) == flat(aware)
    assert flat(load_scenario(name, parse_overrides(RECOMMENDED)).build().params) == flat(aware)


def test_the_comparisons_set_no_controller_key():
    for name in ("remus-compare", "remus-compare-nav"):  # ideal sensing, and auv-nav + eskf
        compare = tomllib.loads((BUILTIN / f"compare/builtin/{name}.toml").read_text("utf-8"))
        assert not [k for k in compare.get("set", {}) if k.startswith("controller.")], name


def test_the_studies_aware_is_the_default_and_legacy_the_old_settings():
    from vfoadr.studies import load_study, plan_study

    plans = {
        n: plan_study(load_study(n))
        for n in (
            "remus-robustness-nav",
            "remus-robustness-nav-aware",
            "remus-robustness-nav-legacy",
        )
    }
    assert (
        plans["remus-robustness-nav-aware"].spec.overrides
        == plans["remus-robustness-nav"].spec.overrides
    )
    legacy = plans["remus-robustness-nav-legacy"]
    assert legacy.spec.overrides == {
        **plans["remus-robustness-nav"].spec.overrides,
        "controller.preset": "remus100-legacy",
    }
    for i in (0, 7):
        runs = {n: p.runs[i] for n, p in plans.items()}
        assert len({repr(r.inputs) for r in runs.values()}) == 1  # the same draws
        built = {n: scenario_from_dict(p.base, runs[n].overrides).build() for n, p in plans.items()}
        assert flat(built["remus-robustness-nav-aware"].params) == flat(
            built["remus-robustness-nav"].params
        )
        # the old file's block under the same draw
        old = _old("remus-helix-nav")
        old_draw = scenario_from_dict(old, runs["remus-robustness-nav"].overrides).build()
        assert flat(built["remus-robustness-nav-legacy"].params) == flat(old_draw.params)
        assert np.array_equal(
            built["remus-robustness-nav-legacy"].vehicle.M_RB, old_draw.vehicle.M_RB
        )


def test_no_doc_writes_the_settings_out_again():
    for doc in ("guide/remus.md", "comparisons.md", "robustness.md", "guide/robot.md"):
        text = (ROOT / "docs" / doc).read_text("utf-8")
        assert "controller.command_limit=1" not in text, doc
        assert "controller.k_p=0.7" not in text, doc


def _bench() -> Any:
    spec = importlib.util.spec_from_file_location("eso_bench", ROOT / "benchmarks/eso_delivered.py")
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


def test_the_benchmark_measured_the_aware_preset_on_top_of_the_legacy_one():
    bench = _bench()
    assert bench.BASE_PRESET == "remus100-legacy" and bench.AWARE_PRESET == "remus100-aware"
    assert set(CONTROLLER_PRESETS) >= {bench.BASE_PRESET, bench.AWARE_PRESET}
    for name in ("remus-helix", "remus-waypoints"):
        base = load_scenario(name, {"controller.preset": bench.BASE_PRESET}).build().params
        row = base.with_(**bench.controller_changes(base, bench.RECOMMENDED))
        assert flat(row) == flat(load_scenario(name).build().params), name
    # the first row is the legacy block itself
    assert dict(bench.ROWS)["today's ESO (omega_o 2)"] == {}
