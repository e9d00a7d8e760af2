"""``vfoadr tune``: bad input is one line and exit 2 before anything runs; a small run works."""

import pytest

from vfoadr.cli import main

SHORT = ["--set", "simulation.t_final=5", "--set", "metrics.windows=[[1.0, 5.0]]"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--params", "nope"], "unknown parameter"),
        (["--params", "k_p=5:1"], "LOW < HIGH"),
        (["--params", "omega_o_pos=10:2000"], "too large"),
        (["--params", "k_p=1:x"], "numbers"),
        (["--sensors", "bogus"], "unknown sensor suite"),
        (["--sensors", "../x"], "--sensors"),
        (["--popsize", "2"], "--popsize"),
        (["--maxiter", "0"], "--maxiter"),
        (["--budget", "10"], "--budget"),
        (["--draws", "3"], "needs --study"),
        (["--study", "nope"], "no such study"),
        (["--study", "paper-robustness", "--draws", "500"], "has 200 runs"),
        (["--set", "controller.k_p=-1"], "controller.k_p"),
        (["--effort-weight", "-1"], "effort_weight"),
        (["--optimizer", "halving", "--eta", "1"], "--eta"),
        (["--optimizer", "halving", "--candidates", "0"], "--candidates"),
        (["--optimizer", "halving", "--budget", "100"], "not used by --optimizer halving"),
        (["--optimizer", "halving", "--popsize", "8"], "not used by --optimizer halving"),
        (["--candidates", "9"], "only for --optimizer halving"),
        (["--rounds", "2"], "only for --optimizer halving"),
        (["--optimizer", "halving", "--rounds", "0"], "--rounds"),
        (["--optimizer", "halving", "--rounds", "21"], "--rounds"),
        (["--study", "paper-robustness", "--validate", "-1"], "--validate"),
        (["--study", "paper-robustness", "--validate", "201"], "has 200 runs"),
        (["--validate", "5"], "needs --study"),
        (["--tune-seed", "5"], "needs --study"),
        (["--study", "paper-robustness", "--validate", "5", "--tune-seed", "2024"], "must differ"),
        (["--noise-off-weight", "nan"], "noise_off_weight"),
        (["--noise-off-weight", "inf"], "noise_off_weight"),
        (["--noise-off-weight", "-1"], "noise_off_weight"),
        (["--min-speed", "nan"], "--min-speed"),
        (["--min-speed", "1e400"], "--min-speed"),
        (["--min-speed", "-0.1"], "--min-speed"),
        (
            "--optimizer halving --study paper-robustness --draws 5 --min-draws 9".split(),
            "--min-draws",
        ),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, needle, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    rc = main(["tune", "paper-helix", *SHORT, *args])
    err = capsys.readouterr().err
    assert rc == 2
    lines = [ln for ln in err.splitlines() if ln.startswith("vfoadr: error")]
    assert len(lines) == 1 and needle in lines[0], err
    assert "Traceback" not in err
    assert not (tmp_path / "vfoadr-out").exists()  # nothing written


def test_an_output_folder_not_written_by_vfoadr_is_refused(tmp_path, capsys):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    rc = main(["tune", "paper-helix", *SHORT, "--params", "k_p", "-o", str(tmp_path / "mine")])
    assert rc == 2 and "refusing to overwrite" in capsys.readouterr().err


def test_a_small_tuning_writes_its_files(tmp_path, capsys):
    out = tmp_path / "t"
    argv = ["tune", "paper-helix", *SHORT, "--params", "k_p", "--popsize", "5", "--maxiter", "1"]
    assert main([*argv, "--sensors", "mocap", "-o", str(out)]) == 0
    cap = capsys.readouterr()
    assert "before" in cap.out and "after" in cap.out and "k_p" in cap.out
    assert "generation   1/1" in cap.err
    assert (out / "paper-helix-tuned.toml").is_file() and (out / "convergence.png").is_file()
    assert 'suite = "mocap"' in (out / "paper-helix-tuned.toml").read_text()


def test_a_small_halving_tuning_reports_the_unseen_draws(tmp_path, capsys):
    import json

    out = tmp_path / "h"
    argv = ["tune", "paper-helix", "--set", "simulation.t_final=2", "--sensors", "mocap"]
    argv += "--study paper-robustness-mocap --optimizer halving --candidates 3 --draws 3".split()
    argv += "--min-draws 1 --validate 2 --noise-off-weight 1 --params k_p --seed 0".split()
    argv += ["--min-speed", "0"]  # 2 s runs: the vehicle is still accelerating
    rc = main([*argv, "--rounds", "2", "-o", str(out)])
    cap = capsys.readouterr()
    assert "rung 0: 3 candidates × 1 new draws (first 1) = 3 runs" in cap.err
    assert "then 1 more round(s) around the best" in cap.err and "round 1  rung 2" in cap.err
    assert "re-seeded (1002024)" in cap.err
    assert "unseen p95 / tuning p95 of the best" in cap.out
    assert "noise off (ideal sensing)" in cap.out
    assert rc == 0  # seed 0 finds a better k_p on these draws
    doc = json.loads((out / "tune.json").read_text())
    assert doc["validation"]["draws"] == 2 and doc["settings"]["tune_seed"] == 1002024
    assert len(doc["schedule"]) == 2 and "noise_off" in doc
    assert doc["settings"]["rounds"] == 2 and [h["round"] for h in doc["history"]] == [0, 0, 1, 1]
    report = (out / "report.md").read_text("utf-8")
    assert "## Unseen draws" in report
    assert "Each of the 2 rounds (their elites keep their runs)" in report
