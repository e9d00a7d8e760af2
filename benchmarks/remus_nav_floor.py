"""The navigation floor under VFO-ADR's distance on ``remus-compare-nav``, and what lowers it.

Usage (from the repository root)::

    python benchmarks/remus_nav_floor.py                    # the shipped auv-nav, then better fixes
    python benchmarks/remus_nav_floor.py --std 0.5          # the shipped suite only
    python benchmarks/remus_nav_floor.py --seeds 20         # sensor seeds per row (default 20)

A controller that kept its navigation's estimate exactly on the path would leave the true
position off it by the filter's position error δp = p̂ − p, less its part along the path: the
floor is the window mean of ‖δp − (t̂ᵀδp) t̂‖, t̂ the unit tangent of the helix
x = R sin(kz), y = R cos(kz) at the true depth, t̂ ∝ (R k cos(kz), −R k sin(kz), 1) (computed
here from the scenario's R and k, independently of the library's path code). No controller can
be closer on average than about this floor (it is not a strict bound: the two errors may
partly cancel).

For each USBL fix σ (``--std``, default the shipped 0.5 m and then 0.25 and 0.1 m; its constant
bias ``--bias`` as shipped, (0.05, −0.05, 0) m, or 0) the script runs VFO-ADR as
``vfoadr compare remus-compare-nav`` does (the comparison's ``[set]``) and prints, over the
comparison's window (200, 300] s: VFO-ADR's mean true distance, the filter's RMS position error,
the floor, and the ratio to VFO-ADR's mean distance with ideal sensing (``remus-compare``; the
issue's target: at most 2), each as the median and the worst over ``--seeds`` sensor seeds
(``sensors.seed`` = 1, 2, ...). Every figure is of the true state.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from vfoadr.compare import compare, load_comparison
from vfoadr.scenarios import load_scenario, parse_overrides


def vfo_adr(name: str, sets: list[str]) -> tuple[float, float, float, tuple[float, float]]:
    """VFO-ADR on a built-in comparison: mean true distance, RMS nav δp, the floor, window."""
    got = load_comparison(name)
    assert got is not None, name
    spec, scen = got
    sc = load_scenario(scen, dict(spec.set) | parse_overrides(sets))
    built = sc.build()
    cmp = compare(built, ["vfo-adr"], threshold=spec.threshold, tuning=spec.tuning)
    run = cmp.runs[0]
    lo, hi = cmp.window
    floor = math.nan
    res = run.result
    if "nav_error" in res:
        t = np.asarray(res.t)
        sel = (t > lo) & (t <= hi)
        dp = np.asarray(res["nav_error"])[sel, :3]
        z = np.asarray(res["eta"])[sel, 2]
        R, k = float(sc.path.params["R"]), float(sc.path.params["k"])
        tg = np.stack([R * k * np.cos(k * z), -R * k * np.sin(k * z), np.ones_like(z)], axis=1)
        tg /= np.linalg.norm(tg, axis=1)[:, None]
        perp = dp - np.sum(dp * tg, axis=1)[:, None] * tg
        floor = float(np.mean(np.linalg.norm(perp, axis=1)))
    m = run.metrics
    rms = float(m.get("nav_position_rms", math.nan))
    return float(m["distance_mean"]), rms, floor, (lo, hi)


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--std", type=float, action="append", help="USBL fix σ (m); repeatable")
    ap.add_argument("--bias", choices=["shipped", "0"], default="shipped")
    ap.add_argument("--seeds", type=int, default=20, help="sensor seeds per row")
    args = ap.parse_args()
    stds = args.std or [0.5, 0.25, 0.1]
    ideal, _, _, win = vfo_adr("remus-compare", [])
    print(f"remus-compare (ideal sensing): VFO-ADR mean true distance {ideal:.4g} m, window {win}")
    print(f"sensor seeds 1-{args.seeds}: median / worst")
    print("\n| USBL σ (m) | bias | mean d (m) | RMS nav δp (m) | floor ⊥ (m) | d / ideal |")
    print("|---|---|---|---|---|---|")
    for s in stds:
        sets = [f"sensors.position.std={s}"]
        if args.bias == "0":
            sets.append("sensors.position.bias=[0, 0, 0]")
        rows = np.array(
            [
                vfo_adr("remus-compare-nav", [*sets, f"sensors.seed={k}"])[:3]
                for k in range(1, args.seeds + 1)
            ]
        )
        d, rms, floor = rows.T
        cells = [f"{np.median(x):.4g} / {x.max():.4g}" for x in (d, rms, floor, d / ideal)]
        print(f"| {s:g} | {args.bias} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
