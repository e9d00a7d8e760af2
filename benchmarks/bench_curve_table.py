"""Cost of the curve-table kernels (the parametric twin) per call, compiled.

Usage (from the repository root)::

    python benchmarks/bench_curve_table.py             # paper helix, 60 m, ds = 0.05
    python benchmarks/bench_curve_table.py --ds 0.02 --repeat 5

Prints the twin's size and the time it took to trace, then per call (best of ``--repeat``
loops of 100 000 calls inside one compiled loop, so the Python call overhead is not counted):
``table_eval`` at random arc lengths, ``table_locate`` windowed (half-width four knot spacings)
and over the whole curve, and ``table_track`` per sample of a trajectory near the helix.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
from numba import njit

from vfoadr.core import curve_table as ct
from vfoadr.paths import helix, trace_twin


@njit(cache=False)
def _evals(T, n, s):  # type: ignore[no-untyped-def]
    acc = 0.0
    for k in range(s.shape[0]):
        x, _, _, _, _, _ = ct.table_eval(T, 0, n, 0.0, s[k])
        acc += x
    return acc


@njit(cache=False)
def _locates(T, n, P, s, window):  # type: ignore[no-untyped-def]
    acc = 0.0
    for k in range(s.shape[0]):
        v, d = ct.table_locate(T, 0, n, 0.0, P[k, 0], P[k, 1], P[k, 2], s[k], window)
        acc += v + d
    return acc


def best(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--length", type=float, default=60.0)
    parser.add_argument("--ds", type=float, default=0.05)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    print(f"machine: {platform.machine()} python {platform.python_version()}")
    path = helix()
    path.evaluate([0.0, 1.0, 0.0])
    t0 = time.perf_counter()
    twin = trace_twin(path, [0.0, 1.0, 0.0], length=args.length, ds=args.ds)
    trace_s = time.perf_counter() - t0
    T, n = twin.flat, twin.n_knots
    print(f"twin: {n} knots, length {twin.length:g} m, traced in {trace_s * 1e3:.1f} ms")
    rng = np.random.default_rng(0)
    calls = 100_000
    s = rng.uniform(0.0, twin.length, calls)
    P = twin.point(s) + rng.normal(scale=0.2, size=(calls, 3))
    window = 4.0 * twin.max_spacing
    few = slice(0, 2_000)  # the whole-curve search is O(n) per call
    rows = [
        ("table_eval", best(lambda: _evals(T, n, s), args.repeat) / calls),
        ("table_locate windowed", best(lambda: _locates(T, n, P, s, window), args.repeat) / calls),
        (
            "table_locate whole curve",
            best(lambda: _locates(T, n, P[few], s[few], -1.0), args.repeat) / 2_000,
        ),
    ]
    lam = np.linspace(0.0, 0.9 * twin.length / np.sqrt(17.0), calls)
    traj = np.ascontiguousarray(np.c_[1.1 * np.sin(4 * lam), 1.1 * np.cos(4 * lam), lam])
    s_out, d_out = np.empty(calls), np.empty(calls)
    rows.append(
        (
            "table_track per sample",
            best(lambda: ct.table_track(T, 0, n, 0.0, traj, window, s_out, d_out), args.repeat)
            / calls,
        )
    )
    for name, sec in rows:
        print(f"{name:28s} {sec * 1e9:10.0f} ns/call")


if __name__ == "__main__":
    main()
