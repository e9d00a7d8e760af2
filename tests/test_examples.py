import os
import subprocess
import sys
from pathlib import Path

import pytest

# The tutorials (examples/tutorial_*.py) are executed by the docs build (sphinx-gallery), which
# fails on an error in any of them; the other example scripts run here.
EXAMPLES = sorted(
    p
    for p in (Path(__file__).parent.parent / "examples").glob("*.py")
    if not p.name.startswith("tutorial_")
)


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script):
    env = dict(os.environ, VFOADR_EXAMPLE_T="30", MPLBACKEND="Agg")
    out = subprocess.run(
        [sys.executable, str(script)], env=env, capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip()


def test_readme_python_snippet_runs(capsys):
    # the README's Python block, as printed (shortened horizon)
    text = (Path(__file__).parent.parent / "README.md").read_text("utf-8")
    block = text.split("<!-- python-example -->\n```python\n", 1)[1].split("```", 1)[0]
    block = block.replace("t_final=60.0", "t_final=2.0")
    ns: dict = {}
    exec(compile(block, "README.md", "exec"), ns)
    assert ns["result"].status == "completed"
    assert ns["tau"].shape == (6,)
    printed = capsys.readouterr().out
    assert "‖e_p‖" in printed and "nan" not in printed  # its metrics, over windows in the run
