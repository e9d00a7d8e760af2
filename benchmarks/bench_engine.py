"""Reference vs compiled engine on the paper scenario, compile and cache-load times, batches.

Usage::

    python benchmarks/bench_engine.py            # everything (about 4 minutes on 2 cores)
    python benchmarks/bench_engine.py --quick    # B up to 256, reference on 10 s only

Prints: reference and fast wall time and µs per step on the 100 s paper scenario and their
ratio; cold compile and warm cache-load time of the kernel (fresh processes, fresh caches);
``vfoadr run paper-helix`` as a whole process (figures included) warm and cold; batch
throughput in µs per vehicle-step for B = 1, 16, 256, 1000; peak memory of the B = 1000 batch.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

CHILD_COMPILE = """
import time
t0 = time.perf_counter()
from vfoadr.engine import prepare
from vfoadr.paths import helix
t1 = time.perf_counter()
sec, cached = prepare(helix(4.0))
print(f"{t1 - t0:.3f} {sec:.3f} {int(cached)}")
"""

CHILD_BATCH = """
import resource, sys, time
import numpy as np
from vfoadr.engine import Case, prepare, run_batch
from vfoadr.scenarios import load_scenario
B = int(sys.argv[1])
b = load_scenario("paper-helix").build()
prepare(b.path)
rng = np.random.default_rng(0)
cases = [Case(b.vehicle, b.path, b.params, b.eta0 + rng.normal(scale=1e-3, size=6), b.nu0,
              b.t_final) for _ in range(B)]
t0 = time.perf_counter()
res = run_batch(cases)
wall = time.perf_counter() - t0
n = B * round(b.t_final / b.params.h)
ok = sum(s == "completed" for s in res.status)
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{wall:.3f} {res.run_seconds:.3f} {n} {ok} {rss:.0f}")
"""


def _env(cache: str | None) -> dict[str, str]:
    env = dict(os.environ)
    if cache is not None:
        env["VFOADR_CACHE_DIR"] = os.path.join(cache, "vfoadr")
        env["NUMBA_CACHE_DIR"] = os.path.join(cache, "numba")
    return env


def _child(code: str, *args: str, cache: str | None = None) -> list[str]:
    out = subprocess.run(
        [sys.executable, "-c", code, *args],
        env=_env(cache),
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout.split()


def _timed(cmd: list[str], cache: str | None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, env=_env(cache), check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()

    from vfoadr.engine import prepare, simulate_fast
    from vfoadr.scenarios import load_scenario
    from vfoadr.simulation.closed_loop import simulate_closed_loop

    print(f"machine: {os.cpu_count()} cores, python {sys.version.split()[0]}")
    b = load_scenario("paper-helix").build()
    n = round(b.t_final / b.params.h)
    a = (b.vehicle, b.path, b.params, b.eta0, b.nu0)
    prepare(b.path)
    fast = []
    for _ in range(3):
        t0 = time.perf_counter()
        simulate_fast(*a, t_final=b.t_final, decimation=10)
        fast.append(time.perf_counter() - t0)
    t_fast = min(fast)
    t_ref_sim = 10.0 if args.quick else b.t_final
    t0 = time.perf_counter()
    simulate_closed_loop(*a, t_final=t_ref_sim, decimation=10)
    t_ref = (time.perf_counter() - t0) * b.t_final / t_ref_sim
    print("\npaper scenario (100 s, h = 1 ms, 100000 steps), one run:")
    print(
        f"  reference (numpy): {t_ref:8.2f} s  {t_ref / n * 1e6:8.1f} µs/step"
        + ("  (extrapolated from 10 s)" if args.quick else "")
    )
    print(
        f"  fast (numba):      {t_fast:8.3f} s  {t_fast / n * 1e6:8.2f} µs/step"
        f"  (best of 3, logging every 10th sample)"
    )
    print(f"  ratio reference / fast: {t_ref / t_fast:.0f}x")

    with tempfile.TemporaryDirectory() as cache:
        imp, cold, hit = _child(CHILD_COMPILE, cache=cache)
        _, warm, hit2 = _child(CHILD_COMPILE, cache=cache)
        print("\nkernel compile / cache load (fresh processes, empty caches first):")
        print(f"  import of vfoadr.engine: {float(imp):.2f} s")
        print(f"  cold compile: {float(cold):.2f} s (from cache: {hit == '1'})")
        print(f"  warm load:    {float(warm):.2f} s (from cache: {hit2 == '1'})")
    cli = [sys.executable, "-m", "vfoadr.cli", "run", "paper-helix", "-q"]
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        cold_cli = _timed([*cli, "--out", os.path.join(out, "a")], cache)
        warm_cli = min(_timed([*cli, "--out", os.path.join(out, f"b{i}")], cache) for i in range(3))
    print("\n`vfoadr run paper-helix` as a whole process (figures included):")
    print(f"  cold caches: {cold_cli:.2f} s   warm: {warm_cli:.2f} s (best of 3)")

    print("\nbatches of the paper scenario (metrics only, both cores):")
    for B in (1, 16, 256) + (() if args.quick else (1000,)):
        wall, run_s, steps, ok, rss = _child(CHILD_BATCH, str(B))
        us = float(run_s) / int(steps) * 1e6
        print(
            f"  B = {B:5d}: {float(wall):8.2f} s, {us:6.3f} µs/vehicle-step, "
            f"{ok}/{B} completed, peak RSS {float(rss):.0f} MiB"
        )


if __name__ == "__main__":
    main()
