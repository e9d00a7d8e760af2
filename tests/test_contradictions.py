"""Configurations that contradict themselves are refused before the work, in one line."""

import pytest

from test_bad_inputs import BASE
from test_cli_guard import vfoadr
from vfoadr.errors import ScenarioError
from vfoadr.scenarios import load_scenario

APART = BASE.replace('builtin = "helix"', 's1 = "z - x**2 - 10"\ns2 = "z + y**2 + 10"')


def test_surfaces_that_never_meet_are_refused_before_the_run(tmp_path):
    # z = x² + 10 ≥ 10 and z = -y² - 10 ≤ -10: no curve, though the gradients are fine at the start
    (tmp_path / "s.toml").write_text(APART)
    p = vfoadr(["run", "s.toml", "-q", "--no-figures", "-o", "o"], tmp_path)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "do not meet near the initial position" in lines[0]
    assert not (tmp_path / "o").exists()


def test_surfaces_that_meet_away_from_the_start_still_build(tmp_path):
    # a tilted plane pair meeting on a line 3 m from the start: projected onto, not refused
    f = tmp_path / "s.toml"
    f.write_text(BASE.replace('builtin = "helix"', 's1 = "x - 4"\ns2 = "y - 0.3*z - 2"'))
    load_scenario(f).build()


@pytest.mark.parametrize("value", ["11", "1e4", "1e308"])
def test_a_crawl_floor_faster_than_the_vehicle_is_refused(tmp_path, value):
    (tmp_path / "s.toml").write_text(BASE)
    said = r"watch\.crawl_speed: .*(faster than paper-ellipsoid|within)"
    with pytest.raises(ScenarioError, match=said):
        load_scenario(tmp_path / "s.toml", {"watch.crawl_speed": float(value)}).build()
    # the vehicle's top speed itself is a floor one may ask for (a test that forces a crawl)
    load_scenario(tmp_path / "s.toml", {"watch.crawl_speed": 10.0}).build()


@pytest.mark.parametrize(("value", "says"), [("1e4", "faster than"), ("nan", "finite speed")])
def test_a_tuning_speed_floor_faster_than_the_vehicle_is_refused(tmp_path, value, says):
    (tmp_path / "s.toml").write_text(BASE)
    p = vfoadr(["tune", "s.toml", "-q", "--min-speed", value, "-o", "o"], tmp_path)
    assert p.returncode == 2 and says in p.stderr and "--min-speed" in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()


def test_seeds_are_sized_as_the_whole_batch(tmp_path, monkeypatch, capsys):
    # one run of remus-helix-nav logs ~1.4 MiB (the filter's columns counted); 5000 of them in one
    # batch do not fit in 2 GiB, though one run does
    from vfoadr.cli import main
    from vfoadr.scenarios import load_scenario, preflight

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(preflight, "available_memory", lambda: 2 * 2**30)
    one = preflight.run_estimate(load_scenario("remus-helix-nav").build())
    assert 1.0e6 < one.memory_bytes < 0.1 * 2**30  # the navigation's 138 columns are in
    assert main(["run", "remus-helix-nav", "-q", "--seeds", "5000"]) == 2
    err = capsys.readouterr().err
    assert "5000 runs:" in err and "of memory" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "vfoadr-out").exists()
