"""Robustness studies: reproducibility, executors, durability, failures, bad input."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest

from vfoadr.cli import main
from vfoadr.errors import ScenarioError
from vfoadr.studies import (
    SerialExecutor,
    load_study,
    make_executor,
    plan_study,
    run_study,
    study_from_dict,
)

STUDY = """
[study]
name = "t"
base = "paper-helix-synthetic"
runs = {runs}
seed = {seed}
chunk = {chunk}

[overrides]
"simulation.t_final" = {t_final}
"simulation.decimation" = 100
"controller.schedule.t_switch" = 5.0
"metrics.windows" = [[5.0, 10.0], [{w1}, {t_final}]]
"metrics.sup" = [{w1}, {t_final}]
"disturbances.current.speed" = 0.02
"disturbances.noise.white_std" = [1e-5, 1e-5, 1e-5, 0.0, 0.0, 1e-5]

[[vary]]
param = "vehicle.mass_scale"
dist = "uniform"
low = 0.8
high = 1.2

[[vary]]
param = "controller.schedule.delta_p"
dist = "list"
values = [0.8, 0.6, 0.7, 0.0]

[[vary]]
param = "disturbances.current.direction"
dist = "sobol"
low = 0.0
high = "2*pi"

[[vary]]
param = "controller.B_hat"
dist = "normal"
mean = 1.0
std = 0.1
mode = "scale"
"""


def study_text(runs=20, seed=7, chunk=4, t_final=30.0):
    return STUDY.format(runs=runs, seed=seed, chunk=chunk, t_final=t_final, w1=t_final - 5)


def write_study(tmp_path, **kw):
    f = tmp_path / "study.toml"
    f.write_text(textwrap.dedent(study_text(**kw)))
    return f


def table_of(outcome):
    return outcome.table.sort_values("index").reset_index(drop=True)


@pytest.fixture(scope="module")
def serial_outcome(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    spec = load_study(write_study(tmp))
    return run_study(plan_study(spec), tmp / "out", SerialExecutor(), figures=True)


def test_serial_study_runs_and_records_every_run(serial_outcome):
    t = table_of(serial_outcome)
    assert list(t["index"]) == list(range(20))
    # every 4th run has δ_p = 0 with δ_o = 1 on the synthetic body: it diverges (SPEC §7) and is
    # recorded with its reason and seed, while the others complete
    failed = t[t["in.controller.schedule.delta_p"] == 0.0]
    assert len(failed) == 5 and set(failed["status"]) <= {"pitch-singularity", "non-finite"}
    assert all("t = " in r for r in failed["reason"])
    assert (t[t["in.controller.schedule.delta_p"] > 0]["status"] == "completed").all()
    assert t["seed"].nunique() == 20
    root = serial_outcome.store.root
    for name in (
        "runs.parquet",
        "runs.csv",
        "summary.json",
        "summary.txt",
        "study.json",
        "fig_distributions.png",
        "fig_envelope.png",
        "fig_worst_paths.png",
    ):
        assert (root / name).is_file(), name
    assert pd.read_parquet(root / "runs.parquet").shape == t.shape
    summary = json.loads((root / "summary.json").read_text())
    assert summary["status"]["completed"] == 15
    assert summary["worst"][0]["status"] != "completed"  # failures are listed first
    assert summary["metrics"]["e_p_25_30"]["p50"] > 0


def test_draws_follow_the_master_seed(tmp_path):
    a = plan_study(load_study(write_study(tmp_path, seed=7)))
    b = plan_study(load_study(write_study(tmp_path, seed=7)))
    c = plan_study(load_study(write_study(tmp_path, seed=8)))
    assert [r.inputs for r in a.runs] == [r.inputs for r in b.runs]
    assert [r.seed for r in a.runs] == [r.seed for r in b.runs]
    assert [r.inputs for r in a.runs] != [r.inputs for r in c.runs]
    masses = [r.inputs["vehicle.mass_scale"] for r in a.runs]
    assert 0.8 <= min(masses) and max(masses) <= 1.2 and len(set(masses)) == 20
    # scale mode multiplies the base B̂ element-wise
    bh = np.array(a.runs[0].inputs["controller.B_hat"])
    assert np.allclose(bh / np.array([2.5, 0.75, 0.75, 0.3, 0.3, 0.3]), bh[0] / 2.5)
    # a run's draws do not depend on how many runs the study has
    d = plan_study(load_study(write_study(tmp_path, seed=7, runs=25)))
    assert [r.inputs["vehicle.mass_scale"] for r in d.runs[:20]] == masses


def test_same_seed_same_results_whatever_the_chunking(serial_outcome, tmp_path):
    spec = load_study(write_study(tmp_path, chunk=3))
    again = run_study(plan_study(spec), tmp_path / "o", SerialExecutor(), figures=False)
    pd.testing.assert_frame_equal(table_of(again), table_of(serial_outcome))
    other = load_study(write_study(tmp_path, seed=8))
    t8 = table_of(run_study(plan_study(other), tmp_path / "o8", SerialExecutor(), figures=False))
    assert not np.allclose(t8["e_p_5_10"], table_of(serial_outcome)["e_p_5_10"], equal_nan=True)


@pytest.mark.slow
def test_local_processes_and_dask_give_identical_tables(serial_outcome, tmp_path):
    spec = load_study(write_study(tmp_path))
    plan = plan_study(spec)
    ref = table_of(serial_outcome)
    local = make_executor("local", workers=2)
    try:
        t_local = table_of(run_study(plan, tmp_path / "local", local, figures=False))
    finally:
        local.close()
    pd.testing.assert_frame_equal(t_local, ref)
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        ex = make_executor("dask", scheduler=cluster.scheduler_address)
        try:
            t_dask = table_of(run_study(plan, tmp_path / "dask", ex, figures=False))
        finally:
            ex.close()
    pd.testing.assert_frame_equal(t_dask, ref)


@pytest.mark.slow
def test_killed_study_resumes_without_loss_or_duplicates(tmp_path):
    f = write_study(tmp_path, runs=40, chunk=1, t_final=100.0)
    out = tmp_path / "killed"
    cmd = [
        sys.executable,
        "-m",
        "vfoadr.cli",
        "study",
        "run",
        str(f),
        "--out",
        str(out),
        "--executor",
        "serial",
        "--no-figures",
        "-q",
    ]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        n = len(list((out / "runs").glob("run_*.json"))) if (out / "runs").is_dir() else 0
        if n >= 5 or proc.poll() is not None:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = len(list((out / "runs").glob("run_*.json")))
    assert 5 <= done_before < 40, done_before
    assert main(["study", "resume", str(out), "--executor", "serial", "--no-figures", "-q"]) == 0
    resumed = pd.read_csv(out / "runs.csv")
    assert list(resumed["index"]) == list(range(40))
    full = tmp_path / "full"
    assert (
        main(
            [
                "study",
                "run",
                str(f),
                "--out",
                str(full),
                "--executor",
                "serial",
                "--no-figures",
                "-q",
            ]
        )
        == 0
    )
    pd.testing.assert_frame_equal(resumed, pd.read_csv(full / "runs.csv"))
    assert not list(out.rglob("*.tmp"))


def test_rerun_into_same_folder_resumes_and_other_study_is_refused(tmp_path, capsys):
    f = write_study(tmp_path, runs=3, chunk=3)
    out = tmp_path / "o"
    assert (
        main(["study", "run", str(f), "--out", str(out), "--executor", "serial", "--no-figures"])
        == 0
    )
    capsys.readouterr()
    assert (
        main(["study", "run", str(f), "--out", str(out), "--executor", "serial", "--no-figures"])
        == 0
    )
    assert "ran 0 runs (3 were already done)" in capsys.readouterr().err
    before = {p.name: p.read_bytes() for p in (out / "runs").iterdir()}
    g = write_study(tmp_path, runs=3, chunk=3, seed=99)
    assert main(["study", "run", str(g), "--out", str(out), "--executor", "serial"]) == 2
    err = capsys.readouterr().err
    assert "holds a different study" in err and "Traceback" not in err
    assert {p.name: p.read_bytes() for p in (out / "runs").iterdir()} == before


BAD = {
    "unknown parameter": ('param = "vehicle.mass_scale"', 'param = "vehicle.masss"', "masss"),
    "unknown table": ('param = "vehicle.mass_scale"', 'param = "vehcle.mass"', "vehcle"),
    "inverted bounds": ("low = 0.8\nhigh = 1.2", "low = 1.2\nhigh = 0.8", "low < high"),
    "negative std": ("std = 0.1", "std = -0.1", "std >= 0"),
    "bad distribution": ('dist = "uniform"', 'dist = "gaussian"', "vary[0].dist"),
    "log-uniform at 0": (
        'dist = "uniform"\nlow = 0.8',
        'dist = "log-uniform"\nlow = 0.0',
        "low > 0",
    ),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_study_input(tmp_path, capsys, case):
    old, new, expected = BAD[case]
    text = textwrap.dedent(study_text())
    assert old in text
    f = tmp_path / "bad.toml"
    f.write_text(text.replace(old, new, 1))
    out = tmp_path / "out"
    assert main(["study", "run", str(f), "--out", str(out), "--executor", "serial"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vfoadr: error:") and expected in err and "Traceback" not in err
    assert not out.exists()


def test_unanswered_scheduler_fails_fast(tmp_path, capsys):
    f = write_study(tmp_path, runs=2)
    t0 = time.monotonic()
    rc = main(
        [
            "study",
            "run",
            str(f),
            "--out",
            str(tmp_path / "o"),
            "--scheduler",
            "tcp://127.0.0.1:9",
            "--timeout",
            "2",
        ]
    )
    assert rc == 2
    assert time.monotonic() - t0 < 30
    err = capsys.readouterr().err
    assert "no Dask scheduler answered within 2 s" in err
    assert not (tmp_path / "o").exists()


def test_builtin_paper_robustness_study_plans_200_runs():
    spec = load_study("paper-robustness")
    plan = plan_study(spec)
    assert len(plan.runs) == 200
    keys = set(plan.runs[0].inputs)
    assert {
        "vehicle.mass_scale",
        "vehicle.inertia_scale",
        "vehicle.damping_scale",
        "disturbances.current.direction",
    } <= keys
    assert plan.runs[0].overrides["disturbances.current.speed"] == 0.05
    assert "disturbances.noise.seed" in plan.runs[0].overrides


def test_study_from_dict_validates():
    with pytest.raises(ScenarioError, match="runs"):
        study_from_dict({"study": {"base": "paper-helix", "runs": 0}})


def test_optional_trajectories_are_written_as_netcdf(tmp_path):
    from vfoadr.simulation import SimulationResult

    text = textwrap.dedent(study_text(runs=2, chunk=2, t_final=10.0)).replace(
        "chunk = 2", "chunk = 2\ntrajectories = true"
    )
    f = tmp_path / "s.toml"
    f.write_text(text)
    out = run_study(plan_study(load_study(f)), tmp_path / "o", SerialExecutor(), figures=False)
    files = sorted((out.store.root / "trajectories").glob("run_*.nc"))
    assert [p.name for p in files] == ["run_000000.nc", "run_000001.nc"]
    res = SimulationResult.from_netcdf(files[0])
    assert res.t[-1] == pytest.approx(10.0) and res["eta"].shape[1] == 6
    assert res.attrs["engine"] == "fast"


def test_each_run_of_a_study_with_sensors_gets_its_own_sensor_seed():
    spec = study_from_dict(
        {
            "study": {"name": "s", "base": "paper-helix", "runs": 4, "seed": 5},
            "overrides": {"sensors.suite": "mocap", "simulation.t_final": 2.0},
            "vary": [{"param": "vehicle.mass_scale", "dist": "uniform", "low": 0.9, "high": 1.1}],
        }
    )
    plan = plan_study(spec)
    seeds = [r.overrides["sensors.seed"] for r in plan.runs]
    assert seeds == [r.seed for r in plan.runs] and len(set(seeds)) == 4
    # and without sensors the key is not added
    plain = plan_study(study_from_dict({"study": {"name": "p", "base": "paper-helix", "runs": 2}}))
    assert all("sensors.seed" not in r.overrides for r in plain.runs)


def test_a_study_that_varies_or_sets_a_seed_keeps_it():
    # the per-run seeds fill in only what the user left open
    varied = study_from_dict(
        {
            "study": {"name": "s", "base": "paper-helix", "runs": 3, "seed": 5},
            "overrides": {"sensors.suite": "mocap", "simulation.t_final": 2.0},
            "vary": [{"param": "sensors.seed", "dist": "list", "values": [11, 12, 13]}],
        }
    )
    assert [r.overrides["sensors.seed"] for r in plan_study(varied).runs] == [11, 12, 13]
    fixed = study_from_dict(
        {
            "study": {"name": "s", "base": "paper-helix", "runs": 3, "seed": 5},
            "overrides": {"sensors.suite": "mocap", "sensors.seed": 7},
            "vary": [{"param": "vehicle.mass_scale", "dist": "uniform", "low": 0.9, "high": 1.1}],
        }
    )
    assert [r.overrides["sensors.seed"] for r in plan_study(fixed).runs] == [7, 7, 7]


def test_a_local_study_ends_without_leaking_its_pools_semaphores(tmp_path):
    # the pool was shut down without a join: Python's resource tracker warned at exit of
    # "leaked semaphore objects" after every `vfoadr study run` on local processes
    f = write_study(tmp_path, runs=4, chunk=2, t_final=12.0)
    cmd = [
        sys.executable,
        "-m",
        "vfoadr.cli",
        "study",
        "run",
        str(f),
        "--out",
        str(tmp_path / "o"),
        "--executor",
        "local",
        "--workers",
        "2",
        "--no-figures",
        "-q",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "leaked" not in proc.stderr and "Warning" not in proc.stderr, proc.stderr
