"""Consistency of the navigation filter in the closed loop, over sensor seeds (issue 28, item 3).

Usage (from the repository root)::

    python benchmarks/nav_consistency.py              # 20 seeds, both scenarios
    python benchmarks/nav_consistency.py --seeds 10 --scenario remus-helix-nav
    python benchmarks/nav_consistency.py --set controller.k_p=0.7 ...   # REMUS overrides

For each scenario (``remus-helix-nav``: ``auv-nav`` as shipped, its constant offsets included,
window (200, 300]; ``paper-helix-mocap``: ``mocap-imu``, window (90, 100]) it runs the N sensor
seeds 1 … N in one batch and prints, over the scoring window:

- the mean position NEES (3 dof) over the runs and the window, with the two-sided 95 % χ² bounds
  of the average of N runs, ``chi2.ppf([0.025, 0.975], 3 N) / N`` (Bar-Shalom, Li & Kirubarajan
  2001, §5.4), and the fraction of the window a single run's NEES is inside its own bounds
  ``chi2.ppf([0.025, 0.975], 3)``;
- the NEES of (δp, δv, δθ), 9 dof, and of the whole error state (δp, δv, δθ, δb_a, δb_g), 15
  dof, likewise: the biases' truth is the suite's constant bias plus its random walk, replayed
  here from the sensor's own draws (``normal_pair_at`` of the walk streams, at the IMU's sample
  steps), the filter's estimate and covariance are its logged ``nav_bias`` and ``nav_cov_bias``;
- each aiding channel's NIS over its updates in the window, averaged over the runs, with the
  bounds of its dof;
- the true distance to the path, ‖e_p‖ window mean: the median and the worst over the seeds (so a
  change of the filter is seen not to worsen the control).

The error state is rebuilt from the logged truth and estimate with scipy's rotations, as
``tests/navigation/test_closed_loop_consistency.py`` does, independently of the filter.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.spatial.transform import Rotation
from scipy.stats import chi2

from vfoadr.core import sensor_suite as ss
from vfoadr.core.nav_eskf import CHANNEL_NIS, SIGNALS
from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario, parse_overrides

#: Scenario → (scoring window, log decimation in steps).
SCENARIOS = {
    "remus-helix-nav": ((200.0, 300.0), 25),
    "paper-helix-mocap": ((90.0, 100.0), 10),
}


def _rot(euler: np.ndarray) -> Rotation:
    # ZYX Euler angles (φ, θ, ψ) → body-to-NED rotations
    return Rotation.from_euler("ZYX", np.stack([euler[:, 2], euler[:, 1], euler[:, 0]], axis=1))


def errors(res) -> np.ndarray:  # type: ignore[no-untyped-def]
    """(δp, δv, δθ) = truth − estimate (δθ in body axes: R_true = R̂ exp([δθ]×))."""
    eta, nu = np.asarray(res["eta"]), np.asarray(res["nu"])
    eta_h = np.asarray(res["eta_view"])
    nu_h = nu + np.asarray(res["nav_error"])[:, 6:]
    rt, rh = _rot(eta[:, 3:6]), _rot(eta_h[:, 3:6])
    dp = eta[:, :3] - eta_h[:, :3]
    dv = rt.apply(nu[:, :3]) - rh.apply(nu_h[:, :3])
    dth = (rh.inv() * rt).as_rotvec()
    return np.hstack([dp, dv, dth])


def true_bias(case, t: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The IMU's true (b_a, b_g) at the logged times: the constant bias + the sensor's walk.

    The walk advances at the IMU's due steps k > 0 (k a multiple of ``every``) by
    q √(every h) z with z the pair ``normal_pair_at(seed, k, IMU_STREAM + 6 + axis)`` (gyro,
    accelerometer), SPEC §18.1.
    """
    P = ss.pack(case.measurement)
    R = ss.R
    h, seed = float(P[R.H]), int(P[R.SEED])
    pb = R.IMU
    every = int(P[pb + ss.I_EVERY])
    bias = P[pb + ss.I_BIAS : pb + ss.I_BIAS + 6]  # gyro (3), accel (3)
    q = P[pb + ss.I_DRIFT : pb + ss.I_DRIFT + 6]
    ks = np.rint(t / h).astype(int)
    sq = np.sqrt(h * every)
    walk = np.zeros(6)
    out = np.zeros((ks.size, 6))
    k = 0
    for row, k_log in enumerate(ks):
        while k < k_log:
            k += 1
            if k % every == 0:
                for a in range(3):
                    if q[a] > 0.0 or q[3 + a] > 0.0:
                        zg, za = ss.normal_pair_at(seed, k, ss.IMU_STREAM + 6 + a)
                        walk[a] += q[a] * sq * zg
                        walk[3 + a] += q[3 + a] * sq * za
        b = bias + walk
        out[row] = np.concatenate([b[3:], b[:3]])  # the filter's order: b_a, b_g
    return out


def covariance(res) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The logged 15 × 15 covariance of (δp, δv, δθ, δb_a, δb_g) at each sample."""
    ax = [c.split("_")[1] for c in SIGNALS[0][1][:9]]  # the first row: px_px … px_thz
    ax += list(SIGNALS[[s[0] for s in SIGNALS].index("nav_bias")][1])
    out = np.zeros((len(res.t), 15, 15))
    for name in ("nav_cov", "nav_cov_bias"):
        comps = res.specs[name].components
        c = np.asarray(res[name])
        for n, comp in enumerate(comps):
            i, j = (ax.index(x) for x in comp.split("_"))
            out[:, i, j] = out[:, j, i] = c[:, n]
    return out


def nees(e: np.ndarray, P: np.ndarray) -> np.ndarray:
    """eᵀ P⁻¹ e at each sample."""
    return np.einsum("ki,ki->k", e, np.linalg.solve(P, e[:, :, None])[:, :, 0])


def bounds(dof: float, n: int) -> tuple[float, float]:
    """Two-sided 95 % bounds of the average of n χ²(dof) variables."""
    lo, hi = chi2.ppf([0.025, 0.975], n * dof) / n
    return float(lo), float(hi)


def measure(name: str, seeds: int, sets: list[str]) -> dict[str, object]:
    """Run the seeds of one scenario and collect the window's figures."""
    (lo_t, hi_t), dec = SCENARIOS[name]
    cases = [
        load_scenario(name, parse_overrides([*sets, f"sensors.seed={s}"])).build().case()
        for s in range(1, seeds + 1)
    ]
    t0 = time.perf_counter()
    br = run_batch(cases, log=True, decimation=dec)
    wall = time.perf_counter() - t0
    pos, full, full15, inside, dist, err, vel, att = [], [], [], [], [], [], [], []
    bias_a, bias_g = [], []
    nis: dict[str, list[np.ndarray]] = {c: [] for c in CHANNEL_NIS}
    dofs = np.zeros(len(CHANNEL_NIS))
    single = bounds(3, 1)
    key = f"({lo_t:g}, {hi_t:g}]"
    for i, r in enumerate(br.results):
        t = np.asarray(r.t)
        sel = (t > lo_t) & (t <= hi_t)
        t_sel = t[sel]
        db = true_bias(cases[i], t_sel) - np.asarray(r["nav_bias"])[sel]
        e, P = np.hstack([errors(r)[sel], db]), covariance(r)[sel]
        n_p = nees(e[:, :3], P[:, :3, :3])
        pos.append(n_p)
        err.append(float(np.mean(np.linalg.norm(e[:, :3], axis=1))))
        full.append(nees(e[:, :9], P[:, :9, :9]))
        full15.append(nees(e, P))
        bias_a.append(nees(e[:, 9:12], P[:, 9:12, 9:12]))
        bias_g.append(nees(e[:, 12:15], P[:, 12:15, 12:15]))
        vel.append(nees(e[:, 3:6], P[:, 3:6, 3:6]))
        att.append(nees(e[:, 6:9], P[:, 6:9, 6:9]))
        inside.append(float(np.mean((n_p >= single[0]) & (n_p <= single[1]))))
        # the loop's own window mean of ‖e_p‖ at the true position (every step, not decimated)
        dist.append(float(br.metrics[i]["window_means"][key]["e_p"]))
        cnt = np.asarray(r["nav_nis_count"])
        new = np.zeros_like(cnt, dtype=bool)
        new[1:] = np.diff(cnt, axis=0) > 0
        dofs = np.maximum(dofs, np.asarray(r["nav_nis_dof"])[-1])
        for c, ch in enumerate(CHANNEL_NIS):
            m = sel & new[:, c]
            nis[ch].append(np.asarray(r["nav_nis"])[m, c])
    return {
        "status": br.status,
        "wall": wall,
        "pos": np.array([p.mean() for p in pos]),
        "pos_t": np.mean(np.array(pos), axis=0),
        "full": np.array([f.mean() for f in full]),
        "full15": np.array([f.mean() for f in full15]),
        "bias_a": np.array([b.mean() for b in bias_a]),
        "bias_g": np.array([b.mean() for b in bias_g]),
        "vel": np.array([v.mean() for v in vel]),
        "att": np.array([a.mean() for a in att]),
        "inside": np.array(inside),
        "dist": np.array(dist),
        "err": np.array(err),
        "nis": {ch: (np.concatenate(v) if v else np.zeros(0)) for ch, v in nis.items()},
        "dof": dofs,
    }


def report(name: str, n: int, m: dict) -> None:  # type: ignore[type-arg]
    """Print one scenario's figures."""
    (lo_t, hi_t), _ = SCENARIOS[name]
    ok = sum(s == "completed" for s in m["status"])
    print(f"{name}: {n} seeds ({ok} completed), window ({lo_t:g}, {hi_t:g}], {m['wall']:.0f} s")
    lo, hi = bounds(3, n)
    avg_t = m["pos_t"]
    frac_t = float(np.mean((avg_t >= lo) & (avg_t <= hi)))
    print(
        f"  position NEES (3 dof): mean {m['pos'].mean():.2f}, bounds {lo:.2f}–{hi:.2f}; "
        f"average over runs inside at {frac_t:.0%} of the window"
    )
    print(
        f"    per seed: {np.array2string(m['pos'], precision=2, max_line_width=200)}; "
        f"a single run inside {bounds(3, 1)[0]:.2f}–{bounds(3, 1)[1]:.2f} "
        f"{m['inside'].mean():.0%} of the window"
    )
    lo9, hi9 = bounds(9, n)
    lo15, hi15 = bounds(15, n)
    print(
        f"  full-state NEES (δp, δv, δθ, δb_a, δb_g; 15 dof): mean {m['full15'].mean():.2f}, "
        f"bounds {lo15:.2f}–{hi15:.2f}"
    )
    print(f"    (δp, δv, δθ; 9 dof): mean {m['full'].mean():.2f}, bounds {lo9:.2f}–{hi9:.2f}")
    print(
        f"    of which velocity (3 dof) {m['vel'].mean():.2f}, attitude (3 dof) "
        f"{m['att'].mean():.2f}, accelerometer bias (3 dof) {m['bias_a'].mean():.2f}, "
        f"gyro bias (3 dof) {m['bias_g'].mean():.2f}, bounds {lo:.2f}–{hi:.2f}"
    )
    for c, ch in enumerate(CHANNEL_NIS):
        d = m["dof"][c]
        v = m["nis"][ch]
        if d == 0 or v.size == 0:
            continue
        # the updates in the window, pooled over the runs: the bound of their number
        lo_c, hi_c = bounds(d, v.size)
        print(
            f"  NIS {ch} ({d:g} dof, {v.size} updates): mean {v.mean():.2f}, "
            f"bounds {lo_c:.2f}–{hi_c:.2f} (of {v.size}), {bounds(d, n)[0]:.2f}–"
            f"{bounds(d, n)[1]:.2f} (of {n})"
        )
    dist = m["dist"]
    print(f"  true ‖e_p‖ window mean: median {np.median(dist):.4f}, worst {dist.max():.4f} m")
    err = m["err"]
    print(f"  navigation ‖δp‖ window mean: median {np.median(err):.4f}, worst {err.max():.4f} m")


def main() -> None:
    """Parse the arguments, run the scenarios, print their figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--scenario", choices=list(SCENARIOS), action="append")
    ap.add_argument("--set", action="append", default=[], help="override (remus-helix-nav only)")
    a = ap.parse_args()
    for name in a.scenario or list(SCENARIOS):
        sets = a.set if name == "remus-helix-nav" else []
        report(name, a.seeds, measure(name, a.seeds, sets))


if __name__ == "__main__":
    main()
