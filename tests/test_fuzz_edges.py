"""Hypothesis over the edges: argument vectors of every command, doubles in every file's fields.

The work itself (a run, a comparison, a search, a study, the DDS loops) is replaced by a stub that
stops the command once its checks have passed, so each example costs milliseconds and no
closed-loop run happens. Whatever the input, a command ends with a documented exit code, its
message has no traceback, the last guard (70) never fires, and nothing is left in the folder.
"""

import importlib
import os
import tempfile
from contextlib import chdir, redirect_stderr, redirect_stdout
from io import StringIO
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from test_bad_inputs import BASE
from vfoadr.cli import EXIT_CODES, main
from vfoadr.compare.spec import ComparisonSpec
from vfoadr.errors import VfoadrError
from vfoadr.robot.config import NodeConfig
from vfoadr.studies import study_from_dict

STUDY = '[study]\nname = "s"\nbase = "s.toml"\nruns = 2\n'


class Reached(KeyboardInterrupt):
    """The command passed its checks and reached its work (stopped here: exit 130)."""


def _reached(*a, **k):
    raise Reached


#: (module, attribute) of the work each command would start after its checks.
WORK = [
    ("vfoadr.scenarios", "run_scenario"),
    ("vfoadr.compare", "compare"),
    ("vfoadr.tune.tuner", "tune"),
    ("vfoadr.studies", "run_study"),
    ("vfoadr.robot.dds", "require_cyclonedds"),
    ("vfoadr.robot.sil", "run_sil"),
    ("vfoadr.paths", "check_path"),
]

DOUBLE_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True).map(repr),
    st.sampled_from(["5e-324", "-5e-324", "1e308", "-1e308", "1e309", "nan", "-0", "0", "1"]),
    st.integers(min_value=-(2**64), max_value=2**64).map(str),
)
# a real argv never holds NUL; everything else may come
TEXT = st.text(st.characters(blacklist_characters="\x00"), max_size=12)
HOSTILE = st.sampled_from(
    ["", "..", "../x", "/", "/dev/null", "-", "--", "a b", "x" * 300, "é", "s.toml", "st.toml"]
)
VALUE = st.one_of(DOUBLE_TEXT, TEXT, HOSTILE)

OPTIONS = {
    "run": ["--set", "--engine", "-o", "--mcap"],
    "compare": ["--controllers", "--threshold", "--set", "-o", "--study", "--engine",
                "--draws"],
    "tune": ["--params", "--popsize", "--maxiter", "--budget", "--seed", "--effort-weight",
             "--stop-penalty", "--draws", "--study", "--sensors", "--set", "-o"],
    "node": ["--timeout", "--duration", "--domain", "--pose-topic", "--frames", "--mcap",
             "--set"],
    "sim-node": ["--wait", "--mode", "--result", "--mcap", "--domain", "--world-frame"],
    "sil": ["--tolerance", "--mode", "--domain", "--input"],
    "study run": ["--executor", "--scheduler", "--workers", "--timeout", "-o"],
    "check-path": ["--n", "--sigma", "--s1", "--s2", "--param"],
    "schema": ["-o"],
}  # fmt: skip
SETS = st.sampled_from(
    ["simulation.h", "simulation.t_final", "simulation.decimation", "controller.k_p",
     "controller.u_d", "controller.K", "initial.eta", "name", "sensors.scale"]
)  # fmt: skip
FUZZ = settings(
    # CI keeps it short; VFOADR_FUZZ_EXAMPLES=2000 for a longer hunt
    max_examples=int(os.environ.get("VFOADR_FUZZ_EXAMPLES", "80")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


@st.composite
def argvs(draw):
    command = draw(st.sampled_from(sorted(OPTIONS)))
    argv = command.split()
    target = {"study run": "st.toml", "check-path": "helix", "schema": None}.get(command, "s.toml")
    if target is not None:
        argv.append(draw(st.one_of(st.just(target), HOSTILE)))
    for opt in draw(st.lists(st.sampled_from(OPTIONS[command]), max_size=3)):
        if opt == "--set":
            argv += [opt, f"{draw(SETS)}={draw(VALUE)}"]
        else:
            argv += [opt, draw(VALUE)]
    return argv


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


@FUZZ
@given(argvs())
def test_any_argument_vector_ends_cleanly(argv):
    with pytest.MonkeyPatch.context() as mp, tempfile.TemporaryDirectory() as tmp:
        for module, name in WORK:
            mp.setattr(importlib.import_module(module), name, _reached)
        mp.setenv("VFOADR_CRASH_DIR", tmp)
        root = Path(tmp) / "w"
        root.mkdir()
        (root / "s.toml").write_text(BASE)
        (root / "st.toml").write_text(STUDY)
        before = _tree(root)
        out, err = StringIO(), StringIO()
        with chdir(root), redirect_stdout(out), redirect_stderr(err):
            rc = main(argv)
        text = out.getvalue() + err.getvalue()
        assert rc in EXIT_CODES and rc != 70, (argv, text)
        assert "Traceback" not in text, (argv, text)
        if rc == 2:
            assert err.getvalue().strip(), argv  # a message says why
        if rc != 0:  # nothing left behind by a refused command
            assert _tree(root) == before, (argv, _tree(root) - before)
        # an explicit output path (-o ../x) may lie beside the working folder: that is the user's
        # choice; a crash report never may
        assert not [n for n in os.listdir(tmp) if n.startswith("vfoadr-crash")], "a crash report"


# --- doubles in the fields of studies, comparisons and node configurations ------------------------

DOUBLES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True),
    st.sampled_from([5e-324, 1e-300, 1e308, -1e308]),
    st.integers(min_value=-(2**70), max_value=2**70),
)
FIELDS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FIELDS
@given(
    st.sampled_from(["runs", "seed", "chunk", "series_every"]),
    DOUBLES,
    st.sampled_from(["low", "high", "mean", "std"]),
    DOUBLES,
)
def test_study_fields_take_any_double(header_key, header_value, vary_key, vary_value):
    vary = {"param": "vehicle.mass_scale", "dist": "uniform", "low": 0.8, "high": 1.2}
    if vary_key in ("mean", "std"):
        vary = {"param": "vehicle.mass_scale", "dist": "normal", "mean": 1.0, "std": 0.1}
    vary[vary_key] = vary_value
    data = {
        "study": {"name": "s", "base": "line-synthetic", "runs": 2, header_key: header_value},
        "vary": [vary],
    }
    try:
        study_from_dict(data, source="s")
    except VfoadrError as exc:
        assert "Traceback" not in str(exc) and str(exc)


@FIELDS
@given(DOUBLES, DOUBLES, st.sampled_from(["timeout", "domain"]))
def test_comparison_and_node_fields_take_any_double(threshold, node_value, node_key):
    from pydantic import ValidationError

    try:
        ComparisonSpec.model_validate({"scenario": "paper-helix", "threshold": threshold})
    except ValidationError:
        pass  # load_comparison turns it into one line (the table tests check the line)
    else:
        assert 0 < threshold <= 1e6
    try:
        NodeConfig.model_validate({"scenario": "s.toml", "node": {node_key: node_value}})
    except ValidationError:
        pass
    else:
        if node_key == "timeout":
            assert 0 < node_value <= 1e6
        else:
            assert 0 <= node_value <= 232 and node_value == int(node_value)
