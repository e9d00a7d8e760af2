"""A robust search of the airship's settings under real sensing, checked on draws it never saw.

Usage (from the repository root)::

    python benchmarks/robust_mocap_de.py                    # 14 generations of 24, 16 draws
    python benchmarks/robust_mocap_de.py --generations 2 --draws 4 --validate 20   # a small one

Differential evolution (scipy, vectorized: one compiled batch a generation) over the 16 settings
that found ``paper-helix-mocap``'s recommended ones (SPEC §18.8): ω_o, K of the position; ω_o, K,
B̂ of roll and of pitch/yaw; k_φ, k_p, k_θ, k_ψ, δ_p, δ_o, T_eps and the scaling's T_f. Each
candidate runs ``--draws`` draws of ``paper-robustness-mocap-nav`` re-seeded (its master seed +
``TUNE_SEED_OFFSET``, as ``vfoadr tune --validate`` does, so none is a validation draw) and the
nominal airship with ideal sensing, and is scored, with e, u the (90, 100] means of ‖e_p‖ and
‖Γτ‖ of the true state and v their v_path::

    J = ¼ (med e / 0.02 + p95 e / 0.06 + med u / 0.6) + 3 Σ max(0, ratio − 1)   (the targets)
        + ¼ (e₀ / 0.0125 + u₀ / 0.136) + 10 Σ max(0, ratio − 1)              (ideal, 1.5 × Table 2)
        + 10 per stopped run + 10 Σ max(0, 0.09 / v − 1)                      (the speed floor)

starting from the scenario's own settings (member 0) and a Latin hypercube around them. The best
is then run on the study's first ``--validate`` shipped draws and with ideal sensing, and the
script prints its settings as ``--set`` options, the tuning and unseen median/p95 of ‖e_p‖, the
median ‖Γτ‖ and v_path, the unseen/tuning p95 ratio and the wall times.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

LOW = np.array([40, 3, 3, 1, 0.3, 0.3, 0.1, 0.1, 0.2, 0.5, 0.5, 0.3, 0, 0.1, 0, 1.0])
HIGH = np.array([200, 40, 40, 10, 5, 5, 1, 1, 2, 1.2, 6, 4, 1, 2, 1, 10])
LOG = np.array([1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 1, 1, 0, 1, 0, 1], bool)
#: paper-helix-mocap's recommended settings in the order of LOW/HIGH (SPEC §18.8)
START = [88.5, 8.73, 4.62, 2.14, 1.21, 1.03, 0.337, 0.220, 0.482, 0.974, 1.30, 0.991, 0.204]
START += [1.04, 0.681, 5.39]


def values(u: np.ndarray) -> np.ndarray:
    """Settings from the unit cube (log scale where LOG)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        lg = np.exp(np.log(LOW) + u * (np.log(HIGH) - np.log(LOW)))
    return np.where(LOG, lg, LOW + u * (HIGH - LOW))


def unit(v: list[float]) -> np.ndarray:
    """The unit-cube point of settings ``v``."""
    x = np.asarray(v, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        lg = (np.log(x) - np.log(LOW)) / (np.log(HIGH) - np.log(LOW))
    return np.clip(np.where(LOG, lg, (x - LOW) / (HIGH - LOW)), 0, 1)


def sets(v: np.ndarray) -> list[str]:
    """The settings as ``--set`` overrides."""
    wp, wr, wa, kpos, kr, ka, br, ba, kp, dp, kt, kps, do, tf, te, kphi = (float(x) for x in v)
    te = te if te >= 0.002 else 0.0  # the explicit-Euler filter refuses 0 < T < h
    return [
        f"controller.omega_o=[{wp:.4g}, {wp:.4g}, {wp:.4g}, {wr:.4g}, {wa:.4g}, {wa:.4g}]",
        f"controller.K=[{kpos:.4g}, {kpos:.4g}, {kpos:.4g}, {kr:.4g}, {ka:.4g}, {ka:.4g}]",
        f"controller.B_hat=[2.5, 0.75, 0.75, {br:.4g}, {ba:.4g}, {ba:.4g}]",
        f"controller.k_p={kp:.4g}",
        f"controller.schedule.delta_p={dp:.4g}",
        f"controller.k_theta={kt:.4g}",
        f"controller.k_psi={kps:.4g}",
        f"controller.schedule.delta_o={do:.4g}",
        f"controller.scaling.T_f={tf:.4g}",
        f"controller.T_eps={te:.4g}",
        f"controller.k_phi={kphi:.4g}",
    ]


def cases(v: np.ndarray, study: Any, draws: int, tune_seed: int | None) -> list[Any]:
    """The study's draws (re-seeded, or as shipped) and the ideal nominal run, built."""
    from vfoadr.scenarios import load_scenario, parse_overrides
    from vfoadr.tune.tuner import prepare_runs

    sc = load_scenario("paper-helix-mocap", parse_overrides(sets(v)))
    _, runs = prepare_runs(sc, study, draws, tune_seed=tune_seed)
    ideal = load_scenario("paper-helix", parse_overrides(sets(v))).build()
    return [r.case() for r in runs] + [ideal.case()]


def figures(metrics: list[dict[str, Any]], status: list[str]) -> tuple[float, dict[str, float]]:
    """J and its parts for one candidate's draws and ideal run (the last)."""
    es, us, vs = [], [], []
    pen = 0.0
    for k, (m, st) in enumerate(zip(metrics, status, strict=True)):
        w = list(m["window_means"].values())[-1]
        e, u, v = w["e_p"], w["tau"], w["v_path"]
        if st != "completed" or not (np.isfinite(e) and np.isfinite(u)):
            pen += 10.0
            continue
        pen += 10.0 * max(0.0, 0.09 / max(v, 1e-6) - 1.0)
        if k < len(metrics) - 1:
            es.append(e)
            us.append(u)
            vs.append(v)
        else:
            r = (e / 0.0125, u / 0.136)
            pen += 0.25 * sum(r) + 10.0 * sum(max(0.0, x - 1.0) for x in r)
            ideal = (e, u)
    if not es:
        return pen + 100.0, {}
    parts = {
        "e_median": float(np.median(es)),
        "e_p95": float(np.percentile(es, 95)),
        "tau_median": float(np.median(us)),
        "v_median": float(np.median(vs)),
        "stopped": float(len(metrics) - 1 - len(es)),
    }
    if status[-1] == "completed":
        parts["ideal_e"], parts["ideal_tau"] = ideal
    r = (parts["e_median"] / 0.02, parts["e_p95"] / 0.06, parts["tau_median"] / 0.6)
    return pen + 0.25 * sum(r) + 3.0 * sum(max(0.0, x - 1.0) for x in r), parts


def main() -> None:
    """Search, validate, print."""
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    from vfoadr.engine import run_batch
    from vfoadr.studies import load_study
    from vfoadr.tune.tuner import TUNE_SEED_OFFSET

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--generations", type=int, default=14)
    ap.add_argument("--popsize", type=int, default=24, help="candidates per generation")
    ap.add_argument("--draws", type=int, default=16, help="re-seeded tuning draws")
    ap.add_argument("--validate", type=int, default=200, help="shipped (unseen) draws")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    study = load_study("paper-robustness-mocap-nav")
    tune_seed = study.study.seed + TUNE_SEED_OFFSET
    best: list[Any] = [np.inf, None, {}]

    def generation(U: np.ndarray) -> np.ndarray:
        pts = np.atleast_2d(U.T)
        built = [cases(values(u), study, args.draws, tune_seed) for u in pts]
        br = run_batch([c for b in built for c in b], log=False)
        out, k = [], 0
        for u, b in zip(pts, built, strict=True):
            j, parts = figures(br.metrics[k : k + len(b)], br.status[k : k + len(b)])
            k += len(b)
            out.append(j)
            if j < best[0]:
                best[:] = [j, values(u), parts]
        print(f"  generation: best J {best[0]:.4g} {best[2]}", flush=True)
        return np.array(out)

    init = qmc.LatinHypercube(d=len(LOW), seed=args.seed).random(args.popsize)
    u0 = unit(START)
    init = np.clip(u0 + 0.5 * (init - 0.5), 0, 1)
    init[0] = u0
    t0 = time.perf_counter()
    differential_evolution(
        generation,
        [(0.0, 1.0)] * len(LOW),
        init=init,
        maxiter=args.generations,
        tol=0,
        polish=False,
        vectorized=True,
        updating="deferred",
        seed=args.seed,
        mutation=(0.4, 0.9),
        recombination=0.7,
    )
    t_search = time.perf_counter() - t0
    t0 = time.perf_counter()
    shipped = cases(best[1], study, args.validate, None)
    br = run_batch(shipped, log=False)
    _, unseen = figures(br.metrics, br.status)
    t_val = time.perf_counter() - t0
    print(f"search {t_search:.0f} s, validation {t_val:.0f} s")
    print("best: " + " ".join(f"--set '{s}'" for s in sets(best[1])))
    print(f"tuning draws ({args.draws}): {best[2]}")
    print(f"unseen draws ({args.validate}): {unseen}")
    if unseen and best[2]:
        print(f"unseen / tuning p95 of ‖e_p‖: {unseen['e_p95'] / best[2]['e_p95']:.3g}")


if __name__ == "__main__":
    main()
