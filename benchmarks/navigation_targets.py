"""The navigation targets, measured on the true state (docs/guide/sensors-navigation.md).

Usage (from the repository root)::

    python benchmarks/navigation_targets.py            # 20 sensor seeds, wall times best of 3
    python benchmarks/navigation_targets.py --seeds 50 --repeat 1

Every real-sensing row is an ensemble over ``--seeds`` sensor seeds (the scenario's own seed and
the next ones, one batch): the median and the worst run, and how many runs lost their path
(SPEC §6.2). Rows:

- ``remus-helix`` (ideal sensing) and ``remus-helix-nav`` (``auv-nav`` and the filter): the mean
  true distance to the helix over (200, 300] (the comparison's distance, from the logged true
  positions), the mean ‖Γτ‖ and its ratio to the ideal run's, stops, the filter's position error
  RMS over the same window, and the loop's wall time (best of ``--repeat``, compiled, no
  logging overhead beyond the scenario's decimation) and its ratio;
- ``remus-waypoints-nav``: the mean and largest true distance to the route over the last metric
  window (1000, 1100], the last leg (the run ends at the last waypoint, about 1165 s);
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

from vfoadr.compare.compare import reference_twin
from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario, parse_overrides
from vfoadr.scenarios.ensemble import ensemble_scenarios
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


def _seeds(name: str, n: int, sets: list[str] | None = None):  # type: ignore[no-untyped-def]
    # the scenario over n sensor seeds in one logged batch
    _, _, scs = ensemble_scenarios(load_scenario(name, parse_overrides(sets or [])), n)
    built = [s.build() for s in scs]
    br = run_batch([b.case() for b in built], log=True, decimation=built[0].decimation)
    assert br.results is not None
    return built, br


def _window_stats(built, res, window, twin=None):  # type: ignore[no-untyped-def]
    # the comparison's twin of the path (one for every seed of a scenario) where given
    m = common_metrics(res, built.path if twin is None else twin, window=window)
    t = res.t
    sel = (t > window[0]) & (t <= window[1])
    pos_rms = float(np.sqrt((res["nav_error"][sel, :3] ** 2).sum(axis=1).mean()))
    return m, pos_rms


def _ens_line(built, br, window):  # type: ignore[no-untyped-def]
    # median and worst (largest) of the true distance, its max and the filter's error RMS
    twin = reference_twin(built[0])
    rows = [_window_stats(b, r, window, twin) for b, r in zip(built, br.results, strict=True)]
    d = np.array([m["distance_mean"] for m, _ in rows])
    dmax = np.array([m["distance_max"] for m, _ in rows])
    tau = np.array([m["tau_mean"] for m, _ in rows])
    nav = np.array([p for _, p in rows])
    lost = sum(s != "completed" for s in br.status)
    return (
        f"distance median {np.median(d):.3f} m, worst {d.max():.3f} (largest max "
        f"{dmax.max():.3f}), ‖Γτ‖ median {np.median(tau):.2f}, filter position error RMS median "
        f"{np.median(nav):.3f} m, worst {nav.max():.3f}; not completed {lost}/{len(d)}"
    ), np.median(tau)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    n = args.seeds

    print("REMUS 100 helix, window (200, 300], true state")
    built, br, res, wall0 = _run("remus-helix", repeat=args.repeat)
    m0, _ = _window_stats(built, res, (200.0, 300.0))
    print(
        f"  remus-helix (ideal)  distance {m0['distance_mean']:.3f} m (max "
        f"{m0['distance_max']:.3f}), ‖Γτ‖ {m0['tau_mean']:.2f}, {br.status[0]}, loop {wall0:.2f} s"
    )
    _, _, _, wall = _run("remus-helix-nav", repeat=args.repeat)
    built_n, br_n = _seeds("remus-helix-nav", n)
    line, tau = _ens_line(built_n, br_n, (200.0, 300.0))
    print(
        f"  remus-helix-nav, {n} seeds: {line}; ‖Γτ‖ {tau / m0['tau_mean']:.3f}× ideal; "
        f"loop of seed 1 {wall:.2f} s ({wall / wall0:.2f}× ideal)"
    )

    built_w, br_w = _seeds("remus-waypoints-nav", n)
    line, _ = _ens_line(built_w, br_w, (1000.0, 1100.0))
    print(f"remus-waypoints-nav, last leg (1000, 1100], {n} seeds: {line}")

    print("paper-helix-mocap, (90, 100], true state")
    built, br, res, _ = _run("paper-helix-mocap", ["sensors.suite=ideal", "navigation.filter=none"])
    w = br.metrics[0]["window_means"]["(90, 100]"]
    print(
        f"  same settings, ideal sensing   ‖e_p‖ {w['e_p']:.4f}, ‖Γτ‖ {w['tau']:.3f}, "
        f"v_path {w['v_path']:.4f} m/s ({w['e_p'] / TABLE2[0]:.2f}×, {w['tau'] / TABLE2[1]:.2f}× "
        f"the Table-1 run; {w['tau'] / PAPER_TAU:.2f}× the paper's ‖Γτ‖), {br.status[0]}"
    )
    _, br_m = _seeds("paper-helix-mocap", n)
    ws = [m["window_means"]["(90, 100]"] for m in br_m.metrics]
    ep = np.array([v["e_p"] for v in ws])
    tau_m = np.array([v["tau"] for v in ws])
    vp = np.array([v["v_path"] for v in ws])
    lost = sum(s != "completed" for s in br_m.status)
    print(
        f"  mocap-imu + filter, {n} seeds  ‖e_p‖ median {np.median(ep):.4f}, worst {ep.max():.4f}; "
        f"‖Γτ‖ median {np.median(tau_m):.3f}, worst {tau_m.max():.3f}; v_path median "
        f"{np.median(vp):.4f}, slowest {vp.min():.4f} m/s; not completed {lost}/{n}"
    )


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"({time.perf_counter() - t0:.0f} s)")
