"""Waves (SPEC §22): the step's cost with a sea, and remus-helix-waves over sea realisations.

Usage (from the repository root)::

    python benchmarks/waves.py --part cost                 # REMUS step: no sea, 100, 400 components
    python benchmarks/waves.py --part targets --seeds 50   # VFO-ADR, ALOS, GVF on 50 seas
    python benchmarks/waves.py --part targets --seeds 20 --nav
    python benchmarks/waves.py --part targets --seeds 50 --first-seed 2001   # a final test set

``cost``: the warm wall time per step of ``remus-helix`` (300 s, h = 0.02 s) without a sea and
with the remus-helix-waves sea of 100 and 400 components (100 frequencies × 4 directions with
spreading), both models, best of ``--repeat`` interleaved runs in one process, as ratios to the
run without a sea.

``targets``: ``remus-compare-waves`` (ideal sensing; ``--nav``: ``remus-compare-waves-nav``,
``auv-nav`` + filter) with the sea's seeds ``--first-seed``, ... (``disturbances.waves.seed``;
the scenarios' settings were chosen on seeds 1001-1010, so any other range is unseen; with
``--nav`` the sensors' seed is the sea's): per
controller the median and worst mean true distance d over (200, 300], the depth error's RMS
(the vertical offset s₂ of the path, true state) over the same window, the slowest along-track
speed and the runs lost; per seed VFO-ADR's d against the best of ALOS and GVF (the target: at
least 50 % below) and how many seeds meet it. Every metric is of the true state.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np

from vfoadr.compare import compare, load_comparison
from vfoadr.engine._run import run_case
from vfoadr.scenarios import load_scenario
from vfoadr.waves import SeaState, WaveLoads


def part_cost(repeat: int) -> None:
    """Per-step wall time of remus-helix with no sea, 100 and 400 components."""
    case = load_scenario("remus-helix").build().case()
    sea100 = SeaState(params=(1.0, 2 * math.pi / 7, 3.3), heading=math.pi / 4, components=100)
    sea400 = dataclasses.replace(sea100, components=100, spreading=True, directions=4)
    variants = {"no sea": None}
    for label, s in (("100 components", sea100), ("400 components", sea400)):
        for model in ("relative", "loads"):
            variants[f"{label}, {model}"] = WaveLoads(s, model=model)
    cases = {
        k: dataclasses.replace(case, env=dataclasses.replace(case.env, waves=w))
        for k, w in variants.items()
    }
    n = round(case.t_final / case.params.h)
    best = dict.fromkeys(cases, math.inf)
    for c in cases.values():
        run_case(c)  # compile and warm
    for _ in range(repeat):
        for k, c in cases.items():
            t0 = time.perf_counter()
            run_case(c)
            best[k] = min(best[k], time.perf_counter() - t0)
    base = best["no sea"]
    print(f"remus-helix, {n} steps, best of {repeat} interleaved runs")
    for k, v in best.items():
        print(f"  {k:28s} {1e6 * v / n:7.3f} µs/step  {v / base:5.3f}×")


def part_targets(seeds: int, nav: bool, first: int = 1) -> None:
    """remus-compare-waves(-nav) over the sea's seeds first, ..., first + seeds − 1."""
    name = "remus-compare-waves-nav" if nav else "remus-compare-waves"
    got = load_comparison(name)
    assert got is not None, name
    spec, scen = got
    ctrls = ("vfo-adr", "alos", "gvf")
    per: dict[str, list[dict[str, float]]] = {c: [] for c in ctrls}
    t0 = time.perf_counter()
    window = None
    for s in range(first, first + seeds):
        seeds_of = {"disturbances.waves.seed": s} | ({"sensors.seed": s} if nav else {})
        built = load_scenario(scen, dict(spec.set) | seeds_of).build()
        cmp = compare(built, list(ctrls), threshold=spec.threshold, tuning=spec.tuning)
        window = cmp.window
        for r in cmp.runs:
            t = np.asarray(r.result.t)
            m = (t > cmp.window[0]) & (t <= cmp.window[1])
            dz = np.asarray(r.result["e_p"])[m, 1]
            per[r.name].append(
                {
                    "d": float(r.metrics["distance_mean"]),
                    "depth_rms": float(np.sqrt(np.mean(dz**2))) if m.any() else math.nan,
                    "speed": float(r.metrics["along_track_speed"]),
                    "lost": float(r.metrics["status"] != "ok"),
                }
            )
    wall = time.perf_counter() - t0
    print(f"{name}: sea seeds {first}-{first + seeds - 1}, window {window}, {wall:.0f} s")
    print("controller   d median  d worst  depth RMS median  worst   slowest ṡ  lost")
    for c in ctrls:
        rows = per[c]
        d = np.array([r["d"] for r in rows])
        z = np.array([r["depth_rms"] for r in rows])
        v = np.array([r["speed"] for r in rows])
        lost = int(sum(r["lost"] for r in rows))
        print(
            f"{c:12s} {np.median(d):8.4f} {d.max():8.4f}  {np.median(z):16.4f} {z.max():7.4f}"
            f"  {v.min():9.4f}  {lost:4d}"
        )
    vfo = np.array([r["d"] for r in per["vfo-adr"]])
    best = np.minimum([r["d"] for r in per["alos"]], [r["d"] for r in per["gvf"]])
    ratio = vfo / best
    print(
        f"VFO-ADR d / best of ALOS and GVF per seed: median {np.median(ratio):.3f}, worst "
        f"{ratio.max():.3f}; seeds at least 50 % below: {int(np.sum(ratio <= 0.5))} of {seeds}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("cost", "targets"), default="cost")
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--nav", action="store_true", help="remus-compare-waves-nav (auv-nav + filter)")
    ap.add_argument("--first-seed", type=int, default=1, help="the first sea seed")
    a = ap.parse_args()
    if a.part == "cost":
        part_cost(a.repeat)
    else:
        part_targets(a.seeds, a.nav, a.first_seed)


if __name__ == "__main__":
    main()
