"""ROS 2 names as rcl and rmw check them; the node's topics distinct; the DDS domain and config.

The cases follow rcl's ``validate_topic_name.c`` and ``expand_topic_name.c`` and rmw's
``validate_full_topic_name.c``, ``validate_namespace.c`` and ``validate_node_name.c`` (ros2/rcl
c19dab5, ros2/rmw 33118c9): every check there has a name here that only it refuses.
"""

from __future__ import annotations

import pytest

from vfoadr.errors import ParameterError
from vfoadr.robot.dds import (
    DdsSettings,
    domain_from_environment,
    ros_namespace,
    ros_node_name,
    ros_topic_name,
)

GOOD_TOPICS = [
    # (name, node, namespace) -> expanded
    (("/a/b_2/c", "n", "/"), "/a/b_2/c"),
    (("a/b", "n", "/"), "/a/b"),
    (("a/b", "n", "/auv1"), "/auv1/a/b"),  # relative: in the node's namespace
    (("~", "n", "/"), "/n"),
    (("~x", "n", "/"), "/nx"),  # rcl checks '~/' from the 3rd character on: "~x" passes
    (("~/odom", "n", "/auv1"), "/auv1/n/odom"),
    (("{node}/x", "n", "/ns"), "/ns/n/x"),
    (("/{ns}/x", "n", "/"), "//x"),  # expands to a repeated '/': refused below, as rcl does
    (("{namespace}/x", "n", "/a"), "/a/x"),
    (("_a/B9", "n", "/"), "/_a/B9"),
    (("a__b", "n", "/"), "/a__b"),  # repeated _: the design page forbids it, rcl does not
    (("/" + "a" * 246, "n", "/"), "/" + "a" * 246),  # 247 characters: RMW_TOPIC_MAX_NAME_LENGTH
]


@pytest.mark.parametrize(("args", "full"), [g for g in GOOD_TOPICS if "//" not in g[1]])
def test_topics_expanded_as_rcl_expands_them(args, full):
    name, node, ns = args
    assert ros_topic_name(name, "t", node, ns) == full


BAD_TOPICS = [
    ("", "empty"),
    ("/", "end with a '/'"),
    ("a/", "end with a '/'"),
    ("1abc", "starts with a number"),
    ("a/2b", "starts with a number"),
    ("a//b", "repeated '/'"),
    ("a b", "characters other than"),
    ("a-b", "characters other than"),
    ("é", "characters other than"),  # letters are ASCII letters
    ("a\n", "characters other than"),  # a trailing newline (what '$' lets through)
    ("a/~", "'~' unless it is the first"),
    ("~xy", "not followed by a '/'"),
    ("{a", "unmatched"),
    ("a}", "unmatched"),
    ("{a{b}}", "substitution name"),
    ("{a/b}", "substitution name"),
    ("{9a}", "substitution name must not start with a number"),
    ("{a-b}", "substitution name that must not contain"),
    ("{xy}/a", "unknown substitution {xy}"),
    ("{}", "unknown substitution {}"),
    ("/{ns}/x", "repeated '/'"),  # the expansion is checked as a full name
    ("/" + "a" * 247, "at most 247"),
    (7, "a string"),
]


@pytest.mark.parametrize(("name", "why"), BAD_TOPICS)
def test_topics_refused_as_rcl_refuses_them(name, why):
    with pytest.raises(ParameterError) as e:
        ros_topic_name(name, "wrench_topic")
    msg = str(e.value)
    assert msg.startswith("wrench_topic: ") and why in msg, msg
    assert "\n" not in msg.replace(repr(name), "")


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("", "empty"),
        ("9x", "start with a digit"),
        ("a-b", "only letters"),
        ("a/b", "only letters"),
        ("a\n", "only letters"),
        ("ä", "only letters"),
        ("a" * 256, "at most 255"),
    ],
)
def test_node_names_as_rmw_checks_them(name, why):
    assert ros_node_name("_a9" + "b" * 252) == "_a9" + "b" * 252
    with pytest.raises(ParameterError, match=r"^name: ") as e:
        ros_node_name(name)
    assert why in str(e.value)


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("/a/", "end with a '/'"),
        ("/a//b", "repeated '/'"),
        ("/a/1", "starts with a number"),
        ("/a b", "characters other than"),
        ("/a\n", "characters other than"),
        ("/" + "a" * 245, "at most 245"),
    ],
)
def test_namespaces_as_rmw_checks_them(name, why):
    assert ros_namespace("") == ros_namespace("/") == "/"
    assert ros_namespace("auv1/x") == "/auv1/x"  # rcl adds the leading '/'
    assert ros_namespace("/" + "a" * 244) == "/" + "a" * 244
    with pytest.raises(ParameterError, match=r"^namespace: ") as e:
        ros_namespace(name)
    assert why in str(e.value)


def test_the_settings_expand_their_topics_in_the_node_namespace():
    s = DdsSettings(pose_topic="odom", wrench_topic="~/wrench", namespace="auv1", node_name="c")
    assert (s.pose_topic, s.wrench_topic, s.namespace) == ("/auv1/odom", "/auv1/c/wrench", "/auv1")
    assert s.status_topic == "/vfoadr/status"


@pytest.mark.parametrize(
    ("kwargs", "names"),
    [
        ({"wrench_topic": "/vfoadr/odom"}, "pose_topic (--pose-topic) and wrench_topic"),
        ({"pose_topic": "/vfoadr/status"}, "pose_topic (--pose-topic) and status_topic"),
        ({"wrench_topic": "vfoadr/status"}, "wrench_topic (--wrench-topic) and status_topic"),
        ({"wrench_topic": "/clock"}, "wrench_topic (--wrench-topic) and clock_topic"),
        ({"pose_topic": "odom", "wrench_topic": "/x/odom", "namespace": "/x"}, "pose_topic"),
    ],
)
def test_two_of_the_node_topics_the_same_refused_naming_both(kwargs, names):
    with pytest.raises(ParameterError) as e:
        DdsSettings(**kwargs)
    msg = str(e.value)
    assert msg.startswith(names) and "both are the topic" in msg, msg


@pytest.mark.parametrize(
    ("env", "dom"), [("", 0), ("  ", 0), ("7", 7), (" 42\n", 42), ("232", 232), ("0x10", 16),
                     ("017", 15), ("0", 0)],
)  # fmt: skip
def test_ros_domain_id_read_as_rcl_reads_it(monkeypatch, env, dom):
    monkeypatch.setenv("ROS_DOMAIN_ID", env)
    assert domain_from_environment() == dom
    assert DdsSettings().domain == dom


@pytest.mark.parametrize("env", ["x", "²", "٣", "-1", "1.5", "233", "5abc", "0x", "08", "1e2"])
def test_a_bad_ros_domain_id_is_refused_naming_the_variable(monkeypatch, env):
    monkeypatch.setenv("ROS_DOMAIN_ID", env)
    with pytest.raises(ParameterError, match=r"^ROS_DOMAIN_ID: must be an integer 0-232"):
        DdsSettings()


@pytest.mark.parametrize("dom", [-1, 233, True, 1.0, "3"])
def test_a_bad_domain_option_is_refused_naming_it(monkeypatch, dom):
    monkeypatch.setenv("ROS_DOMAIN_ID", "5")  # the option wins; its own problem is named
    with pytest.raises(ParameterError, match=r"^domain: must be an integer 0-232"):
        DdsSettings(domain_id=dom)


@pytest.mark.parametrize(
    ("args", "env", "first"),
    [
        (["--wrench-topic", "/vfoadr/odom"], {}, "pose_topic (--pose-topic) and wrench_topic"),
        (["--pose-topic", "/a\n"], {}, "pose_topic: "),
        (["--namespace", "/a/"], {}, "namespace: "),
        (["--name", "9x"], {}, "name: "),
        ([], {"ROS_DOMAIN_ID": "²"}, "ROS_DOMAIN_ID: "),
        ([], {"ROS_DOMAIN_ID": "300"}, "ROS_DOMAIN_ID: "),
    ],
)
def test_the_commands_refuse_bad_names_in_one_line_exit_2(monkeypatch, capsys, args, env, first):
    from vfoadr.cli import main

    for k, v in env.items():
        monkeypatch.setenv(k, v)
    assert main(["node", "paper-helix", *args]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("vfoadr: error: " + first), err


@pytest.mark.parametrize("uri", ["<CycloneDDS><Bogus/>", "file:///no/such/cyclonedds.xml"])
def test_a_bad_cyclonedds_uri_is_one_line_naming_it_exit_2(tmp_path, uri):
    pytest.importorskip("cyclonedds")
    import subprocess
    import sys

    from vfoadr.robot.sil import child_environment

    log = tmp_path / "node.mcap"
    env = {**child_environment(), "CYCLONEDDS_URI": uri}
    p = subprocess.run(
        [sys.executable, "-m", "vfoadr", "node", "paper-helix", "-q", "--duration", "1",
         "--mcap", str(log)],
        capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("vfoadr: error: CYCLONEDDS_URI: "), p.stderr
    assert not log.exists() and not list(tmp_path.iterdir())
