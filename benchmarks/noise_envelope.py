"""Run the noise-envelope studies (Table-1 and tuned gains), time them, draw the figure.

Usage (from the repository root)::

    python benchmarks/noise_envelope.py                   # into vfoadr-out/noise-envelope/
    python benchmarks/noise_envelope.py --out DIR --workers 2

Runs the built-in studies ``noise-envelope`` (the paper's Table-1 gains) and
``noise-envelope-tuned`` (the gains ``vfoadr tune`` found for motion-capture-like noise, see
docs/guide/tuning.md) with local processes, 8 noise levels × 20 noise seeds each, prints the
wall time of each, then the median, the 95th percentile and the worst run of the (90, 100] window
means of ‖e_p‖ (of the true state, SPEC §19) and ‖Γτ‖ per noise level, with the runs that stopped
and those that lost their path or crawled (SPEC §6.2), and writes
``noise_envelope.png`` (both gain sets) into the output folder.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path


def main() -> None:
    """Run both studies and write the figure."""
    from vfoadr.studies import load_study, make_executor, plan_study, run_study
    from vfoadr.tune.envelope import save_noise_envelope

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="vfoadr-out/noise-envelope")
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    out = Path(args.out)
    folders = {}
    for label, name in (("Table-1 gains", "noise-envelope"), ("tuned", "noise-envelope-tuned")):
        plan = plan_study(load_study(name))
        ex = make_executor("local", workers=args.workers)
        t0 = time.perf_counter()
        try:
            outcome = run_study(plan, out / name, ex, figures=False)
        finally:
            ex.close()
        print(
            f"{name}: {len(plan.runs)} runs in {time.perf_counter() - t0:.1f} s "
            f"({outcome.ran} ran, {outcome.stopped} stopped)"
        )
        folders[label] = out / name
    rows = save_noise_envelope(folders, out / "noise_envelope.png")
    print("(90, 100] window means; ‖e_p‖ of the true state")
    print(
        f"{'gains':14s}{'σ_pos [m]':>10s}{'runs':>5s}{'stop':>5s}{'lost':>5s}"
        f"{'‖e_p‖ p50':>11s}{'p95':>9s}{'max':>9s}{'‖Γτ‖ p50':>10s}{'p95':>9s}{'max':>9s}"
    )
    for r in rows:
        print(
            f"{r['gains']:14s}{r['sigma']:10.1e}{int(r['runs']):5d}{int(r['stopped']):5d}"
            f"{int(r['lost']):5d}{r['e_p_p50']:11.4g}{r['e_p_p95']:9.4g}{r['e_p_max']:9.4g}"
            f"{r['tau_p50']:10.4g}{r['tau_p95']:9.4g}{r['tau_max']:9.4g}"
        )
    print(f"wrote {out / 'noise_envelope.png'}")


if __name__ == "__main__":
    main()
