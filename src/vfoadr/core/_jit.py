"""The one switch between compiled and plain-Python execution of the core.

Every numeric function of :mod:`vfoadr.core` is decorated with :func:`kernel`. By default it is
``numba.njit(cache=True, error_model="numpy")``; with the environment variable ``VFOADR_JIT=0``
(read once, at import) it is the identity, so the same source runs as ordinary Python for
debugging, stepping through with a debugger, and coverage. numba's own ``NUMBA_DISABLE_JIT=1``
does the same.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any, TypeVar, cast

__all__ = ["JIT", "fast_kernel", "inline_kernel", "kernel", "parallel_kernel", "prange"]

F = TypeVar("F", bound=Callable[..., Any])


def _numba_jit_disabled() -> bool:
    # numba's own switch: with NUMBA_DISABLE_JIT set (to anything numba reads as true) every
    # njit is the plain function, so the core runs as with VFOADR_JIT=0
    text = os.environ.get("NUMBA_DISABLE_JIT", "").strip()
    try:
        return bool(int(text)) if text else False
    except ValueError:
        return False  # numba warns and keeps its default (compiled)


#: Whether the core is compiled (``VFOADR_JIT`` unset, or anything but 0/false/no/off, and
#: numba's ``NUMBA_DISABLE_JIT`` not set).
JIT: bool = (
    os.environ.get("VFOADR_JIT", "1").strip().lower() not in ("0", "false", "no", "off")
    and not _numba_jit_disabled()
)


def _numba_cache_fallback() -> str | None:
    """A writable numba cache folder when neither the install folder nor the home one is.

    numba caches machine code next to the sources (``__pycache__``) or, failing that, in the
    user's cache folder; with both read-only it cannot compile a cached function at all.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    here = os.path.dirname(os.path.abspath(__file__))
    pycache = os.path.join(here, "__pycache__")
    if os.access(pycache if os.path.isdir(pycache) else here, os.W_OK):
        return None
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    if os.access(home if os.path.isdir(home) else os.path.dirname(home), os.W_OK):
        return None
    import tempfile

    return os.path.join(tempfile.gettempdir(), f"vfoadr-numba-{os.getuid()}")


#: The package's folder, and the core's: every kernel reads the core's layouts and constants
#: (the core imports nothing above itself), so their sources key every kernel's cache.
_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORE = os.path.dirname(os.path.abspath(__file__))
_STAMPS: dict[str, str] = {}
_FOLDERS: dict[str, list[tuple[str, int, int]]] = {}


def _folder_stamp(folder: str) -> list[tuple[str, int, int]]:
    # (name, mtime_ns, size) of each Python source in ``folder``, read once a process
    if folder not in _FOLDERS:
        found = []
        try:
            with os.scandir(folder) as it:
                for e in it:
                    if e.name.endswith(".py") and e.is_file():
                        st = e.stat()
                        found.append((e.name, st.st_mtime_ns, st.st_size))
        except OSError:
            pass
        _FOLDERS[folder] = sorted(found)
    return _FOLDERS[folder]


def _reads_vfoadr(path: str) -> bool:
    # a file of the package, or one generated from it (its compiled loops import the core)
    if path.startswith(_PACKAGE + os.sep):
        return True
    import re

    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read(1 << 20)
    except OSError:
        return False
    return re.search(r"^\s*(from|import)\s+vfoadr\b", text, re.MULTILINE) is not None


def dependency_stamp(path: str) -> str | None:
    """The freshness of what a kernel reads beyond its own file, as a hash (None: nothing).

    numba keys a cached kernel by its own file; a kernel that reads another module's layout or
    constants would load old machine code after that module changed (a NaN blow-up until the
    cache files were deleted). For a kernel of vfoadr, or of a module generated from it, the
    stamp of every source in ``vfoadr/core`` (what any kernel can read: the core imports nothing
    above itself) and in the kernel's own folder joins numba's, so such a change recompiles.

    Parameters
    ----------
    path : str
        The kernel's source file.

    Returns
    -------
    str or None
        A hex digest; None for a file that does not read vfoadr (numba's own stamp stands).
    """
    import hashlib

    key = os.path.abspath(path)
    if key not in _STAMPS:
        if not _reads_vfoadr(key):
            _STAMPS[key] = ""
        else:
            folders = {CORE}
            if key.startswith(_PACKAGE + os.sep):
                folders.add(os.path.dirname(key))
            parts = [(f, _folder_stamp(f)) for f in sorted(folders)]
            _STAMPS[key] = hashlib.sha256(repr(parts).encode()).hexdigest()
    return _STAMPS[key] or None


def _install_dependency_keys(caching: Any) -> None:
    # a locator of each kind numba tries, whose freshness stamp is numba's and the stamp of the
    # watched modules the kernel's file imports (first in numba's list: tried before the others)
    impl = caching.CacheImpl
    if getattr(impl, "_vfoadr_keyed", False):
        return
    keyed = []
    for base in list(impl._locator_classes):
        if not issubclass(base, caching._SourceFileBackedLocatorMixin):
            continue

        def get_source_stamp(self: Any, _base: Any = base) -> Any:
            own = _base.get_source_stamp(self)
            deps = dependency_stamp(self._py_file)
            return own if deps is None else (own, deps)

        keyed.append(type(f"Keyed{base.__name__}", (base,), {"get_source_stamp": get_source_stamp}))
    impl._locator_classes = [*keyed, *impl._locator_classes]
    impl._vfoadr_keyed = True


if JIT:
    _fallback = _numba_cache_fallback()
    if _fallback is not None:
        os.environ["NUMBA_CACHE_DIR"] = _fallback  # read by numba at its import, just below
    from numba import njit
    from numba import prange as _prange
    from numba.core import caching as _caching

    def _save_or_skip(save: Callable[..., None]) -> Callable[..., None]:
        # a cache file that cannot be written (a full disk, a file-size limit, a read-only
        # folder) costs the next process a compile; it must not fail this one, whose kernel is
        # compiled in memory already
        def save_overload(self: Any, sig: Any, data: Any) -> None:
            try:
                save(self, sig, data)
            except OSError:
                pass

        save_overload.__wrapped__ = save  # type: ignore[attr-defined]
        return save_overload

    if not hasattr(_caching.Cache.save_overload, "__wrapped__"):
        _caching.Cache.save_overload = _save_or_skip(_caching.Cache.save_overload)  # type: ignore[method-assign]

    _install_dependency_keys(_caching)

    def kernel(fn: F) -> F:
        """Compile ``fn`` with numba (cached on disk, numpy error model)."""
        return cast(F, njit(cache=True, error_model="numpy")(fn))

    def inline_kernel(fn: F) -> F:
        """Compile ``fn`` into its callers (numba IR inlining): no call, no reference counts."""
        return cast(F, njit(cache=True, error_model="numpy", inline="always")(fn))

    def fast_kernel(fn: F) -> F:
        """Compile ``fn`` with sums that may be reordered (SIMD): loops over many terms only.

        NaN and infinity keep their meaning (no ``nnan``/``ninf``); only the order of additions
        and fused multiply-adds may differ from the source's, so results agree with a plain
        evaluation to rounding, not bit for bit.
        """
        return cast(
            F, njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract", "nsz"})(fn)
        )

    def parallel_kernel(fn: F) -> F:
        """Compile ``fn`` with numba, with ``prange`` loops run on all cores."""
        return cast(F, njit(cache=True, parallel=True, error_model="numpy")(fn))

    prange: Any = _prange
else:

    def kernel(fn: F) -> F:
        """Identity: ``VFOADR_JIT=0`` runs the core as plain Python."""
        return fn

    parallel_kernel = inline_kernel = fast_kernel = kernel
    prange = range
