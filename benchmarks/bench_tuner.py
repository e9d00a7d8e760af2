"""Which optimizer the tuner should use: evaluations to reach a target on a small real problem.

Usage (from the repository root)::

    python benchmarks/bench_tuner.py                 # 3 seeds, 240 evaluations per method
    python benchmarks/bench_tuner.py --seeds 5 --budget 400

The problem: ``paper-helix`` shortened to 10 s with η noise (0.1 mm / 0.05 mrad), objective
``mean ‖e_p‖ + 0.01 mean ‖Γτ‖`` over the window (2, 10], searching ω_o (position and attitude
groups) and k_p: three parameters, each candidate one compiled 10-s run. Every method runs one
batch per generation through :func:`vfoadr.tune.tune` with the same budget of candidates.

Prints per method and seed the best objective and the evaluations it took to come within 1 %
of the best value any method found (the target), then the median over the seeds and the wall
time. CMA-ES runs when the ``cma`` package imports (``pip install cma``); otherwise it says so.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

SHORT = {
    "simulation.t_final": 10.0,
    "metrics.windows": [[2.0, 10.0]],
    "disturbances.noise.white_std": [1e-4, 1e-4, 1e-4, 5e-5, 5e-5, 5e-5],
}
PARAMS = "omega_o_pos,omega_o_att,k_p"


def main() -> None:
    """Run the comparison and print the table."""
    from vfoadr.tune import tune

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--budget", type=int, default=240, help="candidates per method and seed")
    args = ap.parse_args()
    methods: list[tuple[str, str, int]] = [("DE pop 8", "de", 8), ("DE pop 16", "de", 16)]
    try:
        import cma  # noqa: F401

        methods += [("CMA-ES pop 8", "cma", 8), ("CMA-ES pop 16", "cma", 16)]
        cma_note = ""
    except ImportError:
        cma_note = "CMA-ES: skipped (the cma package is not installed: pip install cma)"
    print(f"bench_tuner: {platform.processor() or platform.machine()}, budget {args.budget}")
    print(f"problem: paper-helix 10 s, noise, {PARAMS}")
    runs: dict[str, list[tuple[list[dict[str, float]], float]]] = {}
    for label, opt, pop in methods:
        runs[label] = []
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            r = tune(
                "paper-helix",
                params=PARAMS,
                overrides=SHORT,
                seed=seed,
                popsize=pop,
                budget=args.budget,
                optimizer=opt,
            )
            runs[label].append((r.history, time.perf_counter() - t0))
    target = min(h[-1]["best"] for v in runs.values() for h, _ in v) * 1.01
    print(f"target: objective <= {target:.5g} (1 % above the best found)")
    print(f"{'method':16s}{'seed':>5s}{'best J':>11s}{'evals to target':>17s}{'wall s':>8s}")
    for label, v in runs.items():
        hits = []
        for seed, (hist, wall) in enumerate(v):
            reach = next((int(h["evaluations"]) for h in hist if h["best"] <= target), None)
            hits.append(reach if reach is not None else float("inf"))
            shown = "not reached" if reach is None else str(reach)
            print(f"{label:16s}{seed:5d}{hist[-1]['best']:11.5g}{shown:>17s}{wall:8.1f}")
        med = statistics.median(hits)
        print(f"{label:16s}{'med':>5s}{'':11s}{med:>17}")
    if cma_note:
        print(cma_note)


if __name__ == "__main__":
    main()
