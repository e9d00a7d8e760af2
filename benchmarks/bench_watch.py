"""What the path watch (SPEC §6.2) costs a step: this tree against an earlier revision, one run.

Usage (from the repository root, with the test extras installed)::

    python benchmarks/bench_watch.py                   # against f1843d6 (before the watch)
    python benchmarks/bench_watch.py --rev REV --repeats 9

Checks REV out into a temporary git worktree and times, in fresh processes taking turns (so
both see the same machine load), the compiled loop of ``paper-helix`` (100 000 steps) and of
``remus-helix-nav`` (15 000 steps, sensors and the filter): the best of ``--repeats`` calls of
``run_one`` each, in µs per step, and the ratio this tree / REV. Each child uses its own
compile cache, so neither reads the other's machine code. On ``paper-helix`` the watch (and the
mission-end check) is the only change of the loop since f1843d6; ``remus-helix-nav`` has the
filter's consider states and the REMUS scenarios' new controller block too.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

CHILD = r"""
import sys, time
import numpy as np
from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario
name, repeats = sys.argv[1], int(sys.argv[2])
b = load_scenario(name).build()
case = b.case()
run_batch([case])  # compile or load
best = float("inf")
for _ in range(repeats):
    br = run_batch([case])
    best = min(best, br.run_seconds)
n = round(b.t_final / b.params.h)
print(f"{1e6 * best / n:.4f}")
"""

ROOT = Path(__file__).resolve().parent.parent


def _time(src: Path, cache: Path, name: str, repeats: int) -> float:
    env = dict(os.environ, PYTHONPATH=str(src), VFOADR_CACHE_DIR=str(cache))
    out = subprocess.run(
        [sys.executable, "-c", CHILD, name, str(repeats)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rev", default="f1843d6", help="the revision to compare with")
    ap.add_argument("--repeats", type=int, default=7, help="timed runs per process")
    ap.add_argument("--rounds", type=int, default=3, help="processes per tree and scenario")
    ap.add_argument(
        "--scenario",
        action="append",
        help="a scenario to time (repeatable; default paper-helix and remus-helix-nav)",
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), args.rev],
            check=True,
            capture_output=True,
        )
        try:
            for name in args.scenario or ("paper-helix", "remus-helix-nav"):
                best = {"this tree": float("inf"), args.rev: float("inf")}
                for _ in range(args.rounds):
                    for label, src in (("this tree", ROOT / "src"), (args.rev, old / "src")):
                        cache = Path(tmp) / f"cache-{label.replace(' ', '-')}"
                        best[label] = min(best[label], _time(src, cache, name, args.repeats))
                new, ref = best["this tree"], best[args.rev]
                print(
                    f"{name:16s} this tree {new:7.3f} µs/step   {args.rev} {ref:7.3f} µs/step   "
                    f"ratio {new / ref:.3f}"
                )
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                check=False,
                capture_output=True,
            )


if __name__ == "__main__":
    main()
