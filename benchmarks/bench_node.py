"""Timing of the controller node over loopback DDS: latency, jitter and messages lost per step.

Usage (from the repository root, with the ``robot`` extra installed)::

    python benchmarks/bench_node.py                       # paper-helix, 3 s at h = 1 ms
    python benchmarks/bench_node.py --t-final 10 --h 0.002
    python benchmarks/bench_node.py --modes lockstep      # one mode only

Starts ``vfoadr node`` as a child process and runs the simulated vehicle in this one
(:func:`vfoadr.robot.sil.run_sil`), on the loopback-only DDS domain, in both modes:

* ``lockstep``: publish sample k, wait for the command stamped k, integrate (as fast as the
  loop goes): the round trip measured is the transport plus the node's step;
* ``realtime``: one step every h of the wall clock with the latest command (zero-order hold):
  a command that misses its step is *late* (applied one step later).

Prints, per mode: the round trip of a step (publication of the odometry sample to the arrival
of its WrenchStamped) as median, p90, p99 and max, its jitter (standard deviation), the
samples and commands lost (published minus taken by the other side), the lock-step resends /
real-time late commands, the wall time per step, and the largest position difference from
the in-process run of the same scenario.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys

import numpy as np


def main() -> int:
    """Run the benchmark and print its figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="paper-helix")
    ap.add_argument("--t-final", type=float, default=3.0)
    ap.add_argument("--h", type=float, default=0.001)
    ap.add_argument("--modes", nargs="+", default=["lockstep", "realtime"])
    ap.add_argument("--domain", type=int, default=199)
    a = ap.parse_args()

    from vfoadr.robot.dds import DdsSettings
    from vfoadr.robot.sil import run_sil
    from vfoadr.scenarios import load_scenario, parse_overrides

    sets = [f"simulation.t_final={a.t_final:g}", f"simulation.h={a.h:g}"]
    sc = load_scenario(a.scenario, parse_overrides(sets))
    settings = DdsSettings(domain_id=a.domain)
    print("command:", " ".join([os.path.basename(sys.executable), *sys.argv]))
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, {platform.system()} "
        f"{platform.release()}, Python {platform.python_version()}"
    )
    print(f"scenario: {a.scenario} {' '.join(sets)}; {settings.describe()}")
    for mode in a.modes:
        o = run_sil(sc, a.scenario, sets, settings, mode=mode)
        tr = o.transport
        lat = tr["latency_s"] * 1e3
        node = json.loads(o.node_stats.splitlines()[-1]) if o.node_stats else {}
        samples_lost = tr["published"] - node.get("received", 0)
        commands_lost = node.get("published", 0) - tr["received"]
        steps = tr["steps"]
        per = tr["wall_s"] / steps * 1e3
        print(f"\n{mode}: {steps} steps in {tr['wall_s']:.2f} s ({per:.3f} ms/step)")
        print(
            f"  round trip (ms): median {np.median(lat):.3f}  p90 {np.percentile(lat, 90):.3f}  "
            f"p99 {np.percentile(lat, 99):.3f}  max {lat.max():.3f}  jitter (std) {lat.std():.3f}"
        )
        print(
            f"  lost: samples {samples_lost}, commands {commands_lost}; "
            f"resent {tr['resent']}, late {tr['late']} ({tr['late'] / steps:.1%})"
        )
        c = o.comparison
        print(
            f"  vs in-process: max |Δp| {c['position_m']:.3g} m, max |Δattitude| "
            f"{c['attitude_rad']:.3g} rad; final ‖e_p‖ {o.final_e_p:.4f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
