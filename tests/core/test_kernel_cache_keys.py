"""A cached kernel recompiles when a module it reads changes, not only its own file."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from vfoadr.core import _jit

pytestmark = pytest.mark.skipif(not _jit.JIT, reason="the compiled core only")

SCRIPT = textwrap.dedent(
    """
    import sys
    import vfoadr.core._jit as j
    j.CORE = sys.argv[1]  # a stand-in for vfoadr/core: the layouts the kernel reads
    sys.path[:0] = [sys.argv[1], sys.argv[2]]
    import kmod
    print(kmod.f(), sum(kmod.f.stats.cache_hits.values()))
    """
)


def _run(tmp: Path) -> tuple[int, int]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp / "nc")}
    p = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(tmp / "lay"), str(tmp / "k")],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    value, hits = p.stdout.split()
    return int(value), int(hits)


def test_a_changed_layout_recompiles_the_kernel_that_reads_it(tmp_path):
    (tmp_path / "lay").mkdir()
    (tmp_path / "k").mkdir()
    consts = tmp_path / "lay" / "consts.py"
    consts.write_text("N = 3\n")
    (tmp_path / "k" / "kmod.py").write_text(
        "from vfoadr.core._jit import kernel\nfrom consts import N\n\n\n"
        "@kernel\ndef f():\n    return N\n"
    )
    assert _run(tmp_path) == (3, 0)  # compiled
    assert _run(tmp_path) == (3, 1)  # loaded from the cache
    consts.write_text("N = 5\n")  # the layout changes; the kernel's own file does not
    st = consts.stat()
    os.utime(consts, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    assert _run(tmp_path) == (5, 0)  # recompiled, not the old machine code
    assert _run(tmp_path) == (5, 1)


def test_a_file_that_does_not_read_vfoadr_keeps_numbas_own_stamp(tmp_path):
    f = tmp_path / "plain.py"
    f.write_text("import math\n")
    assert _jit.dependency_stamp(str(f)) is None
    assert _jit.dependency_stamp(_jit.__file__) is not None
