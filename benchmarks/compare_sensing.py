"""The built-in comparisons under real sensing against ideal sensing (docs/comparisons.md).

Usage (from the repository root)::

    python benchmarks/compare_sensing.py                       # both pairs, 20 sensor seeds
    python benchmarks/compare_sensing.py --pair remus --seeds 20
    python benchmarks/compare_sensing.py --pair paper --study-draws 20

Pairs (each: the ideal-sensing comparison, then the same settings under real sensing, where every
controller reads the navigation filter's estimate, SPEC §19.1):

- ``remus``: ``remus-compare`` (ideal) and ``remus-compare-nav`` (``auv-nav`` + ``eskf``);
  with ``--study-draws N`` the first N draws of ``remus-robustness-nav-aware``;
- ``paper``: ``paper-compare`` (ideal) and ``paper-compare-mocap`` (``mocap-imu`` + ``eskf``);
  with ``--study-draws N`` the first N draws of ``paper-robustness-mocap-nav``.

Printed per pair: the ideal-sensing table of every controller (mean true distance over the metric
window, convergence time, the along-track speed ṡ (a small distance at a crawl is no result),
mean ‖Γτ‖, status) and the wall time of its runs (best of ``--repeat``, and the first call's);
then the real-sensing comparison over ``--seeds`` sensor seeds (``sensors.seed`` = 1, 2, ...):
per controller the median and the worst seed of the mean true distance d, ṡ (the slowest),
‖Γτ‖, the filter's RMS position error and δp⊥ (its mean part across the path, SPEC §6.3), the
runs that stopped or lost their path, and per seed the margin d − (d_ideal + c δp⊥) for c = 1.25
and 1.1 (≤ 0: the controller loses nothing beyond what its navigation costs): its worst value
and how many seeds exceed 0; the ratio of VFO-ADR's median and worst d to its ideal-sensing d.
Every metric is of the true state. Wall time is of a shared machine: compare within one run.
The study's wall time includes compiling its batch loop when that is not cached yet.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from vfoadr.compare import compare, compare_study, load_comparison
from vfoadr.compare.compare import sensing_of
from vfoadr.scenarios import load_scenario, parse_overrides
from vfoadr.studies import load_study

PAIRS = {
    "remus": ("remus-compare", "remus-compare-nav", "remus-robustness-nav-aware"),
    "paper": ("paper-compare", "paper-compare-mocap", "paper-robustness-mocap-nav"),
}


def _fmt(v: Any, key: str = "") -> str:
    if isinstance(v, str):
        return v
    v = float(v)
    if v != v:  # not converged; no saturation signal (an ideal-τ plant)
        return "—" if key == "saturated_time" else "never"
    return f"{v:.4g}"


def run_comparison(name: str, sets: list[str], repeat: int = 2) -> tuple[Any, float, float]:
    """Run a built-in comparison as ``vfoadr compare NAME --set ...`` does, ``repeat`` times.

    Returns the comparison, the first wall time (compiling the loops when not cached) and the
    best wall time (compiled).
    """
    got = load_comparison(name)
    assert got is not None, name
    spec, scen = got
    overrides = dict(spec.set) | parse_overrides(sets)
    built = load_scenario(scen, overrides).build()
    walls = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        cmp = compare(built, spec.controllers, threshold=spec.threshold, tuning=spec.tuning)
        walls.append(time.perf_counter() - t0)
    return cmp, walls[0], min(walls)


def print_comparison(name: str, cmp: Any, first: float, best: float) -> None:
    """One table: controller, status, mean d, t conv, ṡ, mean ‖Γτ‖, t sat, RMS nav δp."""
    keys = ["distance_mean", "convergence_time", "along_track_speed", "tau_mean", "saturated_time"]
    nav = cmp.built.navigation is not None
    print(
        f"\n## {name}: {sensing_of(cmp.built)}; window {cmp.window}; five runs {best:.1f} s "
        f"wall compiled (first call {first:.1f} s)\n"
    )
    head = "| controller | status | mean d (m) | t conv (s) | ṡ (m/s) | mean ‖Γτ‖ | t sat (s) |"
    print(head + (" RMS nav δp (m) |" if nav else ""))
    print("|---" * (7 + nav) + "|")
    for r in cmp.runs:
        cells = [r.name, r.metrics["status"], *(_fmt(r.metrics[k], k) for k in keys)]
        if nav:
            cells.append(_fmt(r.metrics["nav_position_rms"]))
        print("| " + " | ".join(cells) + " |")


def vfo_adr_distance(cmp: Any) -> float:
    """VFO-ADR's mean true distance over the window."""
    return float(next(r for r in cmp.runs if r.name == "vfo-adr").metrics["distance_mean"])


def seed_table(name: str, ideal: Any, sets: list[str], seeds: int) -> float:
    """The comparison over sensor seeds 1..seeds, per controller; returns VFO-ADR's median d."""
    per: dict[str, list[dict[str, Any]]] = {}
    t0 = time.perf_counter()
    for k in range(1, seeds + 1):
        cmp, _, _ = run_comparison(name, [*sets, f"sensors.seed={k}"], repeat=1)
        for r in cmp.runs:
            per.setdefault(r.name, []).append(r.metrics)
    wall = time.perf_counter() - t0
    d0 = {r.name: float(r.metrics["distance_mean"]) for r in ideal.runs}
    print(
        f"\n## {name}: {sensing_of(cmp.built)}; window {cmp.window}; sensor seeds 1-{seeds} "
        f"({wall:.0f} s); median / worst seed\n"
    )
    print(
        "| controller | ideal d (m) | d (m) | ṡ (m/s) | mean ‖Γτ‖ | RMS nav δp (m) | nav δp⊥ (m) "
        "| stopped / lost | d − (d_ideal + 1.25 δp⊥), worst (seeds > 0) | same, 1.1 |"
    )
    print("|---" * 10 + "|")
    for ctrl, rows in per.items():
        d, v, tau, rms, cross = (
            np.array([float(m[key]) for m in rows])
            for key in (
                "distance_mean",
                "along_track_speed",
                "tau_mean",
                "nav_position_rms",
                "nav_cross_mean",
            )
        )
        st = [m["status"] for m in rows]
        stopped = sum(s.startswith("stopped") for s in st)
        lost = sum(s.startswith(("lost-path", "crawl")) for s in st)
        m125 = d - (d0[ctrl] + 1.25 * cross)
        m11 = d - (d0[ctrl] + 1.1 * cross)

        def mw(x: np.ndarray, low: bool = False) -> str:
            return f"{np.nanmedian(x):.4g} / {(np.nanmin(x) if low else np.nanmax(x)):.4g}"

        print(
            f"| {ctrl} | {d0[ctrl]:.4g} | {mw(d)} | {mw(v, True)} | {mw(tau)} | {mw(rms)} | "
            f"{mw(cross)} | {stopped} / {lost} | {np.nanmax(m125):+.4g} "
            f"({int(np.sum(m125 > 0))}) | {np.nanmax(m11):+.4g} ({int(np.sum(m11 > 0))}) |"
        )
    dv = np.array([float(m["distance_mean"]) for m in per["vfo-adr"]])
    print(
        f"\nvfo-adr mean true distance over {seeds} seeds: median {np.median(dv):.4g} m, worst "
        f"{dv.max():.4g} m; ideal {d0['vfo-adr']:.4g} m: {np.median(dv) / d0['vfo-adr']:.3g}× "
        f"(worst {dv.max() / d0['vfo-adr']:.3g}×)"
    )
    return float(np.median(dv))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pair", choices=[*PAIRS, "all"], default="all")
    ap.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="as for vfoadr compare"
    )
    ap.add_argument("--repeat", type=int, default=2, help="runs of each comparison (best wall)")
    ap.add_argument("--seeds", type=int, default=20, help="sensor seeds of the real-sensing one")
    ap.add_argument(
        "--study-draws", type=int, default=0, help="also the first N draws of the pair's study"
    )
    args = ap.parse_args()
    for key in PAIRS if args.pair == "all" else [args.pair]:
        ideal_name, real, study = PAIRS[key]
        ideal, first, best = run_comparison(ideal_name, args.set, args.repeat)
        print_comparison(ideal_name, ideal, first, best)
        seed_table(real, ideal, args.set, args.seeds)
        if args.study_draws > 0:
            spec = load_comparison(real)
            assert spec is not None
            st = load_study(study)
            t0 = time.perf_counter()
            sc = compare_study(
                st,
                spec[0].controllers,
                threshold=spec[0].threshold,
                tuning=spec[0].tuning,
                draws=args.study_draws,
            )
            wall = time.perf_counter() - t0
            n = len(sc.controllers) * args.study_draws
            print(
                f"\n## {real} --study {study} --draws {args.study_draws}: {wall:.1f} s wall, "
                f"{wall / n:.2f} s per run ({n} runs)\n"
            )
            print(sc.markdown(), end="")


if __name__ == "__main__":
    main()
