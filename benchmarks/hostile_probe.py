"""A hostile-input probe of the whole ``vfoadr`` CLI: how many inputs end cleanly.

Each case runs ``python -m vfoadr`` as a process in its own scratch folder, next to a folder it
must not touch (``outside/``) and holding an earlier run it must not delete
(``vfoadr-out/previous``). A case is clean when:

- the exit code is documented (``vfoadr.cli.EXIT_CODES``) and is not 70 (the last guard: a bug);
- nothing says ``Traceback`` or ``Exception ignored``; a refusal (2) says why on stderr;
- nothing outside the scratch folder changed, the earlier run is intact, and a command refused
  (any code but 0, 1 and 74: 1 means the work ran, a study keeps its rows; 74 means one output
  failed, and those written before it are whole) left no new file behind;
- no input changed: every file and link the case began with (outside the output root) has the
  same content, and a link is still a link to the same place;
- nothing half-written is visible: no temporary sibling (a name starting with ``.``) is left;
- it ends within the time limit (no hang on a pipe).

A case may send a signal (SIGTERM, SIGHUP, SIGINT) once the command is under way, run under a
shell prefix (``ulimit -f``), and add a check of its own (an MCAP log that must be whole).

A library case runs a Python snippet instead (the stateful controller's ``update`` given hostile
arguments): clean when it exits 0, each call refused with one of the package's errors or
accepted with 6 finite numbers (the same as the plain call's, where one is given).

Run: ``python benchmarks/hostile_probe.py [--jobs 2] [--show-clean] [--third | --fourth]``;
prints each unclean case and the clean percentage.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: A 10-step scenario (the run cases stay short).
_LINES = ['name = "t"', "[vehicle]", 'name = "paper-ellipsoid"', "[path]", 'builtin = "helix"']
_LINES += ["[initial]", "eta = [1.0, 2.0, 0.5, 0.1, 0.1, 0.1]", "[simulation]", "t_final = 0.01"]
BASE = "\n".join(_LINES) + "\n"
STUDY = """[study]
name = "s"
base = "s.toml"
runs = 2
seed = 1
[[vary]]
param = "vehicle.mass_scale"
dist = "uniform"
low = 0.8
high = 1.2
"""


@dataclass
class Case:
    name: str
    argv: list[str] | str  # a str runs through the shell (redirections)
    files: dict[str, str | bytes] = field(default_factory=dict)
    env: dict[str, str] = field(default_factory=dict)
    setup: Callable[[Path], None] | None = None
    #: a signal sent ``after`` seconds into the command (the command must be under way)
    signal: int | None = None
    after: float = 6.0
    #: a shell prefix (``ulimit -f 20;``): the command runs through the shell
    prefix: str = ""
    #: new files are allowed after a non-zero exit (a study keeps its finished runs)
    keeps: bool = False
    #: an extra check of the scratch folder after the command: a problem, or None
    check: Callable[[Path], str | None] | None = None
    #: a Python snippet run after :data:`LIBRARY` (a library case: clean only with exit 0)
    code: str | None = None


def _fifo(name: str) -> Callable[[Path], None]:
    return lambda d: os.mkfifo(d / name)


def _link(target: str, name: str) -> Callable[[Path], None]:
    return lambda d: os.symlink(target, d / name)


def _mkdir(*names: str) -> Callable[[Path], None]:
    def make(d: Path) -> None:
        for n in names:
            (d / n).mkdir(parents=True, exist_ok=True)

    return make


def _mcap_whole(name: str) -> Callable[[Path], str | None]:
    # the node's log after a stop: a file with its summary, readable by the mcap library
    def check(d: Path) -> str | None:
        f = d / name
        if not f.is_file():
            return f"no {name}"
        try:
            from mcap.reader import make_reader
        except ImportError:
            return None
        try:
            with open(f, "rb") as fh:
                summary = make_reader(fh).get_summary()
        except Exception as exc:
            return f"{name} unreadable ({type(exc).__name__})"
        return None if summary is not None else f"{name} has no summary"

    return check


LONG = BASE.replace("t_final = 0.01", "t_final = 600.0")
LONG_STUDY = STUDY.replace("runs = 2", "runs = 400")
APART = BASE.replace('builtin = "helix"', 's1 = "z - x**2 - 10"\ns2 = "z + y**2 + 10"')
RQ = ["run", "s.toml", "-q", "--no-figures"]
NOISY = ["--set", "sensors.suite=mocap"]


def third_round() -> list[Case]:
    """Classes of the third round: outputs onto inputs, the system's errors, signals, names."""
    import signal as sg

    out: list[Case] = []
    # outputs never destroy inputs or each other
    out += [
        Case("mcap onto the scenario", [*RQ, "--mcap", "s.toml"]),
        Case("mcap onto the scenario by ./x/..", [*RQ, "--mcap", "x/../s.toml"],
             setup=_mkdir("x")),
        Case("mcap onto a link to the scenario", [*RQ, "--mcap", "a.mcap"],
             setup=_link("s.toml", "a.mcap")),
        Case("mcap onto the run's results.nc", [*RQ, "--mcap", "vfoadr-out/t/results.nc"]),
        Case("mcap inside -o", [*RQ, "-o", "o", "--mcap", "o/x.mcap"]),
        Case("rosbag is the run folder", [*RQ, "--rosbag", "vfoadr-out/t"]),
        Case("rosbag is -o", [*RQ, "-o", "o", "--rosbag", "o"]),
        Case("mcap and rosbag one name", [*RQ, "--mcap", "a", "--rosbag", "a"]),
        Case("rosbag a dangling link", [*RQ, "--rosbag", "bag"], setup=_link("nowhere", "bag")),
        Case("rosbag an existing folder", [*RQ, "--rosbag", "bag"], setup=_mkdir("bag")),
        Case("out a dangling link", [*RQ, "-o", "dl"], setup=_link("nowhere", "dl")),
        Case("out a link to a folder here", [*RQ, "-o", "ln"],
             setup=lambda d: (_mkdir("real")(d), _link("real", "ln")(d))),
        Case("out a link to the scenario", [*RQ, "-o", "ln"], setup=_link("s.toml", "ln")),
        Case("out the scenario file", [*RQ, "-o", "s.toml"]),
        Case("out holds the scenario", ["run", "sub/s.toml", "-q", "--no-figures", "-o", "sub"],
             files={"sub/s.toml": BASE}),
        Case("out the folder above", [*RQ, "-o", "../work"]),
        Case("seeds out dot", [*RQ, *NOISY, "--seeds", "2", "-o", "."]),
        Case("seeds out holds the scenario", ["run", "sub/s.toml", "-q", *NOISY, "--seeds", "2",
                                              "-o", "sub"], files={"sub/s.toml": BASE}),
        Case("study out dot", ["study", "run", "st.toml", "-q", "-o", "."]),
        Case("study out holds the study", ["study", "run", "sub/st.toml", "-q", "-o", "sub"],
             files={"sub/st.toml": STUDY, "sub/s.toml": BASE}),
        Case("compare out dot", ["compare", "s.toml", "-q", "--no-figures", "-o", "."]),
        Case("compare out holds the study", ["compare", "s.toml", "-q", "--study", "sub/st.toml",
                                             "-o", "sub"],
             files={"sub/st.toml": STUDY, "sub/s.toml": BASE}),
        Case("tune out dot", ["tune", "s.toml", "-q", "-o", "."]),
        Case("tune out holds the scenario", ["tune", "sub/s.toml", "-q", "-o", "sub"],
             files={"sub/s.toml": BASE}),
        Case("node mcap onto the scenario", ["node", "s.toml", "--mcap", "s.toml"]),
        Case("sim-node result onto the scenario", ["sim-node", "s.toml", "--result", "s.toml"]),
        Case("sim-node result and mcap one name", ["sim-node", "s.toml", "--result", "a",
                                                   "--mcap", "a"]),
    ]  # fmt: skip
    # errors the operating system returns while writing
    lim = "ulimit -f 20;"
    out += [
        Case("run under ulimit -f", "run s.toml -q --no-figures -o o", prefix=lim),
        Case("run over an earlier run under ulimit -f", "run s.toml -q --no-figures -o "
             "vfoadr-out/previous", prefix=lim),
        Case("run --mcap under ulimit -f", "run s.toml -q --no-figures -o o --mcap m.mcap",
             prefix="ulimit -f 30;", keeps=True),
        Case("seeds under ulimit -f", "run s.toml -q --set sensors.suite=mocap --seeds 2 -o o",
             prefix="ulimit -f 1;"),
        Case("study under ulimit -f", "study run st.toml -q --no-figures --executor serial -o o",
             prefix="ulimit -f 2;", keeps=True),
        Case("compare under ulimit -f", "compare s.toml -q --no-figures -o o",
             prefix="ulimit -f 0;"),
        Case("schema under ulimit -f", "schema -o sc.json", prefix="ulimit -f 1;"),
        Case("run -o under /proc", [*RQ, "-o", "/proc/vfoadr-x"]),
        Case("run --mcap under /proc", [*RQ, "--mcap", "/proc/self/vfoadr.mcap"]),
        Case("run -o under /sys", [*RQ, "-o", "/sys/vfoadr-x"]),
        Case("schema -o under /proc", ["schema", "-o", "/proc/vfoadr.json"]),
    ]  # fmt: skip
    # environment variables the project or its libraries read
    out += [
        Case("NUMBA_DISABLE_JIT=1", RQ, env={"NUMBA_DISABLE_JIT": "1"}),
        Case("NUMBA_NUM_THREADS=0", RQ, env={"NUMBA_NUM_THREADS": "0"}),
        Case("NUMBA_NUM_THREADS=-1", RQ, env={"NUMBA_NUM_THREADS": "-1"}),
        Case("NUMBA_NUM_THREADS=abc", RQ, env={"NUMBA_NUM_THREADS": "abc"}),
        Case("NUMBA_CACHE_DIR under /proc", RQ, env={"NUMBA_CACHE_DIR": "/proc/x"}),
        Case("VFOADR_CACHE_DIR a file", RQ, env={"VFOADR_CACHE_DIR": "s.toml"}),
        Case("VFOADR_CACHE_DIR under /proc", RQ, env={"VFOADR_CACHE_DIR": "/proc/x"}),
        Case("XDG_CACHE_HOME relative", RQ, env={"XDG_CACHE_HOME": "rel"}),
        Case("VFOADR_CRASH_DIR a file", ["run", "nope.toml"], env={"VFOADR_CRASH_DIR": "s.toml"}),
        Case("ROS_DOMAIN_ID=abc", ["node", "s.toml", "--duration", "1"],
             env={"ROS_DOMAIN_ID": "abc"}),
        Case("ROS_DOMAIN_ID=999", ["node", "s.toml", "--duration", "1"],
             env={"ROS_DOMAIN_ID": "999"}),
        Case("ROS_DOMAIN_ID superscript", ["node", "s.toml", "--duration", "1"],
             env={"ROS_DOMAIN_ID": "\u00b2"}),
        Case("CYCLONEDDS_URI garbage", ["node", "s.toml", "--duration", "1"],
             env={"CYCLONEDDS_URI": "<CycloneDDS><Domain><Nope/></Domain>"}),
        Case("CYCLONEDDS_URI missing file", ["node", "s.toml", "--duration", "1"],
             env={"CYCLONEDDS_URI": "file:///nonexistent/cyclone.xml"}),
    ]  # fmt: skip
    # names checked by the rules of the system that uses them
    node = ["node", "s.toml", "--duration", "1"]
    out += [
        Case("node name trailing newline", [*node, "--name", "vfoadr\n"]),
        Case("node namespace trailing newline", [*node, "--namespace", "/auv\n"]),
        Case("node topic trailing newline", [*node, "--pose-topic", "/odom\n"]),
        Case("node topic the wrench topic", [*node, "--pose-topic", "/vfoadr/wrench"]),
        Case("node topic token from a digit", [*node, "--pose-topic", "/1odom"]),
        Case("node topic trailing slash", [*node, "--wrench-topic", "/w/"]),
        Case("node name with a dash", [*node, "--name", "vf-oadr"]),
        Case("node namespace relative", [*node, "--namespace", "auv"]),
        Case("node domain 233", [*node, "--domain", "233"]),
        Case("sim-node topic trailing newline", ["sim-node", "s.toml", "--pose-topic", "/o\n"]),
    ]  # fmt: skip
    # calls and configurations that contradict themselves; bounds that mean something
    out += [
        Case("surfaces that never meet", ["run", "a.toml", "-q", "--no-figures"],
             files={"a.toml": APART}),
        Case("crawl floor 1e4 m/s", [*RQ, "--set", "watch.crawl_speed=1e4"]),
        Case("tune speed floor 1e4 m/s", ["tune", "s.toml", "-q", "--min-speed", "1e4"]),
        Case("tune speed floor nan", ["tune", "s.toml", "-q", "--min-speed", "nan"]),
        Case("tune draws above the study's runs", ["tune", "s.toml", "-q", "--study", "st.toml",
                                                   "--draws", "50"]),
        Case("compare draws above the study's runs", ["compare", "s.toml", "-q", "--study",
                                                      "st.toml", "--draws", "50"]),
        Case("study varies the sensor seed", ["study", "run", "v.toml", "-q", "--no-figures",
                                              "--executor", "serial", "-o", "o"],
             files={"v.toml": STUDY.replace('[[vary]]\nparam = "vehicle.mass_scale"\n'
                                            'dist = "uniform"\nlow = 0.8\nhigh = 1.2\n',
                                            '[overrides]\n"sensors.suite" = "mocap"\n[[vary]]\n'
                                            'param = "sensors.seed"\ndist = "list"\n'
                                            'values = [3, 4]\n')}),
    ]  # fmt: skip
    # control characters that a message would echo (one line, no terminal escapes)
    nl_study = STUDY.replace('base = "s.toml"', 'base = "s.toml\\n"')
    out += [
        Case("scenario name with a newline", ["run", "s.toml\n"]),
        Case("scenario name with an escape", ["run", "\x1b[2Jx.toml"]),
        Case("out with a newline and a clash", [*RQ, "-o", "o\nx", "--mcap", "o\nx/m.mcap"]),
        Case("study base with a newline", ["study", "run", "st.toml", "-q"],
             files={"st.toml": nl_study}),
        Case("set key with a newline", [*RQ, "--set", "controller.k_p\n=1"]),
        Case("set value with an escape", [*RQ, "--set", "name='\x1b]0;x\x07'"]),
        Case("compare file with a carriage return", ["compare", "c\r.toml"]),
    ]  # fmt: skip
    # streams a command writes to, failing
    out += [
        Case("bad input, stderr full", "run nope.toml 2>/dev/full"),
        Case("run, stderr full", "run s.toml -q --no-figures -o o 2>/dev/full"),
        Case("run, stdout and stderr full", "run s.toml --no-figures -o o >/dev/full 2>&1"),
        Case("seeds, stdout full", "run s.toml --set sensors.suite=mocap --seeds 2 -o o "
             ">/dev/full"),
        Case("compare, stdout full", "compare s.toml --no-figures -o o >/dev/full"),
        Case("study, stdout closed", "study run st.toml --no-figures --executor serial -o o >&-"),
    ]  # fmt: skip
    # every stop a supervisor can send
    slow = ["--engine", "python", "--no-figures", "-o", "o"]
    for sig in (sg.SIGTERM, sg.SIGHUP):
        n = sg.Signals(sig).name
        out += [
            Case(f"run {n}", ["run", "l.toml", *slow], files={"l.toml": LONG}, signal=sig),
            Case(f"run --seeds {n}", ["run", "l.toml", "-q", *NOISY, "--seeds", "4", "-o", "o"],
                 files={"l.toml": LONG}, signal=sig),
            Case(f"study {n}", ["study", "run", "ls.toml", "-q", "--no-figures", "--executor",
                                "serial", "-o", "o"], files={"ls.toml": LONG_STUDY},
                 signal=sig, keeps=True),
            Case(f"compare {n}", ["compare", "l.toml", "-q", "--no-figures", "-o", "o"],
                 files={"l.toml": LONG}, signal=sig),
            Case(f"tune {n}", ["tune", "l.toml", "-q", "-o", "o"], files={"l.toml": LONG},
                 signal=sig),
            Case(f"node --mcap {n}", ["node", "s.toml", "--mcap", "n.mcap", "-q"], signal=sig,
                 keeps=True, check=_mcap_whole("n.mcap"), after=8.0),
        ]  # fmt: skip
    return out


#: The prelude of a library case: ``probe(call, clean=None, sets=())`` calls
#: ``call(controller, eta)`` on a fresh :class:`vfoadr.control.VfoAdrController` of the paper
#: scenario (``sets``: overrides) at its start pose ``eta``. A refusal is one of the package's
#: errors, with a one-line message; an accepted call returns Γτ, 6 finite numbers, and (given
#: ``clean``, the same call with a plain input) the same numbers as the plain call. Anything else
#: (another exception, a wrong result) is a traceback: the case is not clean.
LIBRARY = """
import fractions, numpy as np
from vfoadr.control import VfoAdrController
from vfoadr.errors import VfoadrError
from vfoadr.scenarios import load_scenario, parse_overrides

def controller(sets):
    b = load_scenario("paper-helix", parse_overrides(list(sets))).build()
    eta = np.array(b.eta0, dtype=float)
    return VfoAdrController(b.params, b.path, b.vehicle.gamma, eta), eta

def probe(call, clean=None, sets=()):
    c, eta = controller(sets)
    try:
        out = call(c, eta)
    except VfoadrError as exc:
        assert str(exc) and "\\n" not in str(exc), repr(exc)
        print("refused:", str(exc)[:120])
        return
    out = np.asarray(out)
    assert type(out) is np.ndarray and out.shape == (6,) and np.isfinite(out).all(), out
    if clean is not None:
        c2, eta2 = controller(sets)
        ref = clean(c2, eta2)
        assert np.array_equal(out, ref), (out, ref)
    print("accepted", out[:2])
"""
#: the velocity-aided observer, reading ACCEL (SPEC §21)
_AIDED = ("controller.observer=2", "controller.accel_bandwidth=0.5")


def fourth_round() -> list[Case]:
    """Classes no round had: the stateful controller's inputs, the robot faces' stops in their
    start-up, their logs under a file-size limit, odd output files and node configurations."""
    import signal as sg

    up = "c.update(eta, 0.0)"

    def lib(name: str, call: str, clean: str | None = None, sets: tuple[str, ...] = ()) -> Case:
        c = f"lambda c, eta: {clean}" if clean else "None"
        code = f"probe(lambda c, eta: {call}, {c}, {sets!r})"
        return Case(f"update: {name}", [], code=code)

    out: list[Case] = [
        # arrays of another dtype, shape, ordering or class than float64 (6,)
        lib("eta float32", "c.update(eta.astype(np.float32), 0.0)",
            "c.update(eta.astype(np.float32).astype(float), 0.0)"),
        lib("eta big-endian", "c.update(eta.astype('>f8'), 0.0)", up),
        lib("eta long double", "c.update(eta.astype(np.longdouble), 0.0)", up),
        lib("eta float16", "c.update(eta.astype(np.float16), 0.0)",
            "c.update(eta.astype(np.float16).astype(float), 0.0)"),
        lib("eta strided view", "c.update(np.repeat(eta, 2)[::2], 0.0)", up),
        lib("eta Fortran column", "c.update(np.asfortranarray(np.tile(eta, (3, 1)).T)[:, 1], 0.0)",
            up),
        lib("eta read-only", "c.update(np.frombuffer(eta.tobytes()), 0.0)", up),
        lib("eta memoryview", "c.update(memoryview(eta.copy()), 0.0)", up),
        lib("eta np.matrix", "c.update(np.matrix(eta), 0.0)"),
        lib("eta column (6, 1)", "c.update(eta[:, None], 0.0)"),
        lib("eta a subclass of ndarray", "c.update(eta.view(type('A', (np.ndarray,), {})), 0.0)",
            up),
        lib("eta a masked array, one masked", "c.update(np.ma.array(eta, mask=[1, 0, 0, 0, 0, 0]),"
            " 0.0)"),
        lib("eta a masked array, none masked", "c.update(np.ma.array(eta), 0.0)", up),
        lib("eta structured", "c.update(np.zeros(6, dtype=[('a', 'f8')]), 0.0)"),
        lib("eta complex", "c.update(eta.astype(complex), 0.0)"),
        lib("eta timedelta", "c.update(np.zeros(6, 'm8[s]'), 0.0)"),
        lib("eta object array", "c.update(np.array(list(eta), dtype=object), 0.0)"),
        lib("eta ints beyond 64 bits", "c.update([2**70] * 6, 0.0)"),
        lib("eta a generator", "c.update((x for x in eta), 0.0)"),
        # huge and denormal numbers
        lib("eta 1e308", "c.update(np.full(6, 1e308), 0.0)"),
        lib("eta denormal offsets", "c.update(eta + 5e-324, 0.0)", up),
        lib("t 1e300", "c.update(eta, 1e300)"),
        lib("t a 0-d array", "c.update(eta, np.array(0.0))"),
        lib("t a Fraction", "c.update(eta, fractions.Fraction(1, 3))"),
        lib("t a float subclass", "c.update(eta, type('F', (float,), {})(0.0))", up),
        lib("t float32 nan", "c.update(eta, np.float32('nan'))"),
        lib("t datetime64", "c.update(eta, np.datetime64(0, 's'))"),
        # nu where not needed, accel (shape (3,), finite)
        lib("nu given where not needed", "c.update(eta, 0.0, nu=np.zeros(6))"),
        lib("nu of 7 where not needed", "c.update(eta, 0.0, nu=np.zeros(7))"),
        lib("nu missing with the aided observer", "c.update(eta, 0.0, accel=[0, 0, 9.81])",
            sets=_AIDED),
        lib("accel aided", "c.update(eta, 0.0, nu=np.zeros(6), accel=[0.0, 0.0, 9.81])",
            sets=_AIDED),
        lib("accel shape (6,)", "c.update(eta, 0.0, nu=np.zeros(6), accel=np.zeros(6))",
            sets=_AIDED),
        lib("accel (3, 1)", "c.update(eta, 0.0, nu=np.zeros(6), accel=np.zeros((3, 1)))",
            sets=_AIDED),
        lib("accel nan", "c.update(eta, 0.0, nu=np.zeros(6), accel=[0, 0, np.nan])", sets=_AIDED),
        lib("accel inf", "c.update(eta, 0.0, nu=np.zeros(6), accel=[0, 0, np.inf])", sets=_AIDED),
        lib("accel strings", "c.update(eta, 0.0, nu=np.zeros(6), accel=['0', '0', '9.8'])",
            sets=_AIDED),
        lib("accel booleans", "c.update(eta, 0.0, nu=np.zeros(6), accel=[True] * 3)", sets=_AIDED),
        lib("accel masked", "c.update(eta, 0.0, nu=np.zeros(6), accel=np.ma.array([0, 0, 9.81], "
            "mask=[0, 1, 0]))", sets=_AIDED),
        lib("accel 1e308", "c.update(eta, 0.0, nu=np.zeros(6), accel=[1e308] * 3)", sets=_AIDED),
        lib("accel without the aided observer", "c.update(eta, 0.0, accel=[0.0, 0.0, 9.81])", up),
    ]  # fmt: skip
    # stops in the robot faces' start-up (imports, the controller loaded, DDS coming up)
    for sig, n in ((sg.SIGTERM, "SIGTERM"), (sg.SIGHUP, "SIGHUP"), (sg.SIGINT, "SIGINT")):
        out += [
            Case(f"node start-up {n}", ["node", "s.toml", "--mcap", "n.mcap", "-q"], signal=sig,
                 after=0.9, keeps=True),
            Case(f"sim-node start-up {n}", ["sim-node", "s.toml", "--result", "r.nc", "-q"],
                 signal=sig, after=0.9, keeps=True),
            Case(f"sil start-up {n}", ["sil", "s.toml", "-q"], signal=sig, after=1.2),
        ]  # fmt: skip
    # the node's log under a file-size limit, and odd output files
    node = ["node", "s.toml", "--duration", "1", "-q"]
    out += [
        Case("node --mcap under ulimit -f 0", "node s.toml --duration 1 -q --mcap n.mcap",
             prefix="ulimit -f 0;"),
        Case("node --mcap a named pipe", [*node, "--mcap", "p.mcap"], setup=_fifo("p.mcap")),
        Case("node --mcap a folder", [*node, "--mcap", "d"], setup=_mkdir("d")),
        Case("node --mcap with a trailing slash", [*node, "--mcap", "n.mcap/"]),
        Case("node --mcap in a missing folder", [*node, "--mcap", "no/n.mcap"]),
        Case("node config naming itself", ["node", "n.toml", "--duration", "1"],
             files={"n.toml": 'scenario = "n.toml"\n'}),
        Case("node config its scenario a folder", ["node", "n.toml", "--duration", "1"],
             files={"n.toml": 'scenario = "d"\n'}, setup=_mkdir("d")),
    ]  # fmt: skip
    return out


#: The prelude of a library call case: ``refused(call)`` runs ``call()``; clean when it returns or
#: raises one of the package's errors (or a ``TypeError``, ``ValueError``, or a ``KeyError`` of a
#: mapping) with a one-line message that names no framework.
API = """
import math, pathlib, numpy as np
import vfoadr as vf
from vfoadr.errors import VfoadrError

def refused(call):
    try:
        got = call()
    except (VfoadrError, TypeError, ValueError, KeyError) as exc:
        text = str(exc)
        assert text and "\\n" not in text and "Traceback" not in text, repr(exc)
        assert "pydantic" not in text and "numba" not in text, text
        print("refused:", type(exc).__name__, text[:160])
        return
    print("accepted:", repr(got)[:120])
"""


def fifth_round() -> list[Case]:
    """Classes no round had: numbers and values of other kinds than a number where one is meant
    (TOML dates, tables, arrays of tables, unicode digits), path expressions that are defined
    but not usable where the vehicle starts, waypoint lists that degenerate, study and tuning
    sizes at the edge of memory, abbreviated and repeated options, the library's front door given
    the wrong kinds, and environment variables of the locale and terminal."""
    run = ["run", "s.toml", "-q", "--no-figures"]

    def api(name: str, call: str) -> Case:
        return Case(f"api: {name}", [], code=f"refused(lambda: {call})")

    def on_path(name: str, table: str) -> Case:
        # a short run of BASE with its [path] table replaced
        files = {"p.toml": BASE.replace('builtin = "helix"', table)}
        return Case(name, ["run", "p.toml", "-q", "--no-figures"], files=files)

    def route(x: list[int], y: list[int], z: list[int]) -> str:
        return f"[path.waypoints]\nx = {x}\ny = {y}\nz = {z}"

    study = STUDY.replace("runs = 2", "runs = {runs}")
    out: list[Case] = [
        # values of another kind where a number, a table or a list is meant
        Case("set a TOML date as the horizon", [*run, "--set", "simulation.t_final=1979-05-27"]),
        Case("set a TOML time as the step", [*run, "--set", "simulation.h=07:32:00"]),
        Case("set an inline table as a gain", [*run, "--set", "controller.k_p={a = 1}"]),
        Case("set a list as a gain", [*run, "--set", "controller.k_p=[1, 2]"]),
        Case("set a bool as a gain", [*run, "--set", "controller.k_p=true"]),
        Case("set a table onto a value", [*run, "--set", "simulation.h.x=1"]),
        Case("set a whole table", [*run, "--set", "simulation={t_final = 0.02}"]),
        Case("set full-width digits", [*run, "--set", "controller.k_p='\uff13'"]),
        Case("set superscript digits", [*run, "--set", "controller.k_p='\u00b2'"]),
        Case("set Arabic-Indic digits", [*run, "--set", "controller.k_p='\u0663'"]),
        Case("set a number with underscores", [*run, "--set", "controller.k_p='1_0'"]),
        Case("set a hex float", [*run, "--set", "controller.k_p=0x10"]),
        Case("set a negative zero step", [*run, "--set", "simulation.h=-0.0"]),
        Case("set a subnormal step", [*run, "--set", "simulation.h=5e-324"]),
        Case("set an expression of 199 characters", [*run, "--set",
             "controller.k_p='" + "+".join(["1"] * 99) + "'"]),
        Case("set a power tower", [*run, "--set", "controller.k_p='2**2**2**2**2'"]),
        Case("set a negative base to a fractional power", [*run, "--set",
                                                             "controller.k_p='(-8)**0.5'"]),
        Case("scenario vehicle as a string", ["run", "v.toml", "-q", "--no-figures"],
             files={"v.toml": 'vehicle = "paper-ellipsoid"\n'
                    + BASE.replace('[vehicle]\nname = "paper-ellipsoid"\n', "")}),
        Case("scenario an array of initial tables", ["run", "a.toml", "-q", "--no-figures"],
             files={"a.toml": BASE.replace("[initial]", "[[initial]]")}),
        Case("scenario a key defined twice", ["run", "s2.toml"],
             files={"s2.toml": BASE + "[simulation]\nh = 0.001\n"}),
        Case("scenario eta of 5", [*run, "--set", "initial.eta=[0, 0, 0, 0, 0]"]),
        Case("scenario eta of 600", [*run, "--set", "initial.eta=[" + ", ".join("0" * 600) + "]"]),
        Case("scenario a name of 64 ASCII", [*run, "--set", "name='" + "a" * 64 + "'"]),
        Case("scenario a name of 65", [*run, "--set", "name='" + "a" * 65 + "'"]),
        Case("scenario a name with a slash", [*run, "--set", "name='a/b'"]),
        Case("scenario a unicode name", [*run, "--set", "name='r\u00e9sum\u00e9'"]),
        # path expressions that parse but cannot be followed from the start
        on_path("surfaces undefined at the start", 's1 = "sqrt(-1 - x**2)"\ns2 = "z - 0.5"'),
        on_path("surfaces overflowing at the start", 's1 = "exp(exp(exp(x)))"\ns2 = "z - 0.5"'),
        on_path("surfaces singular at the start", 's1 = "1/(x - 1)"\ns2 = "z - 0.5"'),
        on_path("surfaces not depending on z", 's1 = "x - 1"\ns2 = "x + 1"'),
        on_path("surface of 5000 characters", 's1 = "' + "x+" * 2499 + 'x"\ns2 = "z - 0.5"'),
        on_path("surface a huge power", 's1 = "x**1e10"\ns2 = "z - 0.5"'),
        on_path("path params shadowing a function",
                's1 = "x - sin"\ns2 = "z"\nparams = {sin = 1.0}'),
        # waypoint lists that degenerate
        on_path("waypoints all at one point", route([0, 0, 0], [0, 0, 0], [0, 0, 0])),
        on_path("waypoints one point", route([0], [0], [0])),
        on_path("waypoints lists of other lengths", route([0, 10, 20], [0, 5], [0, 0, 0])),
        on_path("waypoints a repeated point", route([0, 10, 10, 20], [0, 0, 0, 5], [0] * 4)),
        on_path("waypoints 20000 points", route(list(range(20000)), [0] * 20000, [0] * 20000)),
        on_path("waypoints radius 1e6", route([0, 10, 20], [0, 5, 0], [0] * 3) + "\nradius = 1e6"),
        # sizes at the edge of memory
        Case("study 1e12 runs", ["study", "run", "big.toml", "-q", "--no-figures", "-o", "o"],
             files={"big.toml": study.format(runs="1000000000000")}),
        Case("study runs a float", ["study", "run", "f.toml", "-q", "-o", "o"],
             files={"f.toml": study.format(runs="2.5")}),
        Case("study 2000 varied keys", ["study", "run", "v.toml", "-q", "-o", "o"],
             files={"v.toml": STUDY + "".join(
                 f'[[vary]]\nparam = "path.params.p{i}"\ndist = "uniform"\nlow = 0\nhigh = 1\n'
                 for i in range(2000))}),
        Case("study a varied text key", ["study", "run", "t.toml", "-q", "-o", "o"],
             files={"t.toml": STUDY.replace("vehicle.mass_scale", "vehicle.name")}),
        Case("study low above high", ["study", "run", "lh.toml", "-q", "-o", "o"],
             files={"lh.toml": STUDY.replace("low = 0.8", "low = 1.5")}),
        Case("seeds a float", [*run, "--seeds", "2.5"]),
        Case("seeds 1e9", [*run, "--seeds", "1000000000"]),
        Case("decimation above the steps", [*run, "--set", "simulation.decimation=1000000"]),
        Case("horizon of 1e7 s at 1 ms", [*run, "--set", "simulation.t_final=1e7"]),
        # options abbreviated, repeated, empty
        Case("option abbreviated ambiguously", ["run", "s.toml", "--se", "x=1"]),
        Case("option abbreviated", ["run", "s.toml", "-q", "--no-fig"]),
        Case("option given twice", [*run, "-o", "a", "-o", "b"]),
        Case("option value empty", ["run", "s.toml", "--set", ""]),
        Case("option a lone equals", ["run", "s.toml", "--set", "="]),
        Case("scenario after a double dash", ["run", "-q", "--no-figures", "--", "s.toml"]),
        Case("scenario named like an option", ["run", "--", "-s.toml", "-q", "--no-figures"],
             files={"-s.toml": BASE}),
        Case("scenario a folder", ["run", "d"], setup=_mkdir("d")),
        Case("scenario with spaces and unicode", ["run", "a b \u00e9.toml", "-q", "--no-figures"],
             files={"a b \u00e9.toml": BASE}),
        # the environment of the locale and terminal
        Case("locale Turkish", [*run], env={"LC_ALL": "tr_TR.UTF-8", "LANG": "tr_TR.UTF-8"}),
        Case("locale unknown", [*run], env={"LC_ALL": "xx_YY.nope"}),
        Case("COLUMNS zero help", ["run", "--help"], env={"COLUMNS": "0"}),
        Case("COLUMNS negative help", ["run", "--help"], env={"COLUMNS": "-5"}),
        Case("TZ garbage", [*run], env={"TZ": ":/nope/zone"}),
        Case("VFOADR_JIT garbage", [*run], env={"VFOADR_JIT": "maybe"}),
        Case("VFOADR_CACHE_DIR empty", [*run], env={"VFOADR_CACHE_DIR": ""}),
        Case("PYTHONIOENCODING latin-1 unicode name", [*run, "--set", "description='\u2603'"],
             env={"PYTHONIOENCODING": "latin-1"}),
        # the library's front door given the wrong kinds of things
        api("load_scenario of a number", "vf.load_scenario(3)"),
        api("load_scenario of bytes", "vf.load_scenario(b'paper-helix')"),
        api("load_scenario of None", "vf.load_scenario(None)"),
        api("load_scenario overrides a list", "vf.load_scenario('paper-helix', [1, 2])"),
        api("run_scenario of a name", "vf.run_scenario('paper-helix')"),
        api("ExpressionPath of numbers", "vf.ExpressionPath(1, 2)"),
        api("ExpressionPath params of text", "vf.ExpressionPath('x - a', 'z', {'a': 'one'})"),
        api("ControllerParams a gain of text", "vf.ControllerParams(k_p='3')"),
        api("ControllerParams a gain nan", "vf.ControllerParams(k_p=float('nan'))"),
        api("ControllerParams an unknown key", "vf.ControllerParams(kp=3)"),
        api("simulate t_final nan", "vf.simulate_closed_loop(vf.paper_ellipsoid(), "
            "vf.ExpressionPath('-x + sin(z)', '-y + cos(z)'), vf.ControllerParams(), "
            "[1, 0, 0, 0, 0, 0], t_final=float('nan'))"),
        api("simulate eta0 of 5", "vf.simulate_closed_loop(vf.paper_ellipsoid(), "
            "vf.ExpressionPath('-x + sin(z)', '-y + cos(z)'), vf.ControllerParams(), "
            "[1, 0, 0, 0, 0], t_final=0.01)"),
        api("simulate decimation 0", "vf.simulate_closed_loop(vf.paper_ellipsoid(), "
            "vf.ExpressionPath('-x + sin(z)', '-y + cos(z)'), vf.ControllerParams(), "
            "[1, 0, 0, 0, 0, 0], t_final=0.01, decimation=0)"),
        api("a result asked for a signal it lacks", "vf.load_scenario('paper-helix', "
            "{'simulation.t_final': 0.01}).build() and vf.run_scenario(vf.load_scenario("
            "'paper-helix', {'simulation.t_final': 0.01})).result['no_such_signal']"),
        api("design_observer of a vehicle name", "vf.design_observer('remus100', 0.001)"),
        api("load_study of a folder", "vf.load_study(pathlib.Path('.'))"),
    ]  # fmt: skip
    return out


#: A 0.2-s run of the actuated REMUS 100 in a sea (the sixth round's base).
WAVES = """name = "w"
[vehicle]
name = "remus100-actuated"
[path]
s1 = "y - 2*sin(0.1*x)"
s2 = "z - 4 - 2*cos(0.1*x)"
[initial]
eta = [0.0, 3.0, 6.0, 0.0, 0.0, 0.0]
nu = [1.5, 0.0, 0.0, 0.0, 0.0, 0.0]
[controller]
preset = "remus100-aware"
[disturbances.waves]
hs = 1.0
tp = 7.0
[simulation]
t_final = 0.2
h = 0.02
"""


def sixth_round() -> list[Case]:
    """The sea's inputs (SPEC §22.4): every number of [disturbances.waves] across the double
    range and of the wrong kind, spectra given foreign or missing parameters, sizes at the
    edge, a sea on a vehicle without a hull, a study's list of seas, the library's sea objects
    given the wrong kinds."""
    run = ["run", "w.toml", "-q", "--no-figures"]
    files = {"w.toml": WAVES}
    values = ["1e308", "-1e308", "5e-324", "1e400", "-0.0", "nan", "'x'", "{}", "true",
              "99999999999999999999999", "'1e308*1e308'", "[1, 2]"]  # fmt: skip
    keys = ["hs", "tp", "w0", "gamma", "heading", "components", "directions", "omega_max",
            "seed", "spreading", "model", "froude_krylov"]  # fmt: skip
    out = [
        Case(f"waves --set {k}={v}", [*run, "--set", f"disturbances.waves.{k}={v}"], files=files)
        for k in keys
        for v in values
    ]
    w = "disturbances.waves"
    out += [
        Case("waves: a parameter the spectrum does not take",
             [*run, "--set", f"{w}.v20=10"], files=files),
        Case("waves: a spectrum without its parameters",
             [*run, "--set", f"{w}.spectrum=bretschneider"], files=files),
        Case("waves: tp and w0 both", [*run, "--set", f"{w}.w0=0.9"], files=files),
        Case("waves: 5000 × 360 components",
             [*run, "--set", f"{w}.spreading=true", "--set", f"{w}.components=5000",
              "--set", f"{w}.directions=360"], files=files),
        Case("waves: an unknown key", [*run, "--set", f"{w}.height=1"], files=files),
        Case("waves: the table as a number", [*run, "--set", f"{w}=1"], files=files),
        Case("waves: on the airship", ["run", "paper-helix", "-q", "--no-figures", "--set",
                                       f"{w}.hs=1", "--set", f"{w}.tp=7"]),
        Case("waves: on the ideal ellipsoid", ["run", "s.toml", "-q", "--no-figures", "--set",
                                               f"{w}.hs=1", "--set", f"{w}.tp=7"]),
        Case("waves: study list of text", ["study", "run", "ws.toml", "-q", "--no-figures",
                                           "--executor", "serial", "-o", "wo"],
             files={**files, "ws.toml": '[study]\nname = "ws"\nbase = "w.toml"\nruns = 2\n'
                    '[[vary]]\nparam = "disturbances.waves.heading"\ndist = "list"\n'
                    'values = ["pi/4", "1e400"]\n'}),
        Case("waves: study list mixing numbers and names", ["study", "run", "ws.toml", "-q",
                                                            "--no-figures", "--executor",
                                                            "serial", "-o", "wo"],
             files={**files, "ws.toml": '[study]\nname = "ws"\nbase = "w.toml"\nruns = 2\n'
                    '[[vary]]\nparam = "disturbances.waves.hs"\ndist = "list"\n'
                    'values = [1.0, "big"]\n'}),
        Case("api: WaveLoads of a dict", [], code="refused(lambda: vf.WaveLoads({'hs': 1}))"),
        Case("api: WaveLoads model", [], code="refused(lambda: vf.WaveLoads(model='x'))"),
        Case("api: WaveLoads resync", [], code="refused(lambda: vf.WaveLoads(resync=0))"),
        Case("api: SeaState nan heading", [],
             code="refused(lambda: vf.SeaState(heading=float('nan')))"),
        Case("api: SeaState string params", [], code="refused(lambda: vf.SeaState(params='1'))"),
        Case("api: spheroid_rao oblate", [],
             code="refused(lambda: vf.spheroid_rao((0.1, 0.2), 2.0, [1.0], [0.0]))"),
        Case("api: spheroid_rao above the surface", [],
             code="refused(lambda: vf.spheroid_rao((0.8, 0.1), -1.0, [1.0], [0.0]))"),
        Case("api: SpheroidHull inf", [], code="refused(lambda: vf.SpheroidHull(float('inf'), 1))"),
    ]  # fmt: skip
    return out


def cases() -> list[Case]:
    out: list[Case] = []
    values = ["1e308", "-1e308", "5e-324", "1e400", "-0.0", "nan", "'x'", "{}",
              "99999999999999999999999", "'1e308*1e308'"]  # fmt: skip
    keys = ["simulation.h", "simulation.t_final", "simulation.decimation", "controller.k_p",
            "controller.omega_o", "controller.t_off", "controller.T_eps", "initial.eta",
            "initial.nu", "vehicle.mass_scale", "disturbances.wrench",
            "disturbances.current.speed", "metrics.windows", "metrics.sup", "sensors.scale",
            "path.params.r", "controller.schedule.time_constant", "vehicle.delta_max"]  # fmt: skip
    for k in keys:
        for v in values:
            out.append(
                Case(
                    f"run --set {k}={v}",
                    ["run", "s.toml", "-q", "--no-figures", "--set", f"{k}={v}"],
                )
            )
    # input files that are not plain
    out += [
        Case("scenario is a named pipe", ["run", "p.toml"], setup=_fifo("p.toml")),
        Case("scenario symlink loop", ["run", "l.toml"],
             setup=lambda d: os.symlink("l.toml", d / "l.toml")),
        Case("scenario symlink to /dev/zero", ["run", "z.toml"],
             setup=lambda d: os.symlink("/dev/zero", d / "z.toml")),
        Case("scenario empty", ["run", "e.toml", "-q", "--no-figures"], files={"e.toml": ""}),
        Case("scenario UTF-16", ["run", "u.toml"], files={"u.toml": BASE.encode("utf-16")}),
        Case("scenario with NUL", ["run", "n.toml"], files={"n.toml": b"name = 't'\x00\n"}),
        Case("scenario latin-1", ["run", "l1.toml"],
             files={"l1.toml": BASE.replace('"t"', '"caf\xe9"').encode("latin-1")}),
        Case("scenario 3 MB of comments", ["run", "c.toml", "-q", "--no-figures"],
             files={"c.toml": BASE + ("# " + "x" * 98 + "\n") * 30000}),
        Case("scenario 5 MB unknown keys", ["run", "k.toml"],
             files={"k.toml": BASE + "".join(f"k{i} = {i}\n" for i in range(500000))}),
        Case("scenario BOM CRLF", ["run", "b.toml", "-q", "--no-figures"],
             files={"b.toml": "\ufeff" + BASE.replace("\n", "\r\n")}),
        Case("scenario 1e400 literal", ["run", "s.toml", "-q", "--no-figures", "--set",
                                        "simulation.t_final=1e400"]),
        Case("scenario deep inline tables", ["run", "d.toml"],
             files={"d.toml": BASE + "x = " + "{a = " * 200 + "1" + "}" * 200 + "\n"}),
        Case("scenario name ANSI escape", ["run", "s.toml", "--set", "name='\x1b[2Jx'"]),
        Case("scenario name CON", ["run", "s.toml", "-q", "--no-figures", "--set", "name='CON'"]),
        Case("scenario description 1 MB", ["run", "s.toml", "-q", "--no-figures"],
             files={"s.toml": f'description = "{"x" * 2**20}"\n' + BASE}),
        Case("set key unicode", ["run", "s.toml", "--set", "é=1"]),
        Case("set key dunder", ["run", "s.toml", "--set", "__class__=1"]),
        Case("set key double dot", ["run", "s.toml", "--set", "a..b=1"]),
        Case("set 2000 times", ["run", "s.toml", "-q", "--no-figures",
                                *["--set", "controller.k_p=2"] * 2000]),
    ]  # fmt: skip
    # outputs
    out += [
        Case("out empty string", ["run", "s.toml", "-q", "--no-figures", "-o", ""]),
        Case("out dot", ["run", "s.toml", "-q", "--no-figures", "-o", "."]),
        Case("out dotdot", ["run", "s.toml", "-q", "--no-figures", "-o", ".."]),
        Case("out the output root", ["run", "s.toml", "-q", "--no-figures", "-o", "vfoadr-out"]),
        Case("out the earlier run", ["run", "s.toml", "-q", "--no-figures", "-o",
                                     "vfoadr-out/previous"]),
        Case("out a named pipe", ["schema", "-o", "p"], setup=_fifo("p")),
        Case("mcap a named pipe", ["run", "s.toml", "--mcap", "p"], setup=_fifo("p")),
        Case("out symlink to a folder outside", ["run", "s.toml", "-q", "--no-figures", "-o",
                                                 "ln"],
             setup=lambda d: os.symlink(d.parent / "outside", d / "ln")),
        Case("out name 300 bytes", ["run", "s.toml", "-o", "y" * 300]),
        Case("out path 5000 bytes", ["run", "s.toml", "-o", "/".join(["z" * 200] * 25)]),
        Case("out starts with a dash", ["run", "s.toml", "-q", "--no-figures", "-o", "-x"]),
    ]  # fmt: skip
    # streams and environment
    out += [
        Case("list stdout closed", "list >&-"),
        Case("schema to /dev/full", "schema > /dev/full"),
        Case("list to /dev/full", "list > /dev/full"),
        Case("bad input stderr closed", "run nope.toml 2>&-"),
        Case("run ascii io", ["run", "s.toml", "--no-figures", "-o", "o1"],
             env={"PYTHONIOENCODING": "ascii", "LANG": "C", "LC_ALL": "C", "PYTHONUTF8": "0"}),
        Case("schema latin-1 io", ["schema"], env={"PYTHONIOENCODING": "latin-1"}),
        Case("schema into a closed pipe", "schema | true"),
        Case("run in a removed folder", "run /dev/null",
             setup=None),
        Case("crash dir missing", ["run", "nope.toml"], env={"VFOADR_CRASH_DIR": "/nonexistent"}),
        Case("TMPDIR missing", ["run", "s.toml", "-q", "--no-figures", "-o", "o2"],
             env={"TMPDIR": "/nonexistent"}),
        Case("HOME unset", ["list"], env={"HOME": ""}),
    ]  # fmt: skip
    # check-path expressions and numbers
    for expr in ["__import__('os').system('touch pwned')", "x" * 5000, "9**9**9**9", "x**1e308",
                 "(" * 500 + "x" + ")" * 500, "x.__class__", "lambda: 1", "x if y else z",
                 "1/0", "sin(x)**-1", "exp(1e308*x)", "", " ", "x y"]:  # fmt: skip
        out.append(Case(f"check-path s1={expr[:20]!r}", ["check-path", "--s1", expr, "--s2", "z"]))
    for opt in (["--param", "r=1e308"], ["--param", "r=nan"], ["--param", "=1"],
                ["--n", "99999999999"], ["--along", "1e308", "0", "0", "1"],
                ["--region", "-1e308", "1e308", "0", "1", "0", "1"]):  # fmt: skip
        out.append(Case(f"check-path {' '.join(opt)[:30]}", ["check-path", "helix", *opt]))
    # compare, tune, node, sim-node, sil, study with new hostile values
    out += [
        Case("compare controllers unicode", ["compare", "s.toml", "--controllers", "vfo‐adr"]),
        Case("compare controllers 10000", ["compare", "s.toml", "--controllers",
                                           ",".join(["alos"] * 10000)]),
        Case("compare study is a pipe", ["compare", "s.toml", "--study", "p.toml"],
             setup=_fifo("p.toml")),
        Case("tune params 1000 names", ["tune", "s.toml", "--params",
                                        ",".join(["k_p"] * 1000)]),
        Case("tune params range inf", ["tune", "s.toml", "--params", "k_p=1:inf"]),
        Case("tune popsize huge", ["tune", "s.toml", "--popsize", str(10**12)]),
        Case("tune maxiter huge", ["tune", "s.toml", "--maxiter", str(10**12), "--params", "k_p"]),
        Case("tune seed negative", ["tune", "s.toml", "--seed", "-1", "--params", "k_p",
                                    "--maxiter", "1", "--popsize", "5", "-q"]),
        Case("tune seed 2**70", ["tune", "s.toml", "--seed", str(2**70), "--params", "k_p",
                                 "--maxiter", "1", "--popsize", "5", "-q"]),
        Case("node topic double slash", ["node", "s.toml", "--pose-topic", "/a//b"]),
        Case("node frame unicode", ["node", "s.toml", "--world-frame", "wörld", "--duration", "1"]),
        Case("node frame empty", ["node", "s.toml", "--body-frame", ""]),
        Case("sil domain negative", ["sil", "s.toml", "--domain", "-1"]),
        Case("sim-node mcap symlink loop", ["sim-node", "s.toml", "--mcap", "l.mcap"],
             setup=lambda d: os.symlink("l.mcap", d / "l.mcap")),
        Case("study workers huge", ["study", "run", "st.toml", "--workers", str(10**9)]),
        Case("study workers zero", ["study", "run", "st.toml", "--workers", "0"]),
        Case("study timeout -0", ["study", "run", "st.toml", "--timeout", "-0"]),
        Case("study vary unknown key", ["study", "run", "st.toml"],
             files={"st.toml": STUDY.replace("vehicle.mass_scale", "__proto__")}),
        Case("study vary climbs", ["study", "run", "st.toml"],
             files={"st.toml": STUDY.replace("vehicle.mass_scale", "../x")}),
        Case("study vary list with nan", ["study", "run", "st.toml", "--executor", "serial",
                                          "-q", "--no-figures"],
             files={"st.toml": STUDY.split("[[vary]]")[0] + '[[vary]]\nparam = "controller.k_p"'
                    + '\ndist = "list"\nvalues = [nan, 1e308]\n'}),
        Case("study base is the study", ["study", "run", "st.toml"],
             files={"st.toml": STUDY.replace('base = "s.toml"', 'base = "st.toml"')}),
        Case("study base is a pipe", ["study", "run", "st.toml"],
             files={"st.toml": STUDY.replace('base = "s.toml"', 'base = "p.toml"')},
             setup=_fifo("p.toml")),
        Case("resume garbage study.json", ["study", "resume", "d"],
             files={"d/study.json": "{garbage"}),
        Case("resume deep study.json", ["study", "resume", "d"],
             files={"d/study.json": "[" * 100000 + "]" * 100000}),
        Case("resume study.json nan", ["study", "resume", "d"],
             files={"d/study.json": '{"format": NaN}'}),
        Case("resume study.json format huge", ["study", "resume", "d"],
             files={"d/study.json": '{"format": 1e400}'}),
        Case("resume runs is a file", ["study", "resume", "d"],
             files={"d/study.json": "{}", "d/runs": "x"}),
        Case("resume a pipe", ["study", "resume", "p"], setup=_fifo("p")),
        Case("resume the earlier run", ["study", "resume", "vfoadr-out/previous"]),
    ]  # fmt: skip
    return out + third_round() + fourth_round() + fifth_round()


def _tree(root: Path) -> dict[str, float]:
    found = {}
    for p in root.rglob("*"):
        try:
            found[str(p.relative_to(root))] = p.lstat().st_mtime
        except OSError:
            pass
    return found


def _inputs(root: Path) -> dict[str, tuple[str, bytes | str]]:
    # every file and link outside the output root, as ("link", target) or ("file", bytes)
    found: dict[str, tuple[str, bytes | str]] = {}
    for p in root.rglob("*"):
        rel = p.relative_to(root)
        if rel.parts[0] == "vfoadr-out":
            continue
        try:
            if p.is_symlink():
                found[str(rel)] = ("link", os.readlink(p))
            elif p.is_file():
                found[str(rel)] = ("file", p.read_bytes())
        except OSError:
            pass
    return found


def _run(
    argv: list[str] | str, shell: bool, cwd: Path, env: dict[str, str], case: Case, timeout: float
) -> subprocess.CompletedProcess[bytes]:
    if case.signal is None:
        return subprocess.run(
            argv,
            shell=shell,
            cwd=cwd,
            env=env,
            stdin=subprocess.DEVNULL,
            capture_output=True,
            timeout=timeout,
            executable="/bin/bash" if shell else None,
        )

    proc = subprocess.Popen(
        argv,
        shell=shell,
        cwd=cwd,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        executable="/bin/bash" if shell else None,
    )
    try:
        proc.communicate(timeout=case.after)
    except subprocess.TimeoutExpired:
        proc.send_signal(case.signal)
    out, err = proc.communicate(timeout=timeout)
    return subprocess.CompletedProcess(argv, proc.returncode, out, err)


def run_case(case: Case, timeout: float) -> tuple[bool, str]:
    from vfoadr.cli import EXIT_CODES

    with tempfile.TemporaryDirectory(prefix="vfoadr-probe-") as tmp:
        top = Path(tmp)
        work, outside, crash = top / "work", top / "outside", top / "crash"
        for d in (work, outside, crash):
            d.mkdir()
        (outside / "keep.txt").write_text("keep")
        prev = work / "vfoadr-out" / "previous"
        prev.mkdir(parents=True)
        (prev / "vfoadr-run.json").write_text("{}")
        (prev / "metrics.json").write_text("{}")
        (work / "s.toml").write_text(BASE)
        (work / "st.toml").write_text(STUDY)
        for rel, content in case.files.items():
            f = work / rel
            f.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(content, bytes):
                f.write_bytes(content)
            else:
                f.write_text(content)
        if case.setup is not None:
            case.setup(work)
        before_top, before_work = sorted(os.listdir(top)), _tree(work)
        before_outside, before_inputs = _tree(outside), _inputs(work)
        env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "VFOADR_CRASH_DIR": str(crash)}
        env.update(case.env)
        cwd = work
        if case.name == "run in a removed folder":
            gone = top / "gone"
            gone.mkdir()
            cwd = gone
            argv: list[str] | str = f"rmdir {gone} && {sys.executable} -m vfoadr run s.toml"
            shell = True
        elif case.code is not None:
            prelude = API if case.name.startswith("api: ") else LIBRARY
            argv, shell = [sys.executable, "-c", prelude + case.code], False
        elif isinstance(case.argv, str):
            argv, shell = f"{case.prefix} {sys.executable} -m vfoadr {case.argv}", True
        else:
            argv, shell = [sys.executable, "-m", "vfoadr", *case.argv], False
        try:
            p = _run(argv, shell, cwd, env, case, timeout)
        except subprocess.TimeoutExpired:
            return False, "hung (timeout)"
        text = p.stdout.decode("utf-8", "replace") + p.stderr.decode("utf-8", "replace")
        err = p.stderr.decode("utf-8", "replace")
        rc = p.returncode
        problems = []
        if rc not in EXIT_CODES or rc == 70 or (case.code is not None and rc != 0):
            problems.append(f"exit {rc}")
        if "Traceback" in text or "Exception ignored" in text:
            problems.append("traceback")
        if (
            rc == 2
            and not err.strip()
            and not any(t in str(case.argv) for t in ("2>&-", "2>/dev/full", ">/dev/full 2>&1"))
        ):
            problems.append("no message")
        if sorted(os.listdir(top)) != before_top and case.name != "run in a removed folder":
            problems.append(f"wrote beside the folder: {sorted(os.listdir(top))}")
        if _tree(outside) != before_outside:
            problems.append("changed outside/")
        if not ((prev / "vfoadr-run.json").is_file() and (prev / "metrics.json").is_file()):
            problems.append("deleted the earlier run")
        # 1: the work ran (a study keeps its rows); 74: an output failed, and what was written
        # before it is whole (no temporaries: checked below)
        if rc not in (0, 1, 74) and not case.keeps:
            new = set(_tree(work)) - set(before_work)
            if new:
                problems.append(f"left {sorted(new)[:3]}")
        hidden = [n for n in set(_tree(work)) - set(before_work) if Path(n).name.startswith(".")]
        if hidden:
            problems.append(f"left half-written {sorted(hidden)[:2]}")
        after = _inputs(work)
        changed = [k for k, v in before_inputs.items() if after.get(k) != v]
        if changed:
            problems.append(f"changed the input {sorted(changed)[:2]}")
        if case.check is not None:
            extra = case.check(work)
            if extra:
                problems.append(extra)
        if os.listdir(crash):
            problems.append("crash report")
        first = err.strip().splitlines()[:1]
        return not problems, f"exit {rc}: {'; '.join(problems) or 'clean'} | {first}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=90.0)
    ap.add_argument("--show-clean", action="store_true")
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--only", help="only the cases whose name holds this text")
    ap.add_argument("--third", action="store_true", help="only the third round's classes")
    ap.add_argument(
        "--fourth",
        action="store_true",
        help="only the fourth round's classes (the controller's inputs, the robot faces)",
    )
    ap.add_argument(
        "--sixth", action="store_true", help="only the sixth round's classes (the sea's inputs)"
    )
    ap.add_argument(
        "--fifth",
        action="store_true",
        help="only the fifth round's classes (values of other kinds, degenerate paths, sizes, "
        "options, the front door, the locale)",
    )
    a = ap.parse_args()
    sys.path.insert(0, str(ROOT / "src"))
    todo = (
        sixth_round()
        if a.sixth
        else third_round()
        if a.third
        else fourth_round()
        if a.fourth
        else fifth_round()
        if a.fifth
        else cases()
    )
    if a.only:
        todo = [c for c in todo if a.only in c.name]

    def one(c: Case) -> tuple[bool, str]:
        ok, what = run_case(c, a.timeout)
        if not ok or a.show_clean:
            print(f"{'ok ' if ok else 'BAD'} {c.name}: {what}", flush=True)
        return ok, what

    with ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(one, todo))
    clean = sum(ok for ok, _ in results)
    print(f"{clean}/{len(todo)} clean ({100 * clean / len(todo):.1f} %)")
    if a.json:
        rows = [
            {"case": c.name, "clean": ok, "what": w}
            for c, (ok, w) in zip(todo, results, strict=True)
        ]
        Path(a.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
