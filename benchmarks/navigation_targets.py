"""The navigation targets, measured on the true state (docs/guide/sensors-navigation.md).

Usage (from the repository root)::

    python benchmarks/navigation_targets.py            # all rows, wall times best of 3
    python benchmarks/navigation_targets.py --repeat 1

Rows:

- ``remus-helix`` (ideal sensing) and ``remus-helix-nav`` (``auv-nav`` and the filter): the mean
  true distance to the helix over (200, 300] (the comparison's distance, from the logged true
  positions), the mean ‖Γτ‖ and its ratio to the ideal run's, stops, the filter's position error
  RMS over the same window, and the loop's wall time (best of ``--repeat``, compiled, no
  logging overhead beyond the scenario's decimation) and its ratio;
- ``remus-waypoints-nav``: the mean and largest true distance to the route over the last metric
  window (1300, 1400], the last leg;
- ``paper-helix-mocap`` (``mocap-imu`` and the filter, its recommended controller settings) and
  the same settings with ideal sensing and no filter: true ‖e_p‖, ‖Γτ‖ and the speed along the
  path v_path over (90, 100], against the Table-1 run (0.0083, 0.118) and the paper's ‖Γτ‖
  (0.0906) for the latter.

Timing is wall time on a shared machine: compare the ratios within one run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario, parse_overrides
from vfoadr.simulation.path_metrics import common_metrics

#: The Table-1 run with ideal sensing, (90, 100]: ‖e_p‖ (the paper's Table 2 too) and ‖Γτ‖.
TABLE2 = (0.0083, 0.118)
#: The paper's own ‖Γτ‖ over (90, 100] (Table 2).
PAPER_TAU = 0.0906


def _run(name: str, sets: list[str] | None = None, repeat: int = 1):  # type: ignore[no-untyped-def]
    built = load_scenario(name, parse_overrides(sets or [])).build()
    best = np.inf
    br = None
    for _ in range(repeat):
        br = run_batch([built.case()], log=True, decimation=built.decimation)
        best = min(best, br.run_seconds)
    assert br is not None and br.results is not None
    return built, br, br.results[0], best


def _window_stats(built, res, window):  # type: ignore[no-untyped-def]
    m = common_metrics(res, built.path, window=window)
    t = res.t
    sel = (t > window[0]) & (t <= window[1])
    pos_rms = float(np.sqrt((res["nav_error"][sel, :3] ** 2).sum(axis=1).mean()))
    return m, pos_rms


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    print("REMUS 100 helix, window (200, 300], true state")
    rows = {}
    for name in ("remus-helix", "remus-helix-nav"):
        built, br, res, wall = _run(name, repeat=args.repeat)
        m, pos_rms = _window_stats(built, res, (200.0, 300.0))
        rows[name] = (m, pos_rms, wall, br.status[0])
    ideal = rows["remus-helix"]
    for name, (m, pos_rms, wall, status) in rows.items():
        print(
            f"  {name:18s} distance {m['distance_mean']:.3f} m (max {m['distance_max']:.3f}), "
            f"‖Γτ‖ {m['tau_mean']:.2f} ({m['tau_mean'] / ideal[0]['tau_mean']:.3f}× ideal), "
            f"{status}, filter position error RMS {pos_rms:.3f} m, "
            f"loop {wall:.2f} s ({wall / ideal[2]:.2f}× ideal)"
        )

    built, br, res, _ = _run("remus-waypoints-nav")
    m, pos_rms = _window_stats(built, res, (1300.0, 1400.0))
    print(
        f"remus-waypoints-nav, last leg (1300, 1400]: true distance mean "
        f"{m['distance_mean']:.3f} m, max {m['distance_max']:.3f} m, {br.status[0]}, "
        f"filter position error RMS {pos_rms:.3f} m"
    )

    print("paper-helix-mocap, (90, 100], true state")
    for label, sets in (
        ("mocap-imu + filter", []),
        ("same settings, ideal sensing", ["sensors.suite=ideal", "navigation.filter=none"]),
    ):
        built, br, res, _ = _run("paper-helix-mocap", sets)
        w = br.metrics[0]["window_means"]["(90, 100]"]
        ratio = (
            f" ({w['e_p'] / TABLE2[0]:.2f}×, {w['tau'] / TABLE2[1]:.2f}× the Table-1 run; "
            f"{w['tau'] / PAPER_TAU:.2f}× the paper's ‖Γτ‖)"
        )
        print(
            f"  {label:30s} ‖e_p‖ {w['e_p']:.4f}, ‖Γτ‖ {w['tau']:.3f}, "
            f"v_path {w['v_path']:.4f} m/s"
            + (ratio if "ideal" in label else "")
            + f", {br.status[0]}"
        )


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"({time.perf_counter() - t0:.0f} s)")
