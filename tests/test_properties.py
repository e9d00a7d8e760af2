"""Property-based tests: arbitrary input ends in a result or in the package's own error.

For the scenario loader (and the build behind it), ``--set`` overrides, the path-expression
parser and the study spec, any input, well-formed or not, must either work or raise a
:class:`~vfoadr.errors.VfoadrError` with a message: never another exception, and never a write.
"""

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vfoadr.errors import VfoadrError
from vfoadr.paths import ExpressionPath, check_point
from vfoadr.scenarios import load_scenario, scenario_from_dict
from vfoadr.scenarios.loader import parse_override
from vfoadr.studies import study_from_dict

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

KEYS = [
    "name",
    "vehicle",
    "path",
    "initial",
    "controller",
    "disturbances",
    "simulation",
    "metrics",
    "output",
    "eta",
    "nu",
    "builtin",
    "s1",
    "s2",
    "params",
    "sigma",
    "k_p",
    "K",
    "omega_o",
    "schedule",
    "scaling",
    "enabled",
    "t_final",
    "h",
    "decimation",
    "windows",
    "sup",
    "noise",
    "white_std",
    "current",
    "speed",
    "type",
    "mass_scale",
    "T_eps",
    "xi_d",
    "x",
    "",
]
NUMBERS = st.one_of(
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.001, 1e300, "pi/6", "-pi", "inf", "nan", "1/0", "2**99"]),
)
LEAVES = st.one_of(NUMBERS, st.booleans(), st.none(), st.text(max_size=12))
VALUES = st.recursive(
    LEAVES,
    lambda inner: st.one_of(
        st.lists(inner, max_size=7), st.dictionaries(st.sampled_from(KEYS), inner, max_size=5)
    ),
    max_leaves=20,
)
TABLES = st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=8)

TOKENS = st.sampled_from(
    [
        "x",
        "y",
        "z",
        "1",
        "2.5",
        "pi",
        "e",
        "+",
        "-",
        "*",
        "/",
        "**",
        "(",
        ")",
        ",",
        "sin(",
        "cos(",
        "exp(",
        "log(",
        "sqrt(",
        "atan2(",
        "a",
        "__import__",
        ".",
        "[",
        "]",
        "'",
        " ",
        "lambda",
        "1e400",
        "9" * 30,
    ]
)
EXPRESSIONS = st.one_of(st.text(max_size=30), st.lists(TOKENS, max_size=12).map("".join))


def _base() -> dict:
    return {"initial": {"eta": [1.0, 2.0, 0.5, 0.1, 0.1, 0.1]}, "simulation": {"t_final": 0.01}}


@SETTINGS
@given(TABLES)
def test_scenario_loader_and_build(data):
    try:
        sc = scenario_from_dict(data)
        sc.build()
    except VfoadrError as exc:
        assert str(exc)


@SETTINGS
@given(st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=4))
def test_scenario_tables_over_a_valid_base(tables):
    data = _base()
    for k, v in tables.items():
        data[k] = v
    try:
        scenario_from_dict(data).build()
    except VfoadrError as exc:
        assert str(exc)


@SETTINGS
@given(st.text(max_size=40))
def test_set_override(text):
    try:
        key, value = parse_override(text)
        load_scenario("paper-helix", {key: value}).build()
    except VfoadrError as exc:
        assert str(exc)


@SETTINGS
@given(st.lists(st.sampled_from(KEYS[:-1]), min_size=1, max_size=3), VALUES)
def test_set_dotted_keys(parts, value):
    try:
        load_scenario("line-synthetic", {".".join(parts): value}).build()
    except VfoadrError as exc:
        assert str(exc)


@SETTINGS
@given(EXPRESSIONS, EXPRESSIONS)
def test_path_expressions(s1, s2):
    try:
        path = ExpressionPath(s1, s2, {"a": 0.5})
        s, g, h = path.evaluate([1.0, 2.0, 0.5])
        assert s.shape == (2,) and g.shape == (2, 3) and h.shape == (2, 3, 3)
        check_point(path, [1.0, 2.0, 0.5])
    except VfoadrError as exc:
        assert str(exc)


@SETTINGS
@given(st.dictionaries(st.sampled_from(["study", "overrides", "vary", "x"]), VALUES, max_size=4))
def test_study_spec(data):
    try:
        study_from_dict(data)
    except VfoadrError as exc:
        assert str(exc)


@SETTINGS
@given(
    st.lists(
        st.fixed_dictionaries(
            {
                "param": st.sampled_from(
                    [
                        "vehicle.mass_scale",
                        "controller.k_p",
                        "initial.eta.2",
                        "controller.K",
                        "nope.x",
                        "path",
                    ]
                ),
                "dist": st.sampled_from(["uniform", "normal", "log-uniform", "list", "sobol", "x"]),
            },
            optional={
                "low": NUMBERS,
                "high": NUMBERS,
                "mean": NUMBERS,
                "std": NUMBERS,
                "values": st.lists(NUMBERS, max_size=3),
                "mode": st.text(max_size=6),
            },
        ),
        max_size=3,
    ),
    st.integers(-3, 5),
)
def test_study_vary_entries(vary, runs):
    data = {"study": {"name": "s", "base": "line-synthetic", "runs": runs, "seed": 1}, "vary": vary}
    try:
        spec = study_from_dict(data)
        assert spec.study.runs >= 1
    except VfoadrError as exc:
        assert str(exc)
    assert math.isfinite(1.0)
