"""The ESO fed the delivered generalised force (``eso_delivered``) on the actuated REMUS 100.

Usage (from the repository root)::

    python benchmarks/eso_delivered.py                  # the table of docs/guide/remus.md
    python benchmarks/eso_delivered.py --omega 2,4,8    # ω_o of the option's rows

Runs ``remus-helix`` (VFO-ADR on REMUS 100 with propeller, rudder and stern planes, SPEC §14)
three ways: today's ESO (known input: the commanded Γτ), ``eso_delivered = 1`` (known input: the
plant's ``tau_act``, SPEC §14.7) at the scenario's ω_o = 2 rad/s, and the option at higher ω_o.
Prints, from the true state: the convergence time (true distance to the helix below 0.5 m for
good), the fraction of the first 60 s with a fin (rudder or stern planes) saturated, the mean
true distance and mean ‖Γτ‖ over (200, 300] s. Deterministic (no noise); the wall time is the
machine's.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from vfoadr.compare.compare import reference_twin
from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario
from vfoadr.simulation.path_metrics import common_metrics

#: ``eso_delivered`` weights per body axis (X, Y, Z, K, M, N): none (today's ESO); all six; the
#: fins' axes (their side forces Y, Z and moments M, N; the propeller's X and K stay commanded);
#: M and N only.
WEIGHTS = {
    "command": (0.0,) * 6,
    "all": (1.0,) * 6,
    "fins": (0.0, 1.0, 1.0, 0.0, 1.0, 1.0),
    "MN": (0.0, 0.0, 0.0, 0.0, 1.0, 1.0),
}


def fin_saturated_fraction(t: np.ndarray, alloc: np.ndarray, t1: float = 60.0) -> float:
    """Fraction of [0, t1] during which the rudder or the stern planes sat at a limit."""
    w = t <= t1
    sat = (alloc[w, 1] != 0.0) | (alloc[w, 2] != 0.0)
    return float(np.mean(sat))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--omega", default="2,4,8", help="attitude ω_o (rad/s) of the option's rows")
    ap.add_argument("--omega-p", type=float, default=2.0, help="position ω_o (rad/s), all rows")
    ap.add_argument("--weights", default="command,all,fins,MN", help="rows of WEIGHTS to run")
    ap.add_argument("--threshold", type=float, default=0.5, help="convergence threshold (m)")
    args = ap.parse_args()
    b = load_scenario("remus-helix").build()
    rows: list[tuple[str, dict[str, object]]] = [("today's ESO (omega_o 2)", {})]
    for wname, weights in WEIGHTS.items():
        if wname not in args.weights.split(","):
            continue
        for w in (float(v) for v in args.omega.split(",")):
            ch = {"eso_delivered": weights, "omega_o": (args.omega_p,) * 3 + (w,) * 3}
            rows.append((f"{wname}, omega_o {args.omega_p:g}/{w:g}", ch))
    cases = []
    for _, ch in rows:
        p = b.params.with_(**ch)
        cases.append(b.case(p))
    t0 = time.perf_counter()
    res = run_batch(cases, log=True, decimation=1)
    wall = time.perf_counter() - t0
    twin = reference_twin(b)
    assert res.results is not None
    print("remus-helix, true state; distance to the helix by projection onto its twin")
    head = f"{'ESO':<28} {'t conv (s)':>10} {'fins sat 0-60 s':>16} {'mean d (m)':>11} {'|Gt|':>7}"
    print(head)
    for (name, _), st, r in zip(rows, res.status, res.results, strict=True):
        if st != "completed":
            print(f"{name:<28} stopped: {st}")
            continue
        m = common_metrics(r, twin, window=(200.0, 300.0), threshold=args.threshold)
        sat = fin_saturated_fraction(np.asarray(r.t), np.asarray(r["alloc"]))
        tc = m["convergence_time"]
        print(
            f"{name:<28} {tc:>10.1f} {100.0 * sat:>15.1f}% "
            f"{m['distance_mean']:>11.3f} {m['tau_mean']:>7.2f}"
        )
    print(f"{len(cases)} runs in {wall:.1f} s (compile included)")


if __name__ == "__main__":
    main()
