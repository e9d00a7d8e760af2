"""Noise remedies of VFO-ADR side by side on the paper scenario with motion-capture-like frames.

Usage (from the repository root)::

    python benchmarks/noise_remedies.py            # the table below, 20 seeds, median and worst
    python benchmarks/noise_remedies.py --seeds 50 # more seeds
    python benchmarks/noise_remedies.py --only none,a,mr
    python benchmarks/noise_remedies.py --noise 0 --seeds 1   # the frames without noise

The measurement: the built-in ``mocap`` sensor suite (SPEC §15): frames of the true η every 8
steps (125 Hz), held between frames, 6 ms late, with 0.15 mm / 0.5 mrad white noise per frame.
Each remedy is a set of controller options on top of ``paper-helix`` (Table-1 gains):

* ``none``: raw frames into the ESO;
* ``a``: the Kalman filter on η (``eta_filter = 1``, ``kf_r`` = the frames' noise, ``kf_q`` below);
* ``b``: the low-pass T_eps = 0.2 s on the ε̂ fed to δ_p, δ_o;
* ``c``: lower ADR gains and observer bandwidths per axis (K 3/8, ω_o 60/15: position / attitude);
* ``mr``: the multi-rate ESO (``multirate = 1``; ``mr2``: ``multirate = 2``);
* and combinations.

Prints, per remedy, the median and the worst seed of the (90, 100] means of ‖e_p‖ (on the true
position), ‖Γτ‖ and the speed along the path v_path (the slowest seed; a small error at a crawl is
no result), with the number of runs that stopped and of those that ran to the end but lost their
path or crawled (SPEC §6.2; their window means are in the statistics). The figures change with
the machine only through numerics (the runs are deterministic from the seed); the wall time is
printed too.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from vfoadr.engine import Case, Components, run_batch
from vfoadr.scenarios import load_scenario
from vfoadr.sensors import suite

LOW = {"K": (3.0,) * 3 + (8.0,) * 3, "omega_o": (60.0,) * 3 + (15.0,) * 3}
KF = {"eta_filter": 1.0, "kf_r": (1.5e-4,) * 3 + (5e-4,) * 3}
REMEDIES: dict[str, dict[str, object]] = {
    "none": {},
    "a": {**KF},
    "b": {"T_eps": 0.2},
    "c": {**LOW},
    "mr": {"multirate": 1.0},
    "a+b": {**KF, "T_eps": 0.2},
    "c+a": {**LOW, **KF},
    "c+b (K 3/5)": {**LOW, "K": (3.0,) * 3 + (5.0,) * 3, "T_eps": 0.2},
    "c+mr": {**LOW, "multirate": 1.0},
    "mr+b": {"multirate": 1.0, "T_eps": 0.2},
    "c+b+mr (K 3/5)": {**LOW, "K": (3.0,) * 3 + (5.0,) * 3, "T_eps": 0.2, "multirate": 1.0},
    "c+a+b (K 3/5)": {**LOW, **KF, "K": (3.0,) * 3 + (5.0,) * 3, "T_eps": 0.2},
    "mr+b (T 0.05)": {"multirate": 1.0, "T_eps": 0.05},
    "mr2+b (T 0.05)": {"multirate": 2.0, "T_eps": 0.05},
    "c+mr2+b (K 3/5)": {**LOW, "K": (3.0,) * 3 + (5.0,) * 3, "T_eps": 0.2, "multirate": 2.0},
}


def window_means(t: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> tuple[float, float]:
    """(90, 100] means of ‖e_p‖ on the true position (the paper's helix) and of ‖Γτ‖."""
    s1 = -eta[:, 0] + np.sin(4.0 * eta[:, 2])
    s2 = -eta[:, 1] + np.cos(4.0 * eta[:, 2])
    w = (t > 90.0) & (t <= 100.0)
    return float(np.mean(np.hypot(s1, s2)[w])), float(np.mean(np.linalg.norm(tau, axis=1)[w]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--only", default="", help="comma-separated remedy names")
    ap.add_argument("--kf-q", type=float, default=10.0, help="kf_q of every axis for 'a'")
    ap.add_argument("--noise", type=float, default=1.0, help="scale of the frames' noise (0: none)")
    args = ap.parse_args()
    names = [n for n in REMEDIES if not args.only or n in args.only.split(",")]
    b = load_scenario("paper-helix").build()
    comp = Components(sensor="vfoadr.core.sensor_suite")
    cases, keys = [], []
    for name in names:
        ch = dict(REMEDIES[name])
        if "eta_filter" in ch:
            ch["kf_q"] = (args.kf_q,) * 6
        p = b.params.with_(**ch)
        for seed in range(1, args.seeds + 1):
            m = suite("mocap", p.h, seed=seed, scale=args.noise)
            cases.append(Case(b.vehicle, b.path, p, b.eta0, b.nu0, 100.0, None, None, m, comp))
            keys.append(name)
    t0 = time.perf_counter()
    res = run_batch(cases, log=True, decimation=10)
    wall = time.perf_counter() - t0
    print(f"paper-helix, airship, the 'mocap' suite, {args.noise:g} x (0.15 mm / 0.5 mrad) noise")
    print(
        f"median / worst of {args.seeds} seeds, (90, 100] means on the true state; "
        f"kf_q = {args.kf_q:g}"
    )
    print(
        f"{'remedy':<16} {'|e_p|':>17} {'|Gamma tau|':>17} {'v_path':>15} {'stopped':>8} "
        f"{'lost':>5}"
    )
    assert res.results is not None
    for name in names:
        ep, tq, vp, stopped, lost = [], [], [], 0, 0
        for k, st, r, m in zip(keys, res.status, res.results, res.metrics, strict=True):
            if k != name:
                continue
            if st in ("lost-path", "crawl"):
                lost += 1
            elif st != "completed":
                stopped += 1
                continue
            e, q = window_means(r.t, r["eta"], r["tau"])
            ep.append(e)
            tq.append(q)
            vp.append(m["window_means"]["(90, 100]"]["v_path"])
        if ep:
            cells = (
                f"{np.median(ep):8.4f}/{np.max(ep):8.4f} {np.median(tq):8.3f}/{np.max(tq):8.3f} "
                f"{np.median(vp):7.4f}/{np.min(vp):7.4f}"
            )
        else:
            cells = f"{'-':>17} {'-':>17} {'-':>15}"
        print(f"{name:<16} {cells} {stopped:>8} {lost:>5}")
    print(f"{len(cases)} runs in {wall:.1f} s (compile included)")


if __name__ == "__main__":
    main()
