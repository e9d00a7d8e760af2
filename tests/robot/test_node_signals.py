"""SIGINT, SIGTERM and SIGHUP stop the robot commands the same way; `vfoadr sil` leaves no node.

Each node process is fed a few measurements over loopback DDS, then sent its signal: it must
exit 0 with its counters on stdout and its MCAP log closed with a summary, readable by the
``mcap`` reader, holding one message per answered measurement on each logged topic.
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds")
pytest.importorskip("mcap_ros2")

from _procs import domain, kill, spawn, wait_for
from mcap.reader import make_reader

from vfoadr.robot import messages as m
from vfoadr.robot.dds import DdsSettings, _Bus, odometry_message
from vfoadr.robot.sim_node import SimVehicle
from vfoadr.scenarios import load_scenario, parse_overrides

SETS = ["simulation.t_final=1", "controller.t_off=0"]
STEPS = 4


def _feed(settings: DdsSettings, n: int) -> int:
    """Publish n measurements and wait for their answers; the number answered."""
    bus = _Bus(settings)
    try:
        pose_w = bus.writer(settings.pose_topic, m.Odometry)
        cmd_r = bus.reader(settings.wrench_topic, m.WrenchStamped)
        assert wait_for(
            lambda: pose_w.get_matched_subscriptions() and cmd_r.get_matched_publications(), 30
        ), "the node did not come up"
        sim = SimVehicle(load_scenario("paper-helix", parse_overrides(SETS)).build())
        got = 0
        for _ in range(n):
            pose_w.write(odometry_message(m, sim.measure(), settings.frames))
            t_end = time.monotonic() + 5.0
            answer = []
            while not answer and time.monotonic() < t_end:
                answer = [c for c in cmd_r.take(N=8) if isinstance(c, m.WrenchStamped)]
                bus.wait(0.01)
            got += bool(answer)
            sim.apply([0.0] * 6)
        return got
    finally:
        bus.close()


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM", "SIGHUP"])
def test_a_stop_signal_closes_the_mcap_log_and_exits_0(signame, tmp_path: Path):
    dom = domain()
    log = tmp_path / "node.mcap"
    node = spawn(
        "node", "paper-helix", *[a for s in SETS for a in ("--set", s)],
        "--domain", str(dom), "--mcap", str(log), "--timeout", "30",
    )  # fmt: skip
    try:
        assert _feed(DdsSettings(domain_id=dom), STEPS) == STEPS
        node.send_signal(getattr(signal, signame))
        out, err = node.communicate(timeout=20)
    finally:
        kill(node)
    assert node.returncode == 0, err
    assert "Traceback" not in err
    assert json.loads(out.strip().splitlines()[-1])["steps"] == STEPS
    with open(log, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        counts = {}
        for _, channel, _ in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == sum(counts.values())
    assert counts and set(counts.values()) == {STEPS}, counts
    assert not list(tmp_path.glob(".*")), "a temporary file was left behind"


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(c) for c in text.split()]


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has ended


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
@pytest.mark.parametrize("signame", ["SIGTERM", "SIGHUP"])
def test_sil_stopped_by_a_signal_leaves_no_node_process(signame):
    dom = domain()
    sil = spawn(
        "sil", "paper-helix", "--set", "simulation.t_final=600", "--domain", str(dom),
        "--mode", "realtime", "-q",
    )  # fmt: skip
    child: list[int] = []
    try:
        assert wait_for(lambda: bool(child.extend(_children(sil.pid)) or child), 30)
        time.sleep(3.0)  # the node is up and the vehicle running
        sil.send_signal(getattr(signal, signame))
        _, err = sil.communicate(timeout=30)
        gone = wait_for(lambda: not any(_alive(c) for c in child), 15)
    finally:
        kill(sil)
        for c in child:
            if _alive(c):
                os.kill(c, signal.SIGKILL)
    assert sil.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    assert gone, f"the node process {child} outlived vfoadr sil"


@pytest.mark.slow
@pytest.mark.parametrize("signame", ["SIGTERM", "SIGHUP"])
def test_sim_node_stopped_by_a_signal_writes_what_it_has_like_sigint(signame, tmp_path):
    # no controller node: the vehicle waits for one, and the signal ends the wait as SIGINT does
    nc, log = tmp_path / "sim.nc", tmp_path / "sim.mcap"
    sim = spawn(
        "sim-node", "paper-helix", "--set", "simulation.t_final=1", "--domain", str(domain()),
        "--result", str(nc), "--mcap", str(log), "--wait", "60",
    )  # fmt: skip
    try:
        time.sleep(4.0)  # imported, built and waiting for the node
        assert sim.poll() is None
        sim.send_signal(getattr(signal, signame))
        out, err = sim.communicate(timeout=20)
    finally:
        kill(sim)
    assert sim.returncode == 1, err
    assert "Traceback" not in err and "no controller node" not in err
    summary = json.loads(out.strip().splitlines()[-1])
    assert summary["steps"] == 0 and summary["final_e_p"] is None
    assert nc.is_file() and log.is_file()
    with open(log, "rb") as fh:
        assert make_reader(fh).get_summary() is not None


def test_the_stop_handlers_set_the_event_then_raise_and_keep_an_inherited_ignore():
    import threading

    from vfoadr.robot.cli import _Interrupt

    before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    stop = threading.Event()
    with _Interrupt(stop):
        os.kill(os.getpid(), signal.SIGHUP)
        time.sleep(0.01)
        assert stop.is_set()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.01)
    assert {s: signal.getsignal(s) for s in before} == before
    # nohup: an ignored SIGHUP stays ignored
    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        stop = threading.Event()
        with _Interrupt(stop):
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(0.01)
            assert not stop.is_set()
            assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, old)
