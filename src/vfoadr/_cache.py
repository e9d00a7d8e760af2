"""Where vfoadr keeps what it generates (compiled loops, path functions) between processes."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_dir", "writable_cache_dir"]


def cache_dir() -> Path:
    """Folder of generated code: ``$VFOADR_CACHE_DIR``, else ``$XDG_CACHE_HOME/vfoadr``.

    Returns
    -------
    Path
        The folder (not created here; see :func:`writable_cache_dir`).
    """
    env = os.environ.get("VFOADR_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vfoadr"


def writable_cache_dir() -> Path:
    """:func:`cache_dir`, created; a per-user temporary folder when that cannot be written.

    Returns
    -------
    Path
    """
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if not os.access(folder, os.W_OK):
            raise PermissionError(str(folder))
    except OSError:
        import tempfile

        folder = Path(tempfile.gettempdir()) / f"vfoadr-{os.getuid()}"
        folder.mkdir(parents=True, exist_ok=True)
    return folder
