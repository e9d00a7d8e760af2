"""``vfoadr node`` as a process on loopback DDS: bad samples, a stopped publisher, SIGINT.

The test publishes odometry itself (through the package's DDS bus, in this process) and reads
the node's wrench and status topics.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

pytest.importorskip("cyclonedds")

from _procs import domain, interrupt, kill, spawn, wait_for

from vfoadr.robot import messages as m
from vfoadr.robot.dds import DdsSettings, _Bus, odometry_message, tau_from_wrench
from vfoadr.robot.node import Sample
from vfoadr.robot.sim_node import SimVehicle
from vfoadr.scenarios import load_scenario, parse_overrides

SETS = ["simulation.t_final=1", "controller.t_off=0"]


def test_node_survives_bad_samples_a_stopped_publisher_and_stops_on_sigint():
    dom = domain()
    settings = DdsSettings(domain_id=dom)
    fr = settings.frames
    node = spawn(
        "node", "paper-helix", *[a for s in SETS for a in ("--set", s)],
        "--domain", str(dom), "--timeout", "1.5",
    )  # fmt: skip
    bus = _Bus(settings)
    try:
        pose_w = bus.writer(settings.pose_topic, m.Odometry)
        cmd_r = bus.reader(settings.wrench_topic, m.WrenchStamped)
        status_r = bus.reader(settings.status_topic, m.String, latched=True)
        assert wait_for(
            lambda: pose_w.get_matched_subscriptions() and cmd_r.get_matched_publications(), 30
        ), "the node did not come up"
        statuses: list[str] = []

        def answers(wait: float) -> list:
            got: list = []
            t_end = time.monotonic() + wait
            while time.monotonic() < t_end:
                got += [c for c in cmd_r.take(N=32) if isinstance(c, m.WrenchStamped)]
                statuses.extend(s.data for s in status_r.take(N=8) if isinstance(s, m.String))
                if got:
                    break
                bus.wait(0.01)
            return got

        def ask(sample: Sample, wait: float = 5.0) -> list:
            pose_w.write(odometry_message(m, sample, fr))
            return answers(wait)

        def ns(c) -> int:
            return c.header.stamp.sec * 1_000_000_000 + c.header.stamp.nanosec

        b = load_scenario("paper-helix", parse_overrides(SETS)).build()
        sim = SimVehicle(b)
        cmds = []
        for _ in range(5):
            s = sim.measure()
            (c,) = ask(s)
            assert ns(c) == s.stamp_ns and c.header.frame_id == "base_link"
            cmds.append(tau_from_wrench(c, fr))
            sim.apply(cmds[-1])
        assert np.any(cmds[-1] != 0)
        k4 = s
        s5 = sim.measure()
        # duplicate stamp: counted, not answered again (its command went out once)
        assert ask(k4, wait=0.3) == []
        # NaN: rejected, the last good command held under the new stamp
        bad = Sample(s5.stamp_ns, np.where(np.arange(6) == 1, np.nan, s5.eta), s5.nu)
        (held,) = ask(bad)
        assert ns(held) == s5.stamp_ns and np.allclose(tau_from_wrench(held, fr), cmds[-1])
        # out of order (and the resend of k4, now older than the answered s5): dropped, no answer
        assert ask(Sample(k4.stamp_ns - 2_000_000, k4.eta, k4.nu), wait=0.3) == []
        assert ask(k4, wait=0.3) == []
        # the good sample 5 is taken, answered 1 ns after the held answer of its stamp
        (c5,) = ask(s5)
        assert ns(c5) == s5.stamp_ns + 1 and not np.allclose(tau_from_wrench(c5, fr), cmds[-1])
        # the publisher stops: after the 1.5 s timeout the command falls to zero
        t0 = time.monotonic()
        zero = answers(6.0)
        assert zero, "no zero command after the timeout"
        waited = time.monotonic() - t0
        assert 1.4 < waited < 4.0
        assert np.array_equal(tau_from_wrench(zero[0], fr), np.zeros(6))
        more = zero + answers(0.5)
        # every zero command stamped 1 ns after the one before: none is a repeated stamp
        assert [ns(c) for c in more] == [ns(c5) + 1 + i for i in range(len(more))]
        assert len(more) >= 2
        assert "timeout" in statuses
    finally:
        bus.close()
        rc, out, err = interrupt(node)
        kill(node)
    assert rc == 0, err
    assert "Traceback" not in err
    stats = json.loads(out.strip().splitlines()[-1])
    assert stats["rejected_nonfinite"] == 1 and stats["duplicates"] == 2
    assert stats["out_of_order"] == 1 and stats["timeouts"] == 1 and stats["steps"] == 6
    assert "rejected" in err and "zero command" in err


def test_node_bad_input_is_one_line_exit_2(capsys):
    from vfoadr.cli import main

    for args in (
        ["node", "paper-helix", "--pose-topic", "bad//name"],
        ["node", "paper-helix", "--body-frame", "base link"],
        ["node", "no-such-scenario"],
        ["sim-node", "paper-helix", "--wrench-topic", "9lives"],
        ["node", "paper-helix", "--domain", "999"],
        ["node", "paper-helix", "--timeout", "-1"],
        ["sil", "paper-helix", "--set", "simulation.h=-1"],
    ):
        assert main(args) == 2, args
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and err.startswith("vfoadr: error:"), err
