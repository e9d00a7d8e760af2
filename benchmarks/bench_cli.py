"""``vfoadr run paper-helix`` as a whole process, and its pieces in-process.

Usage (from the repository root)::

    python benchmarks/bench_cli.py               # best of 3 whole-process runs, pieces best of 3
    python benchmarks/bench_cli.py --repeat 5    # more repeats (a noisy machine)
    python benchmarks/bench_cli.py --scenario paper-helix --no-pieces

Prints the command, the machine, then:

* the whole process ``python -m vfoadr.cli run <scenario> -q --out <tmp>``, warm: run once
  first (to fill the numba cache), then the best and the median of ``--repeat`` runs;
* the pieces, timed inside one fresh child process in the order the command runs them:
  ``imports`` (the command's modules), ``build`` (load the scenario, build it, load the kernel
  from the cache), ``simulate`` (``run_scenario``), ``netcdf`` (``to_netcdf``), ``files`` (all of
  ``write_outputs`` but the figures: the NetCDF file again, metrics JSON and CSV, scenario
  JSON), ``reference`` (the reference curve of Fig. 3a) and ``figures`` (``save_figures``).
  *first* is the first call in the process (what the command pays, lazy imports included),
  *best* the best of the ``--repeat`` calls after it (the steady state), *new modules* how many
  modules the first call imported.

To compare two trees, run it twice with ``PYTHONPATH=<tree>/src`` (the child processes inherit
the environment).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

CHILD = r"""
import json, sys, time
repeat = int(sys.argv[2])
out = {}
def first_and_best(name, fn):
    before = set(sys.modules)
    t0 = time.perf_counter()
    value = fn()
    first = time.perf_counter() - t0
    new = len(set(sys.modules) - before)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    out[name] = {"first": first, "best": best, "imports": new}
    return value

t0 = time.perf_counter()
before = set(sys.modules)
import vfoadr.cli  # noqa: F401
from vfoadr.scenarios import load_scenario, run_scenario
from vfoadr.scenarios.runner import _curve_length, choose_engine
from vfoadr.engine import prepare
out["imports"] = {"first": time.perf_counter() - t0, "best": float("nan"),
                  "imports": len(set(sys.modules) - before)}

def build():
    b = load_scenario(sys.argv[1]).build()
    prepare(b.path)
    return b
b = first_and_best("build", build)
scenario = load_scenario(sys.argv[1])
which, _ = choose_engine(b)
run = first_and_best("simulate", lambda: run_scenario(scenario, engine=which, built=b))
from pathlib import Path
tmp = Path(sys.argv[3])
first_and_best("netcdf", lambda: run.result.to_netcdf(tmp / "results.nc"))
from vfoadr.scenarios.runner import write_outputs
first_and_best("files", lambda: write_outputs(run, tmp / "out", figures=False))
ref = first_and_best(
    "reference", lambda: b.path.trace(b.eta0[:3], _curve_length(run), step=0.01)
)
from vfoadr.plots import save_figures
first_and_best("figures", lambda: save_figures(run.result, tmp / "figs", reference=ref))
out["_samples"] = len(run.result.t)
out["_netcdf_bytes"] = (tmp / "results.nc").stat().st_size
out["_modules"] = len(sys.modules)
print(json.dumps(out))
"""


def machine_info() -> str:
    import matplotlib
    import numpy
    import scipy

    lines = [
        f"python   {sys.version.split()[0]} ({sys.executable})",
        f"platform {platform.platform()}, {os.cpu_count()} CPUs, {platform.processor() or '?'}",
    ]
    try:
        lines.append("loadavg  " + " ".join(f"{x:.2f}" for x in os.getloadavg()))
    except OSError:
        pass
    versions = {"numpy": numpy.__version__, "scipy": scipy.__version__}
    versions["matplotlib"] = matplotlib.__version__
    for mod in ("xarray", "numba", "sympy", "dask", "distributed"):
        try:
            versions[mod] = __import__(mod).__version__
        except ImportError:
            versions[mod] = "-"
    lines.append("versions " + ", ".join(f"{k} {v}" for k, v in versions.items()))
    return "\n".join(lines)


def whole_process(scenario: str, repeat: int) -> tuple[list[str], float, list[float]]:
    tmp = tempfile.mkdtemp(prefix="bench_cli_")
    try:
        cmd = [sys.executable, "-m", "vfoadr.cli", "run", scenario, "-q", "--out"]
        out = os.path.join(tmp, "out")
        t0 = time.perf_counter()
        subprocess.run([*cmd, out], check=True)  # fills the numba cache
        warm_up = time.perf_counter() - t0
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run([*cmd, out], check=True)
            times.append(time.perf_counter() - t0)
        return [*cmd, "<tmp>"], warm_up, times
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def pieces(scenario: str, repeat: int) -> dict:
    tmp = tempfile.mkdtemp(prefix="bench_cli_pieces_")
    try:
        proc = subprocess.run(
            [sys.executable, "-c", CHILD, scenario, str(repeat), tmp],
            check=True,
            capture_output=True,
            text=True,
        )
        return json.loads(proc.stdout.strip().splitlines()[-1])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="paper-helix")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-pieces", action="store_true")
    ap.add_argument("--no-process", action="store_true")
    a = ap.parse_args()

    print(machine_info())
    if not a.no_process:
        cmd, warm_up, times = whole_process(a.scenario, a.repeat)
        print(f"\ncommand  {' '.join(cmd)}")
        print(
            f"whole process, warm: best {min(times):.2f} s, median {statistics.median(times):.2f}"
            f" s of {len(times)} ({', '.join(f'{x:.2f}' for x in times)}); "
            f"first (cache fill) {warm_up:.2f} s"
        )
    if not a.no_pieces:
        p = pieces(a.scenario, a.repeat)
        print(
            f"\npieces in one process ({p['_samples']} samples, results.nc "
            f"{p['_netcdf_bytes'] / 1e6:.1f} MB, {p['_modules']} modules at the end):"
        )
        print(f"  {'piece':<10} {'first [s]':>10} {'best [s]':>10} {'new modules':>12}")
        total = 0.0
        for name in ("imports", "build", "simulate", "netcdf", "files", "reference", "figures"):
            r = p[name]
            total += r["first"]
            print(f"  {name:<10} {r['first']:>10.3f} {r['best']:>10.3f} {r['imports']:>12d}")
        print(f"  {'sum':<10} {total:>10.3f}")


if __name__ == "__main__":
    main()
