"""``vfoadr tune``: the command-line face of :func:`vfoadr.tune.tune` (a thin layer)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, TextIO

__all__ = ["add_parser", "search_failure"]


def _sensor_override(suite: str) -> dict[str, Any]:
    from ..errors import ScenarioError
    from ..sensors import builtin_suites

    if suite not in builtin_suites():
        raise ScenarioError(
            f"--sensors {suite!r}: unknown sensor suite; choose from {', '.join(builtin_suites())}"
        )
    return {"sensors.suite": suite}


def _cmd_tune(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    from ..edges import default_output
    from ..errors import ParameterError
    from ..scenarios import load_scenario, parse_overrides
    from ..scenarios.preflight import check_output_dir
    from .objective import Objective
    from .outputs import write_tune_outputs
    from .space import make_space
    from .tuner import prepare_runs, tune

    for name, high in (("popsize", 10**4), ("maxiter", 10**5), ("budget", 10**8), ("draws", 10**6)):
        v = getattr(args, name)
        low = 5 if name == "popsize" else 1
        if v is not None and not low <= v <= high:
            raise ParameterError(f"--{name}", f"must be an integer from {low} to {high}, got {v}")
    overrides = parse_overrides(args.set or [])
    if args.sensors:
        overrides.update(_sensor_override(args.sensors))
    scenario = load_scenario(args.scenario, overrides)
    outdir = Path(args.out) if args.out else default_output("tune-", scenario.name)
    # everything that can be checked is checked before the search
    replacing = check_output_dir(outdir)
    objective = Objective(args.statistic, args.effort_weight, args.stop_penalty)
    study = None
    if args.study:
        from ..studies import load_study

        study = load_study(args.study)
    elif args.draws is not None:
        raise ParameterError("--draws", "needs --study")
    sc, runs = prepare_runs(scenario, study, args.draws)
    space = make_space(runs[0].params, args.params)
    n = len(space.params)
    pop = args.popsize if args.popsize is not None else max(8, 4 * n)
    if args.budget is not None and args.budget < 2 * pop:
        raise ParameterError("--budget", f"must be >= 2 × popsize = {2 * pop}, got {args.budget}")
    gens = (
        args.maxiter
        if args.maxiter is not None
        else (args.budget // pop - 1 if args.budget is not None else 30)
    )
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, file=err, flush=True))
    say(
        f"tune {sc.name}: {n} parameters, {pop} candidates × {len(runs)} run(s) per generation, "
        f"{gens} generations + the initial population ({(gens + 1) * pop * len(runs)} runs of "
        f"{runs[0].t_final:g} s), optimizer {args.optimizer}, seed {args.seed}"
    )
    for line in space.describe():
        say(f"  {line}")
    say(f"  {objective.describe(len(runs))}")
    if replacing:
        say(f"note: replacing the earlier vfoadr output in {outdir}/")

    def progress(e: dict[str, float]) -> None:
        say(
            f"  generation {int(e['generation']):3d}/{gens}: best J = {e['best']:.5g}, "
            f"median {e['median']:.5g} ({int(e['evaluations'])} candidates)"
        )

    result = tune(
        sc,
        params=args.params,
        objective=objective,
        study=study,
        draws=args.draws,
        seed=args.seed,
        popsize=pop,
        maxiter=gens,
        optimizer=args.optimizer,
        progress=progress,
    )
    failed = search_failure(result)
    files = [] if failed else write_tune_outputs(result, outdir)
    if not args.quiet:
        b, a = result.before, result.best
        print(f"{'':8s}{'J':>12s}{'‖e_p‖':>12s}{'‖Γτ‖':>12s}{'stopped':>9s}", file=out)
        for label, s in (("before", b), ("after", a)):
            print(
                f"{label:8s}{s.value:12.5g}{s.e_p:12.5g}{s.tau:12.5g}{s.stopped:>6d}/{s.runs}",
                file=out,
            )
        for p in result.space.params:
            print(
                f"{p.name:14s} {result.before_values[p.name]:10.4g} -> "
                f"{result.best_values[p.name]:.4g}",
                file=out,
            )
    say(f"searched in {result.seconds:.1f} s ({result.batches} batches)")
    if failed:
        print(f"vfoadr: tune: {failed}; nothing written", file=err)
        return 1
    say(f"wrote {len(files)} files to {outdir}/: " + ", ".join(f.name for f in files))
    return 0


def search_failure(result: Any) -> str | None:
    """Why a search found nothing to write, or None when it found a better setting.

    Parameters
    ----------
    result : TuneResult
        A finished tuning.

    Returns
    -------
    str or None
        Every candidate stopped in every run, or the best is no better than the start.
    """
    import math

    best, before = result.best, result.before
    if best.runs and best.stopped >= best.runs:
        return (
            f"every candidate stopped early in all {best.runs} run(s) (J = {best.value:.5g}); "
            "check the scenario (vfoadr run) or narrow the ranges with --params"
        )
    if not (math.isfinite(best.value) and best.value < before.value):
        return (
            f"no candidate is better than the scenario's own setting (best J = {best.value:.5g}, "
            f"start J = {before.value:.5g}); widen the ranges or raise --maxiter"
        )
    return None


def add_parser(sub: Any) -> None:
    """Add ``vfoadr tune`` to the subcommands of the ``vfoadr`` parser.

    Parameters
    ----------
    sub : argparse subparsers action
        The object ``ArgumentParser.add_subparsers()`` returned; ``tune`` is added to it, with
        its handler as the ``func`` default.
    """
    from .objective import STATISTICS
    from .tuner import OPTIMIZERS

    t = sub.add_parser(
        "tune",
        help="search the controller's gains and filter settings (one compiled batch a generation)",
    )
    t.add_argument("scenario", help="built-in name (vfoadr list) or a TOML file")
    t.add_argument("--sensors", metavar="SUITE", help="the scenario's sensor suite (sensors.suite)")
    t.add_argument("--study", help="evaluate on a study's Monte Carlo draws (built-in or TOML)")
    t.add_argument("--draws", type=int, help="use the first N draws of the study")
    t.add_argument(
        "--params",
        metavar="A,B=LOW:HIGH[:log|lin],...",
        help="searched parameters (default: omega_o_pos, omega_o_att, K_pos, K_att, k_p, "
        "delta_p, delta_o and the filter time constants, e.g. T_eps)",
    )
    g = t.add_mutually_exclusive_group()
    g.add_argument("--budget", type=int, help="total candidates to evaluate")
    g.add_argument("--maxiter", type=int, help="generations after the initial one (default 30)")
    t.add_argument("--popsize", type=int, help="candidates per generation (default max(8, 4n))")
    t.add_argument("--seed", type=int, default=0, help="optimizer seed (default 0)")
    t.add_argument("--optimizer", choices=OPTIMIZERS, default="de", help="de (default) or cma")
    t.add_argument("--statistic", choices=STATISTICS, default="auto", help="Q over the runs")
    t.add_argument("--effort-weight", type=float, default=0.01, help="λ on ‖Γτ‖ (default 0.01)")
    t.add_argument(
        "--stop-penalty", type=float, default=10.0, help="penalty per stopped run (default 10)"
    )
    t.add_argument("-o", "--out", help="output folder (default vfoadr-out/tune-<scenario name>)")
    t.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario key, e.g. --set simulation.t_final=20 (repeatable)",
    )
    t.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    t.set_defaults(func=_cmd_tune)
