"""Real-sensing figures as ensembles: medians, worst cases and lost runs over sensor seeds.

Usage (from the repository root, with the test extras installed)::

    python benchmarks/ensemble_targets.py                       # every part (about 10 min)
    python benchmarks/ensemble_targets.py --part helix --seeds 50
    python benchmarks/ensemble_targets.py --part robustness     # the 200 draws of the study
    python benchmarks/ensemble_targets.py --part mocap --seeds 20

Every number is of the true state.

- ``helix``: ``remus-helix-nav`` over N sensor seeds (one batch, :func:`run_ensemble`): lost
  runs, median and worst ‖e_p‖ over (200, 300] (the helix's surfaces have unit gradients, so
  ‖e_p‖ is the distance), ‖Γτ‖ and v_path, and the ideal run (``remus-helix``) beside them.
- ``robustness``: the study ``remus-robustness-nav`` (200 draws of ±20 % model and a random
  current, each its own sensor seed): lost and stopped runs, median, p95 and max ‖e_p‖.
- the comparisons per seed (every controller, the margin to its navigation) are
  ``benchmarks/compare_sensing.py``.
- ``mocap``: ``paper-helix-mocap`` (``mocap-imu`` + the filter, its settings) over N seeds, with
  ‖e_p‖ over (40, 50] and (90, 100], ‖Γτ‖ and v_path; the ideal run beside.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from vfoadr.scenarios import load_scenario, parse_overrides, run_scenario
from vfoadr.scenarios.ensemble import run_ensemble


def _ensemble(name: str, seeds: int, sets: list[str]) -> None:
    sc = load_scenario(name, parse_overrides(sets))
    t0 = time.perf_counter()
    ens = run_ensemble(sc, seeds)
    print(f"## {name} over {seeds} seeds ({time.perf_counter() - t0:.0f} s)")
    print(ens.text())
    return None


def part_helix(seeds: int, sets: list[str]) -> None:
    ideal = run_scenario(load_scenario("remus-helix", parse_overrides(sets)))
    last = list(ideal.metrics["window_means"])[-1]
    w = ideal.metrics["window_means"][last]
    print(
        f"## remus-helix (ideal sensing) {last}: ‖e_p‖ {w['e_p']:.4f}, ‖Γτ‖ {w['tau']:.2f}, "
        f"v_path {w['v_path']:.3f}, {ideal.status}"
    )
    _ensemble("remus-helix-nav", seeds, sets)


def part_robustness(sets: list[str]) -> None:
    from vfoadr.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "study"
        t0 = time.perf_counter()
        argv = ["study", "run", "remus-robustness-nav", "-o", str(out), "--no-figures", "-q"]
        rc = main(argv)
        took = time.perf_counter() - t0
        summary = json.loads((out / "summary.json").read_text())
        import pandas as pd

        table = pd.read_csv(out / "runs.csv")
    col = [c for c in table.columns if c.startswith("e_p_")][-1]
    ep = table[col].to_numpy(dtype=float)
    ok = np.isfinite(ep)
    print(f"## remus-robustness-nav, {len(table)} draws ({took:.0f} s, exit {rc})")
    print(f"status: {summary['status']}")
    print(
        f"{col}: median {np.median(ep[ok]):.4f}, p95 {np.percentile(ep[ok], 95):.4f}, "
        f"max {np.max(ep[ok]):.4f} over {int(ok.sum())} runs"
    )


def part_mocap(seeds: int, sets: list[str]) -> None:
    ideal = run_scenario(
        load_scenario(
            "paper-helix-mocap",
            parse_overrides([*sets, "sensors.suite=ideal", "navigation.filter=none"]),
        )
    )
    for w, v in ideal.metrics["window_means"].items():
        print(
            f"## paper-helix-mocap settings, ideal sensing {w}: ‖e_p‖ {v['e_p']:.4f}, "
            f"‖Γτ‖ {v['tau']:.3f}, v_path {v['v_path']:.3f}"
        )
    _ensemble("paper-helix-mocap", seeds, sets)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--part", choices=("helix", "robustness", "compare", "mocap", "all"), default="all"
    )
    ap.add_argument("--seeds", type=int, default=None, help="seeds (default 50 helix, else 20)")
    ap.add_argument("--set", action="append", default=[], help="an override for every run")
    args = ap.parse_args()
    parts = ("helix", "robustness", "mocap") if args.part == "all" else (args.part,)
    for p in parts:
        if p == "helix":
            part_helix(args.seeds or 50, args.set)
        elif p == "robustness":
            part_robustness(args.set)
        else:
            part_mocap(args.seeds or 20, args.set)
        print(flush=True)


if __name__ == "__main__":
    main()
