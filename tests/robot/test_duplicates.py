"""Two processes that would publish on the same topics: the second is refused, a later one warned.

``vfoadr node`` and ``vfoadr sim-node`` read DDS discovery (Cyclone's built-in
``DCPSPublication`` topic) for a short window at start: another participant's writer on the
wrench topic (the node) or the pose topic (the vehicle) is one line and exit 2; one that joins
while a node runs is one warning line.
"""

from __future__ import annotations

import pytest

pytest.importorskip("cyclonedds")

from _procs import domain, interrupt, kill, spawn, wait_for

from vfoadr.errors import ParameterError
from vfoadr.robot import messages as m
from vfoadr.robot.dds import DISCOVERY_WINDOW, DUPLICATE_POLL, DdsSettings, _Bus, _Duplicates

SETS = ["--set", "simulation.t_final=1", "--set", "controller.t_off=0"]


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("vfoadr: error: "), err
    assert "Traceback" not in err
    return lines[0]


def test_the_discovery_window_is_a_fraction_of_a_second():
    assert 0 < DISCOVERY_WINDOW < 1 and DUPLICATE_POLL <= 1


def test_another_participants_writer_refuses_and_the_own_ones_do_not(caplog):
    import logging

    settings = DdsSettings(domain_id=domain())
    log = logging.getLogger("vfoadr.test_duplicates")
    first, second = _Bus(settings), _Bus(settings)
    try:
        kept = [
            first.writer(settings.wrench_topic, m.WrenchStamped),
            first.writer(settings.status_topic, m.String, latched=True),
        ]
        # its own writers are no duplicate to a participant
        _Duplicates(first, ("wrench_topic",), ("status_topic",), log).check_start()
        with pytest.raises(ParameterError) as exc:
            _Duplicates(second, ("wrench_topic",), ("status_topic",), log).check_start()
        text = str(exc.value)
        assert text.startswith("wrench_topic (--wrench-topic): /vfoadr/wrench (DDS topic ")
        assert "rt/vfoadr/wrench" in text and f"domain {settings.domain}" in text
        assert "geometry_msgs::msg::dds_::WrenchStamped_" in text and str(first.dp.guid) in text
        # a topic only warned of: a warning line, the start goes on
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger=log.name):
            _Duplicates(second, (), ("status_topic",), log).check_start()
        (rec,) = caplog.records
        assert "/vfoadr/status" in rec.getMessage() and "\n" not in rec.getMessage()
        # one warning per writer that joins later, not repeated
        dup = _Duplicates(second, ("pose_topic",), (), log)
        dup.check_start()
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger=log.name):
            kept.append(first.writer(settings.pose_topic, m.Odometry))
            assert wait_for(lambda: dup.poll() or bool(caplog.records), 10)
            dup.poll()
        (rec,) = caplog.records
        assert rec.getMessage().startswith("another participant publishes on /vfoadr/odom now:")
    finally:
        first.close()
        second.close()


def test_a_second_node_on_the_same_topics_exits_2_one_on_other_topics_starts():
    dom = str(domain())
    settings = DdsSettings(domain_id=int(dom))
    first = spawn("node", "paper-helix", *SETS, "--domain", dom, "--timeout", "30")
    second = third = None
    bus = _Bus(settings)
    try:
        mine = bus.reader(settings.wrench_topic, m.WrenchStamped)
        assert wait_for(lambda: bool(mine.get_matched_publications()), 60), "no first node"
        # the same topics, and other ones (the status topic is the same: a warning only)
        second = spawn("node", "paper-helix", *SETS, "--domain", dom)
        third = spawn(
            "node", "paper-helix", *SETS, "--domain", dom, "--timeout", "30",
            "--wrench-topic", "/auv2/wrench", "--pose-topic", "/auv2/odom",
        )  # fmt: skip
        _, err2 = second.communicate(timeout=60)
        assert second.returncode == 2, err2
        line = _one_error_line(err2)
        assert line.startswith("vfoadr: error: wrench_topic (--wrench-topic): /vfoadr/wrench ")
        assert f"DDS domain {dom} " in line and f"pid {first.pid}," in line
        theirs = bus.reader("/auv2/wrench", m.WrenchStamped)
        assert wait_for(lambda: bool(theirs.get_matched_publications()), 60), "no third node"
        rc3, _, err3 = interrupt(third)
        assert rc3 == 0, err3
        assert "ready" in err3 and "vfoadr: error" not in err3
        assert "another participant publishes on /vfoadr/status: " in err3
        # a publisher that joins later: one warning line of the running node, which goes on
        late = bus.writer(settings.wrench_topic, m.WrenchStamped)
        bus.wait(2 * DUPLICATE_POLL + 1.0)
        assert first.poll() is None
        del late
    finally:
        bus.close()
        rc1, _, err1 = interrupt(first)
        for proc in (first, second, third):
            if proc is not None:
                kill(proc)
    assert rc1 == 0, err1
    late = [x for x in err1.splitlines() if "publishes on /vfoadr/wrench now" in x]
    assert len(late) == 1 and "fight over the vehicle" in late[0], err1
    assert f"pid {first.pid}," not in err1  # its own writers are never reported
    assert "Traceback" not in err1


def test_a_second_sim_node_on_the_same_pose_topic_exits_2():
    dom = str(domain())
    settings = DdsSettings(domain_id=int(dom))
    first = spawn("sim-node", "paper-helix", *SETS, "--domain", dom, "--wait", "60")
    second = None
    bus = _Bus(settings)
    try:
        odom = bus.reader(settings.pose_topic, m.Odometry)
        assert wait_for(lambda: bool(odom.get_matched_publications()), 60), "no first vehicle"
        second = spawn("sim-node", "paper-helix", *SETS, "--domain", dom, "--wait", "60")
        _, err = second.communicate(timeout=60)
        assert second.returncode == 2, err
        line = _one_error_line(err)
        assert line.startswith("vfoadr: error: pose_topic (--pose-topic): /vfoadr/odom ")
        assert "nav_msgs::msg::dds_::Odometry_" in line and f"pid {first.pid}," in line
    finally:
        bus.close()
        interrupt(first)
        for proc in (first, second):
            if proc is not None:
                kill(proc)
