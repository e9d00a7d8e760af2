"""Wall time of the reference (numpy) closed loop on the paper scenario.

Usage: ``python benchmarks/bench_reference.py [seconds-of-simulated-time]`` (default 10 s of the
100 s scenario; the per-step figure does not depend on the horizon).
"""

import sys
import time

from vfoadr.scenarios import load_scenario, run_scenario


def main() -> None:
    t_sim = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    for name in ("paper-helix", "paper-helix-synthetic"):
        sc = load_scenario(name, {"simulation.t_final": t_sim, "output.figures": False})
        n = round(t_sim / sc.simulation.h)
        t0 = time.perf_counter()
        run_scenario(sc)
        wall = time.perf_counter() - t0
        print(
            f"{name:24s} reference: {n} steps in {wall:.2f} s = {wall / n * 1e6:.0f} µs/step "
            f"(100 s scenario ≈ {wall / n * 1e5:.0f} s)"
        )


if __name__ == "__main__":
    main()
