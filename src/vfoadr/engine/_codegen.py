"""Building the loop of one path from :mod:`vfoadr.core.loop`, compiled and cached on disk.

A path given by expression strings is turned into scalar code (sympy common-subexpression
elimination, ``math`` functions) and put in place of the template's ``path_eval``; the module is
written to the cache folder, imported, and compiled by numba with ``cache=True``, so that a second
process that needs the same path loads the machine code from disk instead of compiling it.

A loop whose slots are Python functions (a callable path, a user measurement function, a user
wrench) is the same template source executed as Python, with the slots bound in its namespace;
the core pieces it calls (controller step, plant right-hand side, sensor, metrics) stay compiled.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import inspect
import os
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from .._atomic import write_text
from .._cache import cache_dir, writable_cache_dir
from ._components import DEFAULT, ROLES, Components, loaded_fingerprint

__all__ = ["CompiledLoop", "cache_dir", "compile_path", "path_source", "python_loop"]

_PATH_MARK = "# --- path (replaced in generated modules) ---"
_SLOTS_MARK = "# --- slots"
_JIT_IMPORT = "from vfoadr.core._jit import kernel, parallel_kernel, prange"
_LOCK = threading.Lock()
_LOADED: dict[str, ModuleType] = {}
_SOURCES: dict[str, str] = {}
_KNOWN: dict[str, str] = {}  # digest of (path texts, template, core) -> module key
_DIGEST: list[str] = []


def path_source(path: Any) -> str:
    """Source of ``path_eval(x, y, z, out)`` writing s (2), ∇s (6), H (18) of a path.

    Parameters
    ----------
    path : vfoadr.paths.ExpressionPath
        A path with ``sympy_expressions`` and ``sympy_derivatives``.

    Returns
    -------
    str
    """
    exprs = getattr(path, "sympy_expressions", None)
    if exprs is None:
        raise TypeError("the compiled engine needs a path with symbolic surfaces")
    key = f"{getattr(path, 'name', '')}|{exprs[0]}|{exprs[1]}"
    if key in _SOURCES:
        return _SOURCES[key]
    import sympy
    from sympy.printing.pycode import PythonCodePrinter

    grads, hessians = path.sympy_derivatives
    flat = list(exprs)
    flat += [c for g in grads for c in g]
    flat += [e for hm in hessians for row in hm for e in row]
    repl, reduced = sympy.cse(flat, symbols=sympy.numbered_symbols("c_"))
    printer = PythonCodePrinter({"fully_qualified_modules": True, "standard": "python3"})
    lines = [
        "@kernel",
        "def path_eval(x, y, z, out):",
        f'    """{path.name}: s1 = {sympy.sstr(exprs[0])}, s2 = {sympy.sstr(exprs[1])}."""',
    ]
    for sym, e in repl:
        lines.append(f"    {sym} = {printer.doprint(e)}")
    for i, e in enumerate(reduced):
        lines.append(f"    out[{i}] = {printer.doprint(sympy.sympify(e))}")
    text = "\n".join(lines) + "\n"
    _SOURCES[key] = text
    return text


def _template(components: Components = DEFAULT) -> tuple[str, str]:
    from ..core import loop

    src = inspect.getsource(loop)
    head, rest = src.split(_PATH_MARK, 1)
    body = rest[rest.index(_SLOTS_MARK) :]
    for role in ROLES:
        # the template's import block names the default module of each role
        default, chosen = getattr(DEFAULT, role), getattr(components, role)
        head = head.replace(f"from {default} import", f"from {chosen} import")
    return head, body


def _core_digest() -> str:
    if _DIGEST:
        return _DIGEST[0]
    from ..core import (
        _jit,
        declare,
        layout,
        measured,
        metrics,
        nav_none,
        outputs,
        rigid_body,
        sea,
        sensor,
        status,
        vfo_adr,
        vfo_adr_params,
    )

    digest = hashlib.sha256()
    mods = [_jit, declare, layout, measured, metrics, nav_none, outputs, rigid_body, sea, sensor]
    for mod in (*mods, status, vfo_adr, vfo_adr_params):
        digest.update(inspect.getsource(mod).encode() + loaded_fingerprint(mod).encode())
    _DIGEST.append(digest.hexdigest())
    return _DIGEST[0]


@dataclass(frozen=True)
class CompiledLoop:
    """The loop of one path.

    Attributes
    ----------
    module : module
        ``run_one``, ``run_batch``, ``controller_update``, ``path_eval`` and the template's
        constants (``N_LOG``, ``RUN_SIZE``, ...).
    key : str
        Hash of the generated source and of the core sources it calls.
    file : Path or None
        The generated file (None for a Python-slot loop).
    compiled : bool
        Whether ``run_one`` is machine code (False for Python slots or ``VFOADR_JIT=0``).
    """

    module: ModuleType
    key: str
    file: Path | None
    compiled: bool


def _cache_folder() -> Path:
    return writable_cache_dir()


def compile_path(path: Any, components: Components = DEFAULT) -> CompiledLoop:
    """Generate (or find) and import the loop module of an expression path; compilation is lazy.

    Parameters
    ----------
    path : vfoadr.paths.ExpressionPath
    components : Components
        Plant, controller and sensor modules (default: rigid body, VFO-ADR, white noise).

    Returns
    -------
    CompiledLoop
    """
    from ..core._jit import JIT

    head, body = _template(components)
    extra = "" if components == DEFAULT else components.sources()
    base = _core_digest() + extra + head + body
    # the same texts, template and core always give the same module: found without sympy
    texts = (
        getattr(path, "name", ""),
        getattr(path, "s1_text", None),
        getattr(path, "s2_text", None),
        sorted(dict(getattr(path, "params", {})).items()),
    )
    pre = None
    if isinstance(texts[1], str) and isinstance(texts[2], str):
        pre = hashlib.sha256(repr((texts, base)).encode()).hexdigest()[:20]
    with _LOCK:
        key = _KNOWN.get(pre) if pre is not None else None
        if key is not None and key in _LOADED:
            mod = _LOADED[key]
            return CompiledLoop(mod, key, Path(str(mod.__file__)), JIT)
        folder = _cache_folder()
        index = None if pre is None else folder / f"vfoadr_index_{pre}.txt"
        if key is None and index is not None:
            try:
                key = index.read_text("ascii").strip() or None
            except OSError:
                key = None
        file = folder / f"vfoadr_loop_{key}.py"
        if key is None or not file.is_file():
            text = (
                '"""Generated by vfoadr from vfoadr/core/loop.py: the loop of one path. '
                'Do not edit."""\n' + head + path_source(path) + "\n\n" + body
            )
            key = hashlib.sha256((text + base).encode()).hexdigest()[:20]
            file = folder / f"vfoadr_loop_{key}.py"
            if not file.is_file() or file.read_text("utf-8") != text:
                write_text(file, text)
            if index is not None:
                write_text(index, key)
        if pre is not None:
            _KNOWN[pre] = key
        if key in _LOADED:
            mod = _LOADED[key]
            return CompiledLoop(mod, key, file, JIT)
        name = f"vfoadr_loop_{key}"
        spec = importlib.util.spec_from_file_location(name, file)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        _LOADED[key] = mod
    return CompiledLoop(mod, key, file, JIT)


def _python_path_eval(path: Any) -> Callable[..., None]:
    def path_eval(x: float, y: float, z: float, out: np.ndarray) -> None:
        s, grad, hess = path.evaluate(np.array([x, y, z], dtype=float))
        out[0:2] = s
        out[2:8] = np.ravel(grad)
        out[8:26] = np.ravel(hess)

    return path_eval


def _python_sensor(measurement: Callable[[float, Any], Any]) -> Callable[..., None]:
    def sensor_measure(Ps: Any, k: int, t: float, x: np.ndarray, ss: Any, eta: np.ndarray) -> None:
        eta[:6] = np.asarray(measurement(t, x[:6].copy()), dtype=float).reshape(6)

    return sensor_measure


def _python_wrench(wrench: Callable[..., Any]) -> Callable[..., None]:
    from ..core.rigid_body import ROW

    sl = ROW.slice("WRENCH")

    def env_hook(Pp: np.ndarray, t: float, x: np.ndarray) -> None:
        # a user wrench is sampled at t_k and held over the step, like the command
        Pp[sl] = np.asarray(wrench(t, x[:6].copy(), x[6:12].copy()), dtype=float).reshape(6)

    return env_hook


def python_loop(
    path: Any,
    measurement: Callable[[float, Any], Any] | None = None,
    wrench: Callable[..., Any] | None = None,
    components: Components = DEFAULT,
) -> CompiledLoop:
    """The template loop run as Python, with Python functions in some of its slots.

    Parameters
    ----------
    path : Path
        Any path with ``evaluate(p) -> (s, grad, hess)``; an expression path keeps its
        generated ``path_eval``.
    measurement : callable, optional
        ``measurement(t, eta) -> eta_measured`` in place of the core sensor.
    wrench : callable, optional
        ``wrench(t, eta, nu) -> (6,)``, sampled at every step.
    components : Components
        Plant, controller and sensor modules.

    Returns
    -------
    CompiledLoop
    """
    head, body = _template(components)
    head = head.replace(_JIT_IMPORT, "kernel = parallel_kernel = (lambda f: f)\nprange = range")
    if getattr(path, "has_expressions", False):
        text = head + path_source(path) + "\n\n" + body
    else:
        text = head + "\n\n" + body
    name = f"vfoadr_pyloop_{id(path):x}"
    mod = ModuleType(name)
    mod.__dict__["__name__"] = name
    exec(
        compile(text, f"<vfoadr python loop of {getattr(path, 'name', 'path')}>", "exec"),
        mod.__dict__,
    )
    if not getattr(path, "has_expressions", False):
        mod.__dict__["path_eval"] = _python_path_eval(path)
    if measurement is not None:
        mod.__dict__["sensor_measure"] = _python_sensor(measurement)
    if wrench is not None:
        mod.__dict__["env_hook"] = _python_wrench(wrench)
    return CompiledLoop(mod, name, None, False)


def warm_up(loop: CompiledLoop, rows: tuple[Any, ...], batch: bool = True) -> tuple[float, bool]:
    """Compile (or load from the cache) the loop for these argument types.

    Parameters
    ----------
    loop : CompiledLoop
    rows : tuple of ndarray
        Example plant, controller, sensor, navigation, metrics and run rows (2-D) and grids
        (3-D).
    batch : bool
        The parallel batch loop (else the single-run loop).

    Returns
    -------
    seconds : float
        Time spent compiling or loading.
    from_cache : bool
        Whether the machine code came from the disk cache.
    """
    if not loop.compiled:
        return 0.0, False
    mod = loop.module
    fn = mod.run_batch if batch else mod.run_one
    before = sum(fn.stats.cache_hits.values())
    t0 = time.perf_counter()
    if not fn.signatures:
        with _compiling(loop.file, "batch" if batch else "one"):
            _first_call(mod, fn, rows, batch)
    seconds = time.perf_counter() - t0
    after = sum(fn.stats.cache_hits.values())
    return seconds, after > before


@contextlib.contextmanager
def _compiling(file: Path | None, which: str) -> Iterator[None]:
    # one process at a time compiles a loop: the others (a study's workers, a test suite's)
    # wait, then load the machine code the first one saved instead of compiling it again.
    # Advisory (fcntl.flock); where the lock cannot be taken the process compiles on its own.
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on POSIX
        fcntl = None  # type: ignore[assignment]
    if fcntl is None or file is None:
        yield
        return
    try:
        fd = os.open(f"{file}.{which}.lock", os.O_RDWR | os.O_CREAT, 0o644)
    except OSError:
        yield
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:
            pass
        yield
    finally:
        os.close(fd)  # releases the lock


def _first_call(mod: ModuleType, fn: Any, rows: tuple[Any, ...], batch: bool) -> None:
    # a zero-step call with the real dtypes triggers compilation (or the cache load)
    Pp, Pc, Ps, Pn, Pm, Pr, grids = (np.ascontiguousarray(a[:1]) for a in rows)
    Pr = Pr.copy()
    Pr[0, mod.RUN_N] = 0.0
    if batch:
        fn(
            Pp,
            Pc,
            Ps,
            Pn,
            Pm,
            Pr,
            grids,
            1,
            np.zeros((1, 0, mod.N_LOG)),
            np.zeros((1, mod.N_METRICS)),
            np.zeros(1, dtype=np.int64),
            np.zeros(1),
            np.zeros(1, dtype=np.int64),
        )
    else:
        fn(
            Pp[0],
            Pc[0],
            Ps[0],
            Pn[0],
            Pm[0],
            Pr[0],
            grids[0],
            1,
            np.zeros((0, mod.N_LOG)),
            np.zeros(mod.N_METRICS),
        )
