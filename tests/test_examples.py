import re
from pathlib import Path

# The tutorials (examples/tutorial_*.py) are executed by the docs build (sphinx-gallery), which
# fails on an error in any of them; here only what the site promises of them is checked.
TUTORIALS = sorted((Path(__file__).parent.parent / "examples").glob("tutorial_*.py"))


def test_every_tutorial_the_index_links_exists_and_states_its_cost():
    index = (Path(__file__).parent.parent / "docs" / "index.md").read_text("utf-8")
    linked = set(re.findall(r"tutorials/(tutorial_\w+)\.rst", index))
    assert linked == {p.stem for p in TUTORIALS}
    assert len(TUTORIALS) == 7
    for p in TUTORIALS:
        text = p.read_text("utf-8")
        assert "Cost here:" in text.split('"""', 2)[1], p.name  # in its introduction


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
