"""``controller.preset``: a named controller block as the base of ``[controller]``.

The preset's values apply, the file's controller keys override them, ``--set`` overrides both,
``--set controller.preset=...`` switches the base (on a resolved table too), an unknown preset or
one of another vehicle is refused in one line, and a scenario without a preset dumps as before.
"""

import json
import tomllib
from importlib import resources

import numpy as np
import pytest

from vfoadr.cli import main
from vfoadr.errors import ScenarioError
from vfoadr.scenarios import (
    builtin_scenarios,
    load_scenario,
    scenario_from_dict,
    scenario_json_schema,
)
from vfoadr.scenarios.presets import CONTROLLER_PRESETS, preset_names, strip_preset, with_preset


def _helix() -> dict:
    text = (resources.files("vfoadr.scenarios") / "builtin" / "remus-helix.toml").read_text("utf-8")
    return tomllib.loads(text)


def test_the_presets_values_apply():
    p = load_scenario("remus-helix").build().params
    assert p.k_p == 0.7 and p.k_psi == 2.0 and p.command_limit == 1.0
    np.testing.assert_array_equal(p.omega_o, [2, 2, 2, 16, 16, 16])
    np.testing.assert_array_equal(p.eso_delivered, [0, 0, 0, 0, 1, 1])
    assert (p.schedule.delta_p, p.schedule.t_switch, p.schedule.time_constant) == (1.0, 10.0, 3.0)
    np.testing.assert_array_equal(
        p.B_hat, 1.0 / np.array([31.868, 60.467, 60.467, 0.15803, 7.4664, 7.4540])
    )
    legacy = load_scenario("remus-helix", {"controller.preset": "remus100-legacy"}).build().params
    assert (legacy.k_p, legacy.k_psi, legacy.command_limit, legacy.schedule.t_switch) == (
        0.2,
        1.0,
        0.0,
        20.0,
    )


def test_the_files_keys_override_the_preset_and_set_overrides_both():
    data = _helix()
    data["controller"] = {"preset": "remus100-aware", "k_p": 0.5, "schedule": {"t_switch": 15.0}}
    p = scenario_from_dict(data).build().params
    assert p.k_p == 0.5 and p.k_psi == 2.0  # the file's key; the preset's
    # key by key: the preset's δ_p 1 and δ_o 0, not the table's defaults 0.8 and 1
    assert (p.schedule.t_switch, p.schedule.delta_p, p.schedule.delta_o) == (15.0, 1.0, 0.0)
    sets = {"controller.k_p": 0.9, "controller.schedule.delta_o": 0.25}
    q = scenario_from_dict(data, sets).build().params
    assert q.k_p == 0.9 and q.k_psi == 2.0
    assert (q.schedule.t_switch, q.schedule.delta_o, q.schedule.delta_p) == (15.0, 0.25, 1.0)
    # the file's own keys survive a switch of the base
    r = scenario_from_dict(data, {"controller.preset": "remus100-legacy"}).build().params
    assert r.k_p == 0.5 and r.k_psi == 1.0 and r.schedule.t_switch == 15.0 and r.command_limit == 0


def test_a_switch_on_a_resolved_table_takes_the_new_presets_values():
    # a run's scenario.json (every key written out) switched to the legacy preset is the file
    # switched: the waypoint route keeps its own speed
    aware = load_scenario("remus-waypoints")
    dumped = json.loads(aware.model_dump_json())
    assert dumped["controller"]["preset"] == "remus100-aware"
    assert dumped["controller"]["k_p"] == 0.7  # the resolved values are shown
    again = scenario_from_dict(dumped).build().params
    assert repr(again) == repr(aware.build().params)
    switch = {"controller.preset": "remus100-legacy"}
    from_dump = scenario_from_dict(dumped, switch).build().params
    from_file = load_scenario("remus-waypoints", switch).build().params
    assert repr(from_dump) == repr(from_file)
    assert from_dump.u_d == 2.0 and from_dump.k_p == 0.2
    assert strip_preset(dumped["controller"])["u_d"] == 2.0
    assert "k_p" not in strip_preset(dumped["controller"])


def test_unknown_preset_is_refused_in_one_line(capsys, tmp_path):
    out = tmp_path / "out"
    rc = main(["run", "remus-helix", "--set", "controller.preset=remus", "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "controller.preset: unknown controller preset 'remus'" in err
    assert ", ".join(preset_names()) in err and "(from --set controller.preset)" in err
    assert not out.exists()
    with pytest.raises(ScenarioError, match=r"controller\.preset: unknown"):
        load_scenario("remus-helix", {"controller.preset": 3})
    with pytest.raises(ValueError, match="preset: unknown"):
        with_preset({"preset": "nope"})


def test_a_preset_of_another_vehicle_is_refused():
    sc = load_scenario("paper-helix", {"controller.preset": "remus100-aware"})
    with pytest.raises(ScenarioError, match=r"^controller\.preset: 'remus100-aware' is the block"):
        sc.build()


def test_without_a_preset_nothing_changes():
    # no preset key in the dump of a scenario that names none; the schema has the key
    for name in builtin_scenarios():
        dumped = json.loads(load_scenario(name).model_dump_json())
        assert ("preset" in dumped["controller"]) == name.startswith("remus-"), name
    schema = json.loads(scenario_json_schema())
    prop = schema["$defs"]["ControllerSpec"]["properties"]["preset"]
    assert prop["anyOf"][0]["enum"] == list(preset_names())
    assert with_preset({"k_p": 1.0}) == {"k_p": 1.0}


def test_list_names_the_presets(capsys):
    assert main(["list"]) == 0
    text = capsys.readouterr().out
    for name, p in CONTROLLER_PRESETS.items():
        assert f"  {name} ({p.vehicle}): {p.description}" in text


def test_the_registry_is_read_only():
    p = CONTROLLER_PRESETS["remus100-aware"]
    with pytest.raises(TypeError):
        p.values["k_p"] = 1.0  # type: ignore[index]
    t = p.table()
    t["schedule"]["t_switch"] = 99.0
    assert p.values["schedule"]["t_switch"] == 10.0
