"""Actuator-aware ADR on the actuated REMUS 100: ``eso_delivered`` and ``command_limit``.

Usage (from the repository root)::

    python benchmarks/eso_delivered.py                   # the tables of docs/guide/remus.md
    python benchmarks/eso_delivered.py --scenarios helix     # remus-helix only

Runs VFO-ADR on REMUS 100 with propeller, rudder and stern planes (SPEC §14) several ways
(:data:`ROWS`), each row a change of the scenarios' earlier controller block (the preset
``remus100-legacy``; the scenarios' own is now ``remus100-aware``, the last row): today's ESO
(known input: the commanded Γτ), the option ``eso_delivered`` on the fins' moments (known input:
the plant's ``tau_act`` in M and N, SPEC §14.7) alone, with the command limit ``command_limit``
(Γτ clipped to the box the allocation can deliver at the measured speed, SPEC §14.8), at the
higher attitude ω_o they make possible, the limit alone, and the recommended settings
(:data:`RECOMMENDED`, found by sweeps over k_p, t_switch, ω_o, K, k_θ, k_ψ).
Prints, from the true state, on ``remus-helix`` and ``remus-waypoints``: the convergence time
(true distance to the path below 0.5 m for good), the fraction of the first 60 s with a fin
(rudder or stern planes) saturated, the mean true distance and mean ‖Γτ‖ over the scenario's
last metrics window ((200, 300] s on the helix); on ``remus-compare`` (the helix, logged as
``vfoadr compare`` logs it, every 0.5 s) VFO-ADR's row of each setting beside ALOS and the GVF
with their comparison tuning. Deterministic (no noise); the wall time is the machine's.

Measured (this benchmark, a shared 2-core machine; the waypoint route's mean distance is below
a millimetre in every row that does not diverge)::

    settings                        remus-helix                     remus-     remus-compare
                                    t conv  fins sat  mean d  |Gt|  waypoints  t conv (s)
                                    (s)     0-60 s    (m)           fins sat
    today's ESO (omega_o 2)         142.4   49.3 %    0.101   13.70 16.0 %     142.5
    option (MN), omega_o 2          155.7   17.1 %    0.101   13.70  4.7 %     156.0
    option + limit, omega_o 2       155.7   17.1 %    0.101   13.70  4.7 %     156.0
    option + limit, omega_o 2/8     140.5    6.2 %    0.099   13.66  2.3 %     140.5
    option + limit, omega_o 2/16    139.3    5.2 %    0.099   13.66  2.1 %     139.5
    today's ESO, omega_o 2/8        124.5   95.1 %    0.100   13.68 diverges   125.0
    limit alone, omega_o 2/8        140.4    6.4 %    0.099   13.66  2.7 %     140.5
    today's ESO, recommended gains  diverges (98.5 % saturated)     diverges   diverges
    limit alone, recommended gains   31.6   14.1 %    0.033   13.83  4.7 %      32.0
    recommended                      31.7   13.8 %    0.033   13.83  4.4 %      32.0
    ALOS / GVF (remus-compare tuning)                                          57.5 / 79.5

(the full tables are what ``main`` prints; the recommended rows include the drift feed filtered
over one USBL period, T_eps = 1 s, with which the rudder is off its limit over (200, 300] s on the
helix: 4.5 % of it without). What limits the
convergence is the guidance, not the observer: with k_p = 0.2 the VFO field closes a 3 m offset
at about 0.06 m/s, and before δ_p ramps in at t_switch = 20 s the turn's sideslip carries the
vehicle out to 6.8 m. A larger k_p and an earlier t_switch converge faster but turn harder, and
the fins saturate more: today's ESO with the recommended gains diverges (at attitude ω_o = 2 and
16 rad/s alike), the option or the limit keeps them stable under that saturation (k_p = 0.5 with
t_switch = 0 converges in 37.1 s even at attitude ω_o = 2 rad/s, with the fins saturated 20.7 %
of the first 60 s; ω_o = 16 rad/s and k_ψ = 2 are what bring the saturation under 20 % at k_p =
0.7). A faster position ESO (ω_o = 4 rad/s) diverges
with every setting tried: the propeller's 1 s lag stays in the surge channel's d̂.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from typing import Any

import numpy as np

from vfoadr.compare import compare, load_comparison
from vfoadr.compare.compare import reference_twin
from vfoadr.engine import run_batch
from vfoadr.scenarios import load_scenario
from vfoadr.scenarios.presets import controller_preset
from vfoadr.simulation.path_metrics import common_metrics

#: ``eso_delivered`` weights per body axis (X, Y, Z, K, M, N): none (today's ESO); the fins'
#: moments M and N (the propeller's X stays commanded: its 1 s lag must stay in d̂).
NONE = (0.0,) * 6
MN = (0.0, 0.0, 0.0, 0.0, 1.0, 1.0)


def _omega(attitude: float) -> tuple[float, ...]:
    return (2.0,) * 3 + (attitude,) * 3


#: The preset each row starts from: the REMUS scenarios' settings before the actuator-aware ones
#: became their default (their block is now ``remus100-aware``, :mod:`vfoadr.scenarios.presets`).
BASE_PRESET = "remus100-legacy"
#: The preset whose settings :data:`RECOMMENDED` are.
AWARE_PRESET = "remus100-aware"


def preset_changes(base: str, other: str) -> dict[str, Any]:
    """The keys in which preset ``other`` differs from ``base``, as a row's changes.

    Parameters
    ----------
    base, other : str
        Names of :data:`vfoadr.scenarios.presets.CONTROLLER_PRESETS`.

    Returns
    -------
    dict
        Top-level keys as tuples of floats or floats; the schedule's changed ``t_switch`` as
        ``t_switch`` (the one schedule field a preset changes here).
    """
    a, b = controller_preset(base).table(), controller_preset(other).table()
    out: dict[str, Any] = {}
    for key, value in b.items():
        if key == "schedule":
            for sub, v in value.items():
                if v != a[key][sub]:
                    if sub != "t_switch":
                        raise ValueError(f"schedule.{sub}: only t_switch is a row's change")
                    out["t_switch"] = float(v)
        elif value != a.get(key):
            out[key] = tuple(float(x) for x in value) if isinstance(value, list) else float(value)
    return out


#: The recommended settings on top of the legacy ones, from the preset registry (the REMUS
#: scenarios' own block): the option on M, N with the limit, attitude ω_o = 16 rad/s, k_p = 0.7,
#: k_ψ = 2, δ_p switched on at 10 s (the schedule's other fields kept).
RECOMMENDED: dict[str, Any] = preset_changes(BASE_PRESET, AWARE_PRESET)

#: (label, controller changes); ``t_switch`` stands for the schedule's field.
ROWS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("today's ESO (omega_o 2)", {}),
    ("option (MN), omega_o 2", {"eso_delivered": MN}),
    ("option + limit, omega_o 2", {"eso_delivered": MN, "command_limit": 1.0}),
    ("option, omega_o 2/8", {"eso_delivered": MN, "omega_o": _omega(8.0)}),
    (
        "option + limit, omega_o 2/8",
        {"eso_delivered": MN, "command_limit": 1.0, "omega_o": _omega(8.0)},
    ),
    (
        "option + limit, omega_o 2/16",
        {"eso_delivered": MN, "command_limit": 1.0, "omega_o": _omega(16.0)},
    ),
    ("today's ESO, omega_o 2/8", {"omega_o": _omega(8.0)}),
    ("limit alone, omega_o 2/8", {"command_limit": 1.0, "omega_o": _omega(8.0)}),
    (
        "today's ESO, recommended gains",
        {**RECOMMENDED, "eso_delivered": NONE, "command_limit": 0.0, "omega_o": _omega(2.0)},
    ),
    ("limit alone, recommended gains", {**RECOMMENDED, "eso_delivered": NONE}),
    ("recommended", RECOMMENDED),
)


def fin_saturated_fraction(t: np.ndarray, alloc: np.ndarray, t1: float = 60.0) -> float:
    """Fraction of [0, t1] during which the rudder or the stern planes sat at a limit."""
    w = t <= t1
    sat = (alloc[w, 1] != 0.0) | (alloc[w, 2] != 0.0)
    return float(np.mean(sat))


def controller_changes(params: Any, changes: dict[str, Any]) -> dict[str, Any]:
    """The ``with_`` changes of a row: ``t_switch`` replaces the schedule's field."""
    ch = dict(changes)
    if "t_switch" in ch:
        ch["schedule"] = dataclasses.replace(params.schedule, t_switch=ch.pop("t_switch"))
    return ch


def scenario_table(name: str, threshold: float) -> tuple[list[str], float]:
    """The rows of one scenario run in one batch; the lines to print and the wall time."""
    b = load_scenario(name, {"controller.preset": BASE_PRESET}).build()
    cases = [b.case(b.params.with_(**controller_changes(b.params, ch))) for _, ch in ROWS]
    t0 = time.perf_counter()
    res = run_batch(cases, log=True, decimation=1)
    wall = time.perf_counter() - t0
    twin = reference_twin(b)
    last = b.windows.averages[-1]
    window = (float(last[0]), float(last[1]))
    assert res.results is not None
    lines = [
        f"{name}, true state; window ({window[0]:g}, {window[1]:g}] s",
        f"{'settings':<32} {'t conv (s)':>10} {'fins sat 0-60 s':>16} {'mean d (m)':>11} "
        f"{'|Gt|':>7}",
    ]
    for (label, _), st, r in zip(ROWS, res.status, res.results, strict=True):
        if st != "completed":
            # a diverged run runs to its end having lost its path (SPEC §6.2), or stops
            word = "lost" if st in ("lost-path", "crawl") else "stopped"
            lines.append(f"{label:<32} {word}: {st}")
            continue
        m = common_metrics(r, twin, window=window, threshold=threshold)
        sat = fin_saturated_fraction(np.asarray(r.t), np.asarray(r["alloc"]))
        lines.append(
            f"{label:<32} {m['convergence_time']:>10.1f} {100.0 * sat:>15.1f}% "
            f"{m['distance_mean']:>11.4f} {m['tau_mean']:>7.2f}"
        )
    return lines, wall


def compare_table() -> tuple[list[str], float]:
    """``remus-compare``: VFO-ADR's row of each setting beside ALOS and the GVF."""
    got = load_comparison("remus-compare")
    assert got is not None
    spec, scen = got
    b = load_scenario(scen, {**spec.set, "controller.preset": BASE_PRESET}).build()
    t0 = time.perf_counter()
    base = compare(b, "alos,gvf", threshold=spec.threshold, tuning=spec.tuning)
    lines = [
        f"remus-compare (threshold {spec.threshold:g} m), true state",
        f"{'controller':<40} {'t conv (s)':>10} {'mean d (m)':>11} {'saturated (s)':>14}",
    ]
    rows: list[tuple[str, dict[str, Any]]] = [
        (f"{run.name} (comparison tuning)", run.metrics) for run in base.runs
    ]
    for label, ch in ROWS:
        tuning = {**spec.tuning, "vfo-adr": controller_changes(b.params, ch)}
        cmp = compare(b, "vfo-adr", threshold=spec.threshold, tuning=tuning)
        rows.append((f"vfo-adr, {label}", cmp.runs[0].metrics))
    for label, m in rows:
        lines.append(
            f"{label:<40} {m['convergence_time']:>10.1f} {m['distance_mean']:>11.3f} "
            f"{m['saturated_time']:>14.1f}"
        )
    return lines, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    ap.add_argument(
        "--scenarios", default="helix,waypoints,compare", help="tables to print, comma-separated"
    )
    ap.add_argument("--threshold", type=float, default=0.5, help="convergence threshold (m)")
    args = ap.parse_args()
    wanted = args.scenarios.split(",")
    for key, name in (("helix", "remus-helix"), ("waypoints", "remus-waypoints")):
        if key in wanted:
            lines, wall = scenario_table(name, args.threshold)
            print("\n".join(lines))
            print(f"{len(ROWS)} runs in {wall:.1f} s (compile included)\n")
    if "compare" in wanted:
        lines, wall = compare_table()
        print("\n".join(lines))
        print(f"{2 + len(ROWS)} runs in {wall:.1f} s")


if __name__ == "__main__":
    main()
