"""One-token mutation testing of a module against a mapped subset of the fast suite.

Usage (from the repository root; one worker process, one mutant at a time)::

    python benchmarks/mutation.py --module src/vfoadr/core/metrics.py
    python benchmarks/mutation.py --module src/vfoadr/edges.py --max-mutants 30 --seed 0
    python benchmarks/mutation.py --module src/vfoadr/paths/_geometry.py --list
    python benchmarks/mutation.py --curated          # the hand-written slips of mutation_check

What it does, for each ``--module``:

1. **Enumerates** the one-token mutants of the module's source (from its syntax tree, so that
   a binary ``-`` is told from a unary one, and docstrings, annotations, f-strings,
   ``__all__`` and ``if TYPE_CHECKING:`` blocks are left alone). The operators, in order:

   ======== ==============================================================================
   ``cmp``  ``<`` ↔ ``<=``, ``>`` ↔ ``>=``, ``==`` ↔ ``!=``, ``in`` ↔ ``not in``,
            ``is`` ↔ ``is not``
   ``arith``  binary ``+`` ↔ ``-``, ``*`` ↔ ``/``, ``//`` → ``/``, ``%`` → ``//``,
            ``**`` → ``*`` (not on string operands)
   ``aug``  ``+=`` ↔ ``-=``, ``*=`` ↔ ``/=``
   ``const``  a number literal n → n + 1 (int or float; not ``True``/``False``)
   ``index``  a subscript ``a[e]`` → ``a[e + 1]`` and ``a[e - 1]`` (not a slice, a tuple, a
            string key or a typing name)
   ``bool`` ``and`` ↔ ``or``, ``not x`` → ``x``, ``True`` ↔ ``False``
   ``neg``  unary ``-x`` → ``x``
   ======== ==============================================================================

   More than ``--max-mutants`` are sampled with ``random.Random(--seed)`` (the same sample on
   every machine for the same source), then run in source order.

2. **Copies the package** (``src/vfoadr``, without ``__pycache__``) into a temporary folder
   once and writes each mutant into the *copy*; the file is restored in a ``finally`` and the
   working tree is never written (its file's hash is checked before and after the run, and
   ``git diff --quiet`` on it at the end). The tests import the copy through ``PYTHONPATH``,
   which comes before the editable install's path entry; the baseline run checks that
   ``vfoadr`` is imported from the copy.

3. **Runs the core as plain Python**: ``VFOADR_JIT=0`` and ``NUMBA_DISABLE_JIT=1``, so no
   kernel is compiled and numba's on-disk cache (keyed in :mod:`vfoadr.core._jit` by a stamp of
   ``vfoadr/core/*.py``) is never read; the baseline run checks ``vfoadr.core._jit.JIT`` is
   False there. ``NUMBA_CACHE_DIR`` and ``VFOADR_CACHE_DIR`` (generated loops, numeric path
   caches) are fresh empty folders per mutant all the same, and no bytecode is written
   (``PYTHONDONTWRITEBYTECODE``), so a mutant of the same size written in the same second
   cannot be served a stale ``.pyc``.

4. **Runs the mapped tests** (:data:`TESTS`, module → test files; ``--tests`` overrides) as
   ``pytest -x -n 0 -m "not slow"`` with a timeout per mutant (default four times the
   baseline run, at least 60 s). Tests that fail on the unmutated copy are deselected (and
   said), and so are the few mapped tests too slow as plain Python (:data:`SLOW_AS_PYTHON`).
   A mutant is *killed* when pytest fails (a test or the import), *survived* when it
   passes, *timeout* when it runs past the limit (its process group is ended).

Prints one line per mutant, then per module the score ``killed / (killed + survived)``
(timeouts counted as killed and shown apart) and the survivors as ``file:line  old -> new``.
``--json FILE`` writes every outcome. Not a test: pytest does not collect ``benchmarks/``.
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The test files that guard each module, chosen to be fast as plain Python (the closed-loop
#: tests take minutes per mutant without the compiler; they stay out). Paths from the root.
_SURVIVORS = "tests/core/test_core_survivors.py"
_PATHS = [
    "tests/paths/test_paths_builtins.py",
    "tests/paths/test_paths_cache.py",
    "tests/paths/test_paths_check.py",
    "tests/paths/test_paths_derivatives.py",
    "tests/paths/test_paths_geometry.py",
    "tests/paths/test_paths_parser.py",
    "tests/paths/test_twin.py",
    "tests/paths/test_waypoints.py",
]
TESTS: dict[str, list[str]] = {
    "src/vfoadr/edges.py": [
        "tests/test_edges.py",
        "tests/test_numeric_edges.py",
        "tests/test_fuzz_edges.py",
        "tests/test_one_writer.py",
        "tests/test_edges_survivors.py",
        "tests/test_one_loader.py",
        "tests/test_one_evaluator.py",
    ],
    "src/vfoadr/scenarios/numbers.py": [
        "tests/test_numeric_edges.py",
        "tests/test_bad_inputs.py",
        "tests/scenarios/test_scenario_input.py",
    ],
    "src/vfoadr/scenarios/build.py": [
        "tests/scenarios/test_scenario_input.py",
        "tests/sensors/test_sensor_wiring.py",
        "tests/test_bad_inputs.py",
        "tests/simulation/test_path_watch.py",
    ],
    "src/vfoadr/core/metrics.py": ["tests/simulation/test_v_path.py", _SURVIVORS],
    "src/vfoadr/core/layout.py": [
        "tests/engine/test_cache_key.py",
        "tests/navigation/test_nav_params.py",
        _SURVIVORS,
    ],
    "src/vfoadr/core/declare.py": [
        "tests/test_numeric_edges.py",
        "tests/navigation/test_nav_params.py",
        _SURVIVORS,
    ],
    "src/vfoadr/core/eso_cascade.py": [
        "tests/control/test_observers.py",
        "tests/control/test_design.py",
        _SURVIVORS,
    ],
    "src/vfoadr/core/eso_velocity.py": [
        "tests/control/test_observers.py",
        "tests/control/test_design.py",
        _SURVIVORS,
    ],
    "src/vfoadr/control/design.py": [
        "tests/control/test_design.py",
        "tests/control/test_design_survivors.py",
    ],
    "src/vfoadr/core/curve_table.py": [
        "tests/core/test_curve_table.py",
        "tests/paths/test_twin.py",
    ],
    "src/vfoadr/core/gvf.py": ["tests/baselines/test_autopilot_formulas.py"],
    "src/vfoadr/core/alos.py": ["tests/baselines/test_autopilot_formulas.py"],
    "src/vfoadr/core/autopilots.py": ["tests/baselines/test_autopilot_formulas.py"],
    "src/vfoadr/core/measured.py": [
        "tests/sensors/test_imu.py",
        "tests/sensors/test_raw_blocks.py",
        "tests/navigation/test_nav_jacobians.py",
    ],
    "src/vfoadr/core/sensor_suite.py": [
        "tests/sensors/test_sensor_suite.py",
        "tests/sensors/test_imu.py",
    ],
    "src/vfoadr/core/sea.py": ["tests/environment/test_wave_loads.py"],
    "src/vfoadr/waves.py": [
        "tests/environment/test_waves.py",
        "tests/environment/test_wave_loads.py",
    ],
}
for _f in sorted((ROOT / "src/vfoadr/paths").glob("*.py")):
    TESTS.setdefault(
        f"src/vfoadr/paths/{_f.name}", [*_PATHS, "tests/paths/test_paths_survivors.py"]
    )

#: Tests of the mapped files left out of every run: a closed loop over the paper's horizon,
#: seconds compiled but a minute or more as plain Python (guarded by the full suite instead).
SLOW_AS_PYTHON = [
    "tests/control/test_observers.py::test_the_velocity_aided_eso_keeps_table_2_under_ideal_sensing",
]

_CMP = {
    ast.Lt: ("<", "<="),
    ast.LtE: ("<=", "<"),
    ast.Gt: (">", ">="),
    ast.GtE: (">=", ">"),
    ast.Eq: ("==", "!="),
    ast.NotEq: ("!=", "=="),
    ast.In: ("in", "not in"),
    ast.NotIn: ("not in", "in"),
    ast.Is: ("is", "is not"),
    ast.IsNot: ("is not", "is"),
}
_ARITH = {
    ast.Add: ("+", "-"),
    ast.Sub: ("-", "+"),
    ast.Mult: ("*", "/"),
    ast.Div: ("/", "*"),
    ast.FloorDiv: ("//", "/"),
    ast.Mod: ("%", "//"),
    ast.Pow: ("**", "*"),
}
_AUG = {
    ast.Add: ("+=", "-="),
    ast.Sub: ("-=", "+="),
    ast.Mult: ("*=", "/="),
    ast.Div: ("/=", "*="),
}
_TYPING = {
    "list", "dict", "tuple", "set", "frozenset", "type", "Callable", "NDArray", "Sequence",
    "Mapping", "Iterable", "Iterator", "Optional", "Union", "Literal", "ClassVar", "Final",
    "Any", "TypeVar",
}  # fmt: skip


@dataclass(frozen=True)
class Mutant:
    """One mutation: replace ``source[start:end]`` (``old``) by ``new``."""

    file: str
    line: int
    col: int
    start: int
    end: int
    old: str
    new: str
    op: str

    def apply(self, text: str) -> str:
        """The mutated source."""
        assert text[self.start : self.end] == self.old, (self, text[self.start : self.end])
        return text[: self.start] + self.new + text[self.end :]

    def label(self) -> str:
        """``file:line  old -> new (op)``."""
        return f"{self.file}:{self.line}:{self.col}  {self.old!r} -> {self.new!r} ({self.op})"


class _Offsets:
    # (line, UTF-8 byte column) of the syntax tree -> character offset in the text
    def __init__(self, text: str) -> None:
        self.lines = text.splitlines(keepends=True)
        self.starts = [0]
        for ln in self.lines:
            self.starts.append(self.starts[-1] + len(ln))

    def __call__(self, line: int, col: int) -> int:
        raw = self.lines[line - 1].encode("utf-8")[:col]
        return self.starts[line - 1] + len(raw.decode("utf-8"))


def _skipped_nodes(tree: ast.AST) -> set[int]:
    # ids of the nodes no mutation touches: annotations, f-strings, __all__, TYPE_CHECKING
    skip: set[int] = set()

    def mark(node: ast.AST | None) -> None:
        if node is not None:
            skip.update(id(n) for n in ast.walk(node))

    for node in ast.walk(tree):
        if isinstance(node, ast.arg | ast.AnnAssign):
            mark(node.annotation)
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            mark(node.returns)
        elif isinstance(node, ast.JoinedStr):
            mark(node)
        elif isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            mark(node)
        elif isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            mark(node)
    return skip


def _op_between(text: str, a: int, b: int, op: str) -> tuple[int, int] | None:
    # the span of the operator ``op`` in text[a:b] (parentheses, blanks, comments around it)
    seg = text[a:b]
    word = op[0].isalpha()
    pattern = re.escape(op).replace(r"\ ", r"\s+")
    pattern = rf"\b{pattern}\b" if word else rf"(?<![<>=!*/+\-%]){pattern}(?![=*/])"
    m = re.search(pattern, seg)
    if m is None:
        return None
    rest = re.sub(r"#[^\n]*", "", seg[: m.start()] + seg[m.end() :])
    if re.sub(r"[\s()\\]", "", rest):
        return None  # something else between the operands: not the one operator token
    return a + m.start(), a + m.end()


def _is_str(node: ast.AST) -> bool:
    return isinstance(node, ast.JoinedStr) or (
        isinstance(node, ast.Constant) and isinstance(node.value, str | bytes)
    )


def enumerate_mutants(path: Path, rel: str) -> list[Mutant]:
    """Every one-token mutant of the source at ``path`` (the operators of the module docstring).

    Parameters
    ----------
    path : Path
        The module's source file.
    rel : str
        Its name in the report (a path from the repository root).

    Returns
    -------
    list of Mutant
        In source order; each compiles.
    """
    text = path.read_text("utf-8")
    tree = ast.parse(text)
    at = _Offsets(text)
    skip = _skipped_nodes(tree)
    found: list[Mutant] = []

    def start(n: ast.AST) -> int:
        return at(n.lineno, n.col_offset)  # type: ignore[attr-defined]

    def end(n: ast.AST) -> int:
        return at(n.end_lineno, n.end_col_offset)  # type: ignore[attr-defined]

    def add(line: int, s: int, e: int, new: str, op: str) -> None:
        line = text.count("\n", 0, s) + 1
        col = s - (text.rfind("\n", 0, s) + 1) + 1
        found.append(Mutant(rel, line, col, s, e, text[s:e], new, op))

    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Compare):
            left = node.left
            for o, right in zip(node.ops, node.comparators, strict=True):
                old, new = _CMP[type(o)]
                span = _op_between(text, end(left), start(right), old)
                if span:
                    add(node.lineno, *span, new, "cmp")
                left = right
        elif isinstance(node, ast.BinOp) and type(node.op) in _ARITH:
            if _is_str(node.left) or _is_str(node.right):
                continue
            old, new = _ARITH[type(node.op)]
            span = _op_between(text, end(node.left), start(node.right), old)
            if span:
                add(node.lineno, *span, new, "arith")
        elif isinstance(node, ast.AugAssign) and type(node.op) in _AUG:
            old, new = _AUG[type(node.op)]
            span = _op_between(text, end(node.target), start(node.value), old)
            if span:
                add(node.lineno, *span, new, "aug")
        elif isinstance(node, ast.BoolOp):
            old, new = ("and", "or") if isinstance(node.op, ast.And) else ("or", "and")
            for a, b in zip(node.values, node.values[1:], strict=False):
                span = _op_between(text, end(a), start(b), old)
                if span:
                    add(a.end_lineno or node.lineno, *span, new, "bool")
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            s = start(node)
            add(node.lineno, s, s + 3, "", "bool")
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            s = start(node)
            if text[s] == "-":
                add(node.lineno, s, s + 1, "", "neg")
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float):
            s, e = start(node), end(node)
            v = node.value
            new = str(v + 1) if isinstance(v, int) else repr(float(v) + 1.0)
            add(node.lineno, s, e, new, "const")
        elif isinstance(node, ast.Constant) and isinstance(node.value, bool):
            add(node.lineno, start(node), end(node), str(not node.value), "bool")
        elif isinstance(node, ast.Subscript):
            sl = node.slice
            if isinstance(sl, ast.Slice | ast.Tuple) or _is_str(sl):
                continue
            if isinstance(sl, ast.Constant) and sl.value is Ellipsis:
                continue
            if isinstance(node.value, ast.Name | ast.Attribute) and (
                getattr(node.value, "id", None) in _TYPING
                or getattr(node.value, "attr", None) in _TYPING
            ):
                continue
            s, e = start(sl), end(sl)
            seg = text[s:e]
            for sign in ("-",) if isinstance(sl, ast.Constant) else ("+", "-"):
                new = (
                    f"{seg} {sign} 1"
                    if isinstance(sl, ast.Name | ast.Attribute | ast.Constant)
                    else (f"({seg}) {sign} 1")
                )
                add(sl.lineno, s, e, new, "index")
    found.sort(key=lambda m: (m.start, m.end, m.new))
    good = []
    for m in found:
        try:
            compile(m.apply(text), rel, "exec")
        except SyntaxError:
            continue
        good.append(m)
    return good


@dataclass
class Outcome:
    """What the tests made of one mutant."""

    mutant: Mutant
    status: str  # killed, survived, timeout
    by: str
    seconds: float


def _env(copy: Path, scratch: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(copy / "src"), env.get("PYTHONPATH", "")) if p
    )
    env.update(
        VFOADR_JIT="0",
        NUMBA_DISABLE_JIT="1",
        VFOADR_CACHE_DIR=str(scratch / "vfoadr-cache"),
        NUMBA_CACHE_DIR=str(scratch / "numba-cache"),
        XDG_CACHE_HOME=str(scratch / "xdg-cache"),
        PYTHONDONTWRITEBYTECODE="1",
        MPLBACKEND="Agg",
    )
    return env


def _pytest(
    tests: list[str], env: dict[str, str], timeout: float, deselect: list[str]
) -> tuple[str, str, float]:
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-n", "0", "-m", "not slow"]
    cmd += ["-p", "no:cacheprovider", "--no-header", "-rfE", *tests]
    for d in deselect:
        cmd += ["--deselect", d]
    t0 = time.monotonic()
    proc = subprocess.Popen(
        cmd,
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the group this call started
        out, _ = proc.communicate()
        return "timeout", out, time.monotonic() - t0
    except BaseException:
        os.killpg(proc.pid, signal.SIGKILL)
        raise
    dt = time.monotonic() - t0
    if proc.returncode == 0:
        return "survived", out, dt
    if proc.returncode in (1, 2):  # a test failed, or the import / collection did
        return "killed", out, dt
    raise RuntimeError(f"pytest exited {proc.returncode}:\n{out[-3000:]}")


def _first_failure(out: str) -> str:
    found = re.findall(r"^(?:FAILED|ERROR) (\S+)", out, re.M)
    if found:
        return found[0]
    lines = [ln for ln in out.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else "?"


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def run_module(
    rel: str,
    tests: list[str],
    max_mutants: int,
    seed: int,
    timeout: float | None,
    only: list[Mutant] | None = None,
) -> list[Outcome]:
    """Mutate ``rel`` in a copy of the package and run ``tests`` against each mutant.

    Parameters
    ----------
    rel : str
        The module, a path from the repository root under ``src/vfoadr``.
    tests : list of str
        The test files (or node ids) to run.
    max_mutants : int
        At most this many mutants (sampled with ``seed`` when there are more); 0: all.
    seed : int
        Seed of the sample.
    timeout : float or None
        Seconds per mutant; None: four times the baseline run, at least 60.
    only : list of Mutant, optional
        These mutants instead of the enumerated ones (``--curated``).

    Returns
    -------
    list of Outcome
        One per mutant, in source order.
    """
    src = ROOT / rel
    inside = src.relative_to(ROOT / "src")
    tests = [t for t in tests if (ROOT / t.split("::")[0]).exists()]
    if not tests:
        raise SystemExit(f"{rel}: no test files mapped (see TESTS, or pass --tests)")
    if only is None:
        mutants = enumerate_mutants(src, rel)
        total = len(mutants)
        if max_mutants and total > max_mutants:
            mutants = sorted(
                random.Random(seed).sample(mutants, max_mutants), key=lambda m: m.start
            )
    else:
        mutants, total = only, len(only)
    before = _digest(src)
    work = Path(tempfile.mkdtemp(prefix="vfoadr-mutation-"))
    outcomes: list[Outcome] = []
    try:
        shutil.copytree(
            ROOT / "src" / "vfoadr",
            work / "src" / "vfoadr",
            ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc", "*.pyc"),
        )
        target = work / "src" / inside
        original = target.read_text("utf-8")
        # the baseline: the copy is what is imported, as plain Python, and the tests pass on it
        scratch = Path(tempfile.mkdtemp(dir=work))
        env = _env(work, scratch)
        code = "import vfoadr, vfoadr.core._jit as j; print(vfoadr.__file__, j.JIT)"
        run = subprocess.run(
            [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True
        )
        probe = run.stdout.split()
        if len(probe) != 2 or not (probe[0].startswith(str(work)) and probe[1] == "False"):
            raise SystemExit(f"the copy is not what the tests import as plain Python: {run}")
        deselect: list[str] = [d for d in SLOW_AS_PYTHON if d.split("::")[0] in tests]
        status, out, base = _pytest(tests, env, 1800.0, deselect)
        while status == "killed":
            bad = re.findall(r"^(?:FAILED|ERROR) (\S+)", out, re.M)
            if not bad or bad[0] in deselect:
                raise SystemExit(f"{rel}: the tests fail on the unmutated copy:\n{out[-3000:]}")
            deselect.append(bad[0].split(" - ")[0])
            status, out, base = _pytest(tests, env, 1800.0, deselect)
        if status != "survived":
            raise SystemExit(f"{rel}: the baseline run did not finish")
        limit = timeout if timeout is not None else max(60.0, 4.0 * base)
        print(
            f"== {rel}: {len(mutants)} of {total} mutants (seed {seed}), tests {' '.join(tests)}"
            f"; baseline {base:.1f} s, timeout {limit:.0f} s"
            + (f"; deselected: {' '.join(deselect)}" if deselect else ""),
            flush=True,
        )
        for k, m in enumerate(mutants, 1):
            scratch = Path(tempfile.mkdtemp(dir=work))
            try:
                target.write_text(m.apply(original), "utf-8")
                os.utime(target, ns=(time.time_ns(), time.time_ns() + k * 1_000_000_000))
                status, out, dt = _pytest(tests, _env(work, scratch), limit, deselect)
            finally:
                target.write_text(original, "utf-8")
                shutil.rmtree(scratch, ignore_errors=True)
            by = _first_failure(out) if status == "killed" else ""
            outcomes.append(Outcome(m, status, by, dt))
            print(
                f"  [{k:3d}/{len(mutants)}] {status:8s} {m.label()}  {by} ({dt:.0f} s)", flush=True
            )
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if _digest(src) != before:
        raise SystemExit(f"{rel} changed in the working tree during the run")
    return outcomes


def summary(rel: str, outcomes: list[Outcome]) -> dict[str, object]:
    """Print and return the score and the survivors of one module."""
    n = {s: sum(o.status == s for o in outcomes) for s in ("killed", "survived", "timeout")}
    done = len(outcomes)
    score = (n["killed"] + n["timeout"]) / done if done else float("nan")
    print(
        f"-- {rel}: {done} mutants, {n['killed']} killed, {n['survived']} survived, "
        f"{n['timeout']} timeout: score {100 * score:.0f} %"
    )
    for o in outcomes:
        if o.status == "survived":
            print(f"   SURVIVED {o.mutant.label()}")
    return {"module": rel, "mutants": done, **n, "score": score}


def _curated() -> dict[str, list[Mutant]]:
    # the hand-written slips of tests/mutation_check.py, as mutants of their files
    sys.path.insert(0, str(ROOT / "tests"))
    from mutation_check import MUTATIONS

    by: dict[str, list[Mutant]] = {}
    for name, old, new, what in MUTATIONS:
        rel = f"src/vfoadr/core/{name}"
        text = (ROOT / rel).read_text("utf-8")
        if text.count(old) != 1:
            print(f"SKIP  {rel}: {old!r} occurs {text.count(old)} times")
            continue
        s = text.index(old)
        line = text.count("\n", 0, s) + 1
        col = s - (text.rfind("\n", 0, s) + 1) + 1
        by.setdefault(rel, []).append(Mutant(rel, line, col, s, s + len(old), old, new, what))
    return by


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--module", action="append", default=[], help="a module (repeatable)")
    ap.add_argument("--max-mutants", type=int, default=30, help="sample size (0: all)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the sample")
    ap.add_argument("--timeout", type=float, default=None, help="seconds per mutant")
    ap.add_argument("--tests", nargs="+", default=None, help="test files instead of the map")
    ap.add_argument("--list", action="store_true", help="list the (sampled) mutants, run nothing")
    ap.add_argument("--curated", action="store_true", help="the slips of tests/mutation_check.py")
    ap.add_argument("--json", type=Path, default=None, help="write every outcome here")
    a = ap.parse_args(argv)
    # a SIGTERM ends the run through the ``finally`` clauses: the copy is removed, the pytest
    # of the mutant in flight is ended with it
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    if a.curated:
        plan = {rel: (a.tests or _core_tests(), ms) for rel, ms in _curated().items()}
    else:
        if not a.module:
            ap.error("give --module (or --curated)")
        plan = {}
        for mod in a.module:
            rel = Path(mod).resolve().relative_to(ROOT).as_posix()
            plan[rel] = (a.tests or TESTS.get(rel, []), None)
    if a.list:
        for rel in plan:
            ms = plan[rel][1] or enumerate_mutants(ROOT / rel, rel)
            total = len(ms)
            if a.max_mutants and total > a.max_mutants and plan[rel][1] is None:
                ms = sorted(random.Random(a.seed).sample(ms, a.max_mutants), key=lambda m: m.start)
            print(f"== {rel}: {len(ms)} of {total}")
            for m in ms:
                print("  ", m.label())
        return 0
    results, rows = [], []
    for rel, (tests, only) in plan.items():
        outs = run_module(rel, tests, a.max_mutants, a.seed, a.timeout, only)
        rows.append(summary(rel, outs))
        results += [{**asdict(o.mutant), "status": o.status, "by": o.by} for o in outs]
    dirty = subprocess.run(
        ["git", "diff", "--quiet", "--", *plan], cwd=ROOT, check=False
    ).returncode
    print("git diff of the mutated modules:", "clean" if dirty == 0 else "NOT CLEAN")
    if a.json is not None:
        a.json.write_text(json.dumps({"modules": rows, "mutants": results}, indent=1), "utf-8")
    return 0 if all(r["survived"] == 0 for r in rows) and dirty == 0 else 1


def _core_tests() -> list[str]:
    # what mutation_check ran for its slips (the closed loop: slow as plain Python)
    return ["tests/engine", "tests/control", "tests/simulation", "tests/vehicles"]


if __name__ == "__main__":
    sys.exit(main())
