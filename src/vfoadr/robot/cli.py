"""The ``vfoadr node``, ``vfoadr sim-node`` and ``vfoadr sil`` subcommands (thin, over the library).

:mod:`vfoadr.cli` calls :func:`add_parsers`; every command checks its input (topics, frames,
files) before it touches DDS, so bad input is one line and exit 2.
"""

from __future__ import annotations

import argparse
import json
import logging
import signal
import threading
from typing import Any, TextIO

from ..edges import given_file

__all__ = ["DEFAULTS", "add_parsers", "resolve_args", "settings_from_args"]


#: Option defaults, applied after a node configuration file (which the command line overrides).
DEFAULTS: dict[str, Any] = {
    "pose_topic": "/vfoadr/odom",
    "wrench_topic": "/vfoadr/wrench",
    "input": "odometry",
    "frames": "enu",
    "world_frame": "map",
    "body_frame": "base_link",
    "dds": "loopback",
    "timeout": 0.5,
    "name": "vfoadr",
    "namespace": "/",
    "best_effort": False,
}


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario",
        help="built-in scenario name (vfoadr list), a scenario TOML file, or a node "
        "configuration TOML (a top-level 'scenario' key; see vfoadr.robot.config)",
    )
    p.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a scenario key (repeatable)"
    )
    p.add_argument("--pose-topic", help="measurements (default /vfoadr/odom)")
    p.add_argument("--wrench-topic", help="commands (default /vfoadr/wrench)")
    p.add_argument(
        "--input",
        choices=["odometry", "pose"],
        help="nav_msgs/Odometry (default) or geometry_msgs/PoseStamped measurements",
    )
    p.add_argument(
        "--frames",
        choices=["enu", "ned"],
        help="enu (default): ROS REP 103 ENU world, FLU body; ned: messages in NED / FRD",
    )
    p.add_argument("--world-frame", help="world frame id (default map)")
    p.add_argument("--body-frame", help="body frame id (default base_link)")
    p.add_argument(
        "--domain", type=int, default=None, help="DDS domain id (default ROS_DOMAIN_ID or 0)"
    )
    p.add_argument(
        "--dds",
        choices=["loopback", "system"],
        help="loopback (default): this machine only (a CYCLONEDDS_URI in the environment "
        "wins); system: Cyclone DDS's own configuration, for a vehicle's network",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no status lines")


def add_parsers(sub: Any) -> None:
    """Add ``node``, ``sim-node`` and ``sil`` to the ``vfoadr`` subparsers.

    Parameters
    ----------
    sub : argparse subparsers action
        The object ``ArgumentParser.add_subparsers()`` returned; each command is added with
        its handler as the ``func`` default.
    """
    n = sub.add_parser("node", help="run the controller as a ROS 2-compatible DDS node")
    _common(n)
    n.add_argument(
        "--timeout",
        type=float,
        help="seconds without a good measurement before the command falls to zero (default 0.5)",
    )
    n.add_argument(
        "--best-effort",
        action="store_true",
        default=None,
        help="subscribe best-effort (to a sensor-data publisher)",
    )
    n.add_argument("--duration", type=float, default=None, help="stop after this many seconds")
    n.add_argument(
        "--name",
        help="ROS 2 node name (default vfoadr; letters, digits, '_', not starting with a digit)",
    )
    n.add_argument("--namespace", help="ROS 2 node namespace (default /; for example /auv1)")
    n.add_argument("--mcap", metavar="FILE", help="log measurements and commands to MCAP")
    n.set_defaults(func=cmd_node)

    s = sub.add_parser("sim-node", help="run the scenario's vehicle as a DDS node (SIL)")
    _common(s)
    s.add_argument(
        "--mode",
        choices=["lockstep", "realtime"],
        default="lockstep",
        help="lockstep (default): wait for the command of each sample; realtime: step every h",
    )
    s.add_argument("--wait", type=float, default=30.0, help="seconds to wait for the node")
    s.add_argument("--result", metavar="FILE", help="write the trajectory as NetCDF")
    s.add_argument("--mcap", metavar="FILE", help="write the trajectory as MCAP")
    s.set_defaults(func=cmd_sim_node)

    sil = sub.add_parser(
        "sil", help="software-in-the-loop: node and vehicle as two processes, vs in-process"
    )
    _common(sil)
    sil.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep")
    sil.add_argument(
        "--tolerance",
        type=float,
        default=1e-6,
        help="largest position difference from the in-process run, m (default 1e-6; lockstep)",
    )
    sil.set_defaults(func=cmd_sil)


def resolve_args(args: argparse.Namespace) -> argparse.Namespace:
    """Fill the options from a node configuration file (when given one), then the defaults.

    Parameters
    ----------
    args : argparse.Namespace
        Changed in place: ``scenario`` becomes the configuration's scenario, its ``set`` goes
        before the command line's, every option the command line left out takes the file's
        value or its default.

    Returns
    -------
    argparse.Namespace
        ``args`` itself, filled in.

    Raises
    ------
    ScenarioError
        For a node configuration file that is invalid.
    """
    from .config import load_node_config

    loaded = load_node_config(str(args.scenario))
    if loaded is not None:
        cfg, scenario = loaded
        args.scenario = scenario
        args.set = [*cfg.set, *(args.set or [])]
        for key, value in cfg.options().items():
            if getattr(args, key, None) is None:
                setattr(args, key, value)
    for key, value in DEFAULTS.items():
        if hasattr(args, key) and getattr(args, key) is None:
            setattr(args, key, value)
    return args


def _given(args: argparse.Namespace, key: str, default: str) -> str:
    value = getattr(args, key, None)
    return default if value is None else str(value)


def settings_from_args(args: argparse.Namespace) -> Any:
    """The :class:`vfoadr.robot.dds.DdsSettings` of the command-line options (validated).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``node``, ``sim-node`` or ``sil``; filled in first by
        :func:`resolve_args` (in place).

    Returns
    -------
    DdsSettings
        The topics, frames, QoS, domain and node name of the options.

    Raises
    ------
    ParameterError
        For a topic, node name, namespace, frame, input or domain the settings refuse.
    ScenarioError
        For a node configuration file that is invalid.
    """
    from ..simulation.ros_frames import Frames
    from .dds import DdsSettings

    resolve_args(args)

    return DdsSettings(
        pose_topic=args.pose_topic,
        wrench_topic=args.wrench_topic,
        input=args.input,
        frames=Frames(args.frames, args.world_frame, args.body_frame),
        best_effort_input=bool(getattr(args, "best_effort", False)),
        domain_id=args.domain,
        dds=args.dds,
        node_name=_given(args, "name", "vfoadr"),
        namespace=_given(args, "namespace", "/"),
    )


#: Bounds of the commands' numeric options (s, m): finite, > 0, and within what a timer takes.
_SECONDS = {"timeout": 1e6, "duration": 1e7, "wait": 1e6}
_TOLERANCE_MAX = 1e6


def check_numbers(args: argparse.Namespace) -> None:
    """Check the numeric options a command will use, before it starts.

    ``--timeout``, ``--duration`` and ``--wait`` must be finite seconds > 0 (and below what a
    timer takes); ``--tolerance`` a finite distance > 0 (m).

    Parameters
    ----------
    args : argparse.Namespace

    Raises
    ------
    ParameterError
    """
    import math

    from ..errors import ParameterError

    for name, top in (*_SECONDS.items(), ("tolerance", _TOLERANCE_MAX)):
        v = getattr(args, name, None)
        if v is not None and not (math.isfinite(v) and 0 < v <= top):
            unit = "m" if name == "tolerance" else "s"
            raise ParameterError(
                f"--{name}", f"must be a finite number > 0 and <= {top:g} {unit}, got {v!r}"
            )


def _load(args: argparse.Namespace) -> tuple[Any, Any]:
    from ..scenarios import load_scenario, parse_overrides

    scenario = load_scenario(args.scenario, parse_overrides(args.set or []))
    return scenario, scenario.build()


def _check_input(args: argparse.Namespace, built: Any) -> None:
    # the node's controller steps on what the measurement carries
    from ..errors import ParameterError
    from .node import ControllerNode

    node = ControllerNode(built.params, built.path, built.vehicle.gamma)
    if getattr(args, "input", None) == "pose" and node.reads_nu:
        # a PoseStamped carries no velocity: every measurement would be rejected
        raise ParameterError(
            "--input",
            "the controller reads the body velocity (controller.measured_nu = 1 or "
            "controller.observer = 2), which geometry_msgs/PoseStamped does not carry: take "
            "nav_msgs/Odometry (--input odometry)",
        )


def input_note(built: Any) -> str | None:
    """What of the controller's input the node's measurement leaves out, as a note (or None).

    The velocity-aided observer (``observer = 2``) with ``accel_bandwidth > 0`` reads the
    measured acceleration; a nav_msgs/Odometry carries none, so the node runs it on ν alone
    (``vfoadr run`` under ideal sensing gives it the true one).

    Parameters
    ----------
    built : BuiltScenario
        The scenario the node runs.

    Returns
    -------
    str or None
        One line, or None when the node gives the controller all it reads.
    """
    p = built.params
    if getattr(p, "observer", 0.0) == 2.0 and getattr(p, "accel_bandwidth", 0.0) > 0.0:
        return (
            f"note: the velocity-aided observer reads the measured acceleration "
            f"(controller.accel_bandwidth = {p.accel_bandwidth:g}), which nav_msgs/Odometry does "
            "not carry: the node runs it on the body velocity alone (vfoadr run gives it the "
            "acceleration)"
        )
    return None


def _logger(quiet: bool, err: TextIO, who: str = "vfoadr node") -> logging.Logger:
    log = logging.getLogger("vfoadr.robot")
    log.handlers[:] = []
    if not quiet:
        h = logging.StreamHandler(err)
        h.setFormatter(logging.Formatter(who + ": %(message)s"))
        log.addHandler(h)
    log.setLevel(logging.WARNING if not quiet else logging.CRITICAL)
    log.propagate = False
    return log


def _check_file(path: str | None, what: str) -> None:
    if path:
        from ..scenarios.preflight import check_output_file

        check_output_file(path, what=what)


def _check_apart(given: str | None, args: argparse.Namespace, outputs: list[str]) -> None:
    # the outputs never overwrite the inputs (the configuration file, its scenario) or each other
    from ..edges import check_distinct, given_file

    check_distinct(
        [(f"--{name}", getattr(args, name, None), False) for name in outputs],
        [
            ("the node configuration or scenario file", given),
            ("the scenario file", given_file(str(args.scenario))),
        ],
    )


#: The signals that stop a robot command as Ctrl-C does (SIGHUP where the system has it).
STOP_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)


class _Interrupt:
    """SIGINT, SIGTERM and SIGHUP set the event (a second one raises KeyboardInterrupt).

    A node (and the simulated vehicle) runs until it is stopped: each of these signals stops it
    the same way, its log closed and its counters printed. A signal the process inherited as
    ignored (``nohup``) stays ignored. The previous handlers come back on exit.
    """

    def __init__(self, stop: threading.Event) -> None:
        self.stop = stop
        self.old: dict[int, Any] = {}

    def __enter__(self) -> _Interrupt:
        def handler(signum: int, frame: Any) -> None:
            if self.stop.is_set():
                from ..cli_guard import raise_stop

                raise_stop(signum)
            self.stop.set()

        for sig in STOP_SIGNALS:
            old = signal.getsignal(sig)
            if old is signal.SIG_IGN and sig != signal.SIGINT:
                continue
            self.old[sig] = signal.signal(sig, handler)
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, old in self.old.items():
            signal.signal(sig, old)


def cmd_node(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """``vfoadr node``: the controller on DDS until SIGINT, SIGTERM or SIGHUP (or ``--duration``).

    Each of the three stops it the same way: the MCAP log closed with its summary, the counters
    printed, exit 0 (a second signal interrupts: exit 130, the unfinished log removed).
    """
    from .dds import require_cyclonedds, run_controller
    from .node import ControllerNode

    given = given_file(str(args.scenario))
    settings = settings_from_args(args)
    check_numbers(args)
    _check_apart(given, args, ["mcap"])
    _check_file(args.mcap, "--mcap")
    _, built = _load(args)
    _check_input(args, built)
    require_cyclonedds()
    note = input_note(built)
    if note is not None and not args.quiet:
        print(f"vfoadr node: {note}", file=err)
    log = _logger(args.quiet, err)
    node = ControllerNode.from_built(built, timeout=args.timeout, logger=log)
    node.prepare()
    names = [s.name for s in _controller_signals()]
    sizes = [s.size for s in _controller_signals()]
    mcap = None

    def on_command(sample: Any, cmd: Any) -> None:
        if mcap is None or sample is None or cmd.logged is None:
            return
        sig, col = {}, 0
        for name, size in zip(names, sizes, strict=True):
            sig[name] = cmd.logged[col : col + size]
            col += size
        mcap.sample(cmd.stamp_ns, sample.eta, sample.nu, sig)

    stop = threading.Event()
    ok = False
    # the stop signals are caught before the log is opened: a stop at any point after closes it
    # with its summary; only a second signal (KeyboardInterrupt) removes it
    with _Interrupt(stop):
        try:
            if args.mcap:
                from ..engine import CLOSED_LOOP_SIGNALS
                from ..simulation.mcap import McapLog

                mcap = McapLog(
                    args.mcap,
                    CLOSED_LOOP_SIGNALS,
                    metadata={
                        "scenario": built.scenario.name,
                        "h": built.params.h,
                        "source": "node",
                    },
                )

            def ready() -> None:
                # once alone on its topics (run_controller refuses a second node first)
                if not args.quiet:
                    print(
                        f"vfoadr node: {built.scenario.name} ready; {settings.describe()}",
                        file=err,
                    )

            stats = run_controller(
                node,
                settings,
                stop,
                duration=args.duration,
                on_command=on_command,
                actuator_names=node.actuators.names if node.actuators is not None else (),
                on_ready=ready,
            )
            ok = True
        finally:
            if mcap is not None:
                try:
                    mcap.close(ok=ok)
                finally:
                    mcap.discard()  # a second signal in the close: nothing unfinished left
    print(json.dumps(stats), file=out, flush=True)
    return 0


def _controller_signals() -> tuple[Any, ...]:
    """The signals of a controller output's logged head (those after η and ν)."""
    from ..engine import CLOSED_LOOP_SIGNALS

    return tuple(s for s in CLOSED_LOOP_SIGNALS if s.name not in ("eta", "nu"))


def cmd_sim_node(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """``vfoadr sim-node``: the scenario's vehicle on DDS to its horizon.

    SIGINT, SIGTERM or SIGHUP ends the run early, the same way: the trajectory so far is
    written (``--result``, ``--mcap``), the summary printed, exit 1 (the run did not finish).
    One that lands while the trajectory is written lets the writing finish and ends the same
    way (exit 1); a second signal interrupts (exit 130: the output being written is removed,
    the one written before it stays whole).
    """
    import numpy as np

    from .dds import require_cyclonedds, run_sim
    from .sil import final_position_error
    from .sim_node import SimVehicle

    given = given_file(str(args.scenario))
    settings = settings_from_args(args)
    check_numbers(args)
    _check_apart(given, args, ["result", "mcap"])
    _check_file(args.result, "--result")
    _check_file(args.mcap, "--mcap")
    if args.mcap:
        from ..simulation.mcap import require_mcap

        require_mcap()
    _, built = _load(args)
    require_cyclonedds()
    sim = SimVehicle(built)
    log = _logger(args.quiet, err, "vfoadr sim-node")

    def ready() -> None:
        # once alone on its topics (run_sim refuses a second vehicle first)
        if not args.quiet:
            print(
                f"vfoadr sim-node: {built.scenario.name}, {sim.n} steps of {sim.h:g} s "
                f"({args.mode}); {settings.describe()}",
                file=err,
            )

    stop = threading.Event()
    # the writes too: a stop while the trajectory is written (its MCAP closed) ends the command
    # as a stop during the run does, what it has written whole (exit 1); a second interrupts
    with _Interrupt(stop):
        tr = run_sim(
            sim, settings, mode=args.mode, wait=args.wait, stop=stop, on_ready=ready, logger=log
        )
        result = sim.result({"transport": args.mode})
        _write(result, built, args.result, args.mcap)
    lat = tr["latency_s"]
    summary = {
        "steps": tr["steps"],
        "final_e_p": _finite_or_none(final_position_error(result, built.path)),
        "latency_median_ms": float(np.median(lat) * 1e3) if len(lat) else None,
        "resent": tr["resent"],
        "late": tr["late"],
        "wall_s": tr["wall_s"],
        "stopped": sim.error,
    }
    print(json.dumps(summary), file=out)
    return 1 if sim.error is not None or stop.is_set() else 0


def _finite_or_none(x: float) -> float | None:
    # JSON has no NaN: a run stopped before its first step has no error yet
    import math

    return float(x) if math.isfinite(x) else None


def _write(result: Any, built: Any, nc: str | None, mcap: str | None) -> None:
    if nc:
        result.to_netcdf(nc)
    if mcap:
        from ..simulation.mcap import reference_points, write_result_mcap

        write_result_mcap(result, mcap, reference=reference_points(built))


def cmd_sil(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    """``vfoadr sil``: node and vehicle as two processes, compared with the in-process run."""
    import numpy as np

    from .dds import require_cyclonedds
    from .sil import run_sil

    settings = settings_from_args(args)
    check_numbers(args)  # the tolerance too: before the run, not after it
    scenario, built = _load(args)
    _check_input(args, built)
    require_cyclonedds()
    if not args.quiet:
        print(f"vfoadr sil: {scenario.name} ({args.mode}); {settings.describe()}", file=err)
        note = input_note(built)
        if note is not None:
            print(f"vfoadr sil: {note}", file=err)
    stop = threading.Event()
    # a stop signal sets the event, and the vehicle's loop ends between samples: raised there
    # instead, an interrupt could land inside the DDS library's calls and crash the process
    with _Interrupt(stop):
        o = run_sil(
            scenario, str(args.scenario), list(args.set or []), settings, mode=args.mode, stop=stop
        )
    lat = o.transport["latency_s"]
    c = o.comparison
    lines = [
        f"steps                        {o.transport['steps']}",
        f"final ‖e_p‖ (SIL)            {o.final_e_p:.4g}",
        f"max |Δp| vs in-process (m)   {c['position_m']:.3g}",
        f"max |Δη| attitude (rad)      {c['attitude_rad']:.3g}",
        f"max |Δτ|                     {c['tau']:.3g}",
        f"latency median / p99 (ms)    {np.median(lat) * 1e3:.3f} / "
        f"{np.percentile(lat, 99) * 1e3:.3f}"
        if len(lat)
        else "latency                      -",
        f"resent / late                {o.transport['resent']} / {o.transport['late']}",
        f"node                         {o.node_stats}",
    ]
    print("\n".join(lines), file=out)
    if args.mode == "lockstep" and c["position_m"] > args.tolerance:
        print(
            f"vfoadr: the SIL trajectory is {c['position_m']:.3g} m off the in-process run "
            f"(tolerance {args.tolerance:g} m)",
            file=err,
        )
        return 1
    return 0
