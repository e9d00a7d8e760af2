"""What the navigation filter adds to a control step: nav_eskf.step in a compiled loop.

Usage (from the repository root)::

    python benchmarks/bench_navigation.py            # 10⁶ steps per timing, best of 5
    python benchmarks/bench_navigation.py --steps 200000 --repeat 3
    python benchmarks/bench_navigation.py --offsets  # with the consider states (SPEC §18.9)

A compiled loop of h = 1 ms steps sets each raw channel's FRESH flag at its own rate (and
its AGE), resets the head's flags as the core loop does, and calls the navigation's ``step``;
the same loop with :mod:`vfoadr.core.nav_none` is the empty step. Printed: ns per step of
each (the thread's CPU time, which a shared machine's load inflates less than the wall time),
their difference, the filter's cost per control step, and their ratio (best of ``--repeat``), for
three sensor sets at the built-in suites' rates: ``auv-nav`` with a 100 Hz IMU, the same
without an IMU (kinematic mode: DVL and gyros drive the filter), ``mocap`` (120 Hz frames,
6 ms late) with a 1 kHz IMU. The samples are those of a vehicle at rest (the cost of a step
does not depend on the values). ``--offsets`` gives the filter ``auv-nav``'s offset of the
position fixes as a consider state (21 rows of covariance instead of 15).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from vfoadr.core import nav_eskf, nav_none
from vfoadr.core.measured import AGE, FRESH, N_MEASURED, ON, RAW_CHANNELS, Y, raw_block
from vfoadr.core.nav_eskf_params import NavFilter

H = 1e-3
#: channel → (every, delay) in steps of 1 ms, per sensor set
SETS = {
    "auv-nav + IMU 100 Hz": {
        "position": (1000, 200),
        "attitude": (10, 0),
        "depth": (100, 0),
        "dvl": (200, 0),
        "imu": (10, 0),
    },
    "auv-nav, kinematic": {
        "position": (1000, 200),
        "attitude": (10, 0),
        "depth": (100, 0),
        "dvl": (200, 0),
        "gyro": (10, 0),
    },
    "mocap + IMU 1 kHz": {"position": (8, 6), "attitude": (8, 6), "imu": (1, 0)},
}


def _loop(step):  # type: ignore[no-untyped-def]
    @njit
    def loop(P, eta, every, delay, n, ns):  # type: ignore[no-untyped-def]
        acc = 0.0
        nb = len(every)
        for k in range(n):
            for c in range(nb):
                b = 16 + 9 * c
                if eta[b + 0] != 0.0:
                    e = every[c]
                    fresh = k % e == 0
                    eta[b + 1] = 1.0 if fresh else 0.0
                    eta[b + 2] = (delay[c] + k % e) * 1e-3
            eta[12] = 1.0
            eta[13] = 0.0
            eta[14] = 1.0
            step(P, k, k * 1e-3, eta, ns)
            acc += eta[0]
        return acc

    return loop


def _measured(chans: dict[str, tuple[int, int]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    eta = np.zeros(N_MEASURED)
    every = np.ones(len(RAW_CHANNELS), dtype=np.int64)
    delay = np.zeros(len(RAW_CHANNELS), dtype=np.int64)
    for c, name in enumerate(RAW_CHANNELS):
        if name not in chans:
            continue
        b = raw_block(name)
        eta[b + ON] = 1.0
        every[c], delay[c] = chans[name]
    eta[raw_block("imu") + Y + 5] = -9.81  # at rest, level
    eta[raw_block("position") + Y : raw_block("position") + Y + 3] = (1.0, 2.0, 3.0)
    eta[raw_block("depth") + Y] = 3.0
    eta[raw_block("attitude") + Y + 2] = 0.5
    assert raw_block("position") == 16 and FRESH == 1 and AGE == 2
    return eta, every, delay


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--offsets", action="store_true", help="carry the fixes' offset (consider)")
    args = ap.parse_args()
    off = {"position_offset_std": (0.05, 0.05, 0.0)} if args.offsets else {}
    loops = {"empty": _loop(nav_none.step), "eskf": _loop(nav_eskf.step)}
    P = {
        "empty": nav_none.pack(None),
        "eskf": nav_eskf.pack(
            NavFilter(h=H, cov_every=10, imu_period=0.01, dvl_period=0.2, **off)  # type: ignore[arg-type]
        ),
    }
    print(
        f"{'sensor set':24s} {'empty ns/step':>14s} {'filter ns/step':>15s} {'added':>8s}"
        f" {'ratio':>6s}"
    )
    for name, chans in SETS.items():
        best = {}
        for kind in ("empty", "eskf"):
            eta0, every, delay = _measured(chans)
            ns = np.zeros(max(nav_eskf.STATE.size, nav_none.STATE.size))
            if kind == "eskf":
                nav_eskf.init(P[kind], eta0, ns)
            loops[kind](P[kind], eta0.copy(), every, delay, 10, ns)  # compile
            times = []
            for _ in range(args.repeat):
                eta = eta0.copy()
                t0 = time.thread_time()
                loops[kind](P[kind], eta, every, delay, args.steps, ns)
                times.append(time.thread_time() - t0)
            best[kind] = min(times) / args.steps * 1e9
        added = best["eskf"] - best["empty"]
        ratio = best["eskf"] / best["empty"]
        print(f"{name:24s} {best['empty']:14.1f} {best['eskf']:15.1f} {added:8.1f} {ratio:6.1f}")


if __name__ == "__main__":
    main()
