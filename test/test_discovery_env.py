"""``sim/domain.ros_env``: localhost-only and a private domain unless the user set discovery."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from soft_gripper_ros.sim import domain as dom
from soft_gripper_ros.sim.domain import (
    DISCOVERY_VARIABLES,
    RosEnvError,
    applied,
    init_context,
    local_ros_env,
    ros_env,
    shutdown_context,
)

CLEAN = {"PATH": "/usr/bin", "HOME": "/root"}
"""A user's environment with no ROS discovery variable."""


def test_default_is_localhost_on_the_private_domain() -> None:
    ros = ros_env(17, CLEAN)
    assert ros.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert ros.env["ROS_DOMAIN_ID"] == "17" and ros.domain_id == 17
    assert ros.env["RMW_IMPLEMENTATION"] == "rmw_fastrtps_cpp"
    assert "ROS_STATIC_PEERS" not in ros.env
    assert ros.local and not ros.from_user and not ros.owns_domain
    assert ros.env["PATH"] == "/usr/bin"
    assert "localhost only" in ros.description and "ROS_DOMAIN_ID=17" in ros.description
    assert CLEAN == {"PATH": "/usr/bin", "HOME": "/root"}, "base must not be changed"


@pytest.mark.parametrize("value", ["SUBNET", "subnet", "SYSTEM_DEFAULT"])
def test_users_range_is_kept_and_the_domain_is_the_ros_default(value: str) -> None:
    ros = ros_env(17, {**CLEAN, "ROS_AUTOMATIC_DISCOVERY_RANGE": value})
    assert ros.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == value.upper()
    # a private id cannot be known by the other machine: ROS's default domain
    assert ros.domain_id == 0 and ros.env["ROS_DOMAIN_ID"] == "0"
    assert not ros.local
    assert f"ROS_AUTOMATIC_DISCOVERY_RANGE={value.upper()} (yours)" in ros.description
    assert "may leave this machine" in ros.description


def test_users_domain_id_is_kept_over_the_private_one() -> None:
    ros = ros_env(17, {**CLEAN, "ROS_DOMAIN_ID": "42"})
    assert ros.domain_id == 42 and ros.env["ROS_DOMAIN_ID"] == "42"
    assert ros.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST" and ros.local
    assert "ROS_DOMAIN_ID=42 (yours)" in ros.description


def test_static_peers_keep_the_localhost_range() -> None:
    """ROS_STATIC_PEERS alone: unicast to the peers, no multicast (ROS's documented combo)."""
    ros = ros_env(17, {**CLEAN, "ROS_STATIC_PEERS": "192.0.2.1; 192.0.2.2", "ROS_DOMAIN_ID": "5"})
    assert ros.env["ROS_STATIC_PEERS"] == "192.0.2.1; 192.0.2.2"
    assert ros.static_peers == ("192.0.2.1", "192.0.2.2")
    assert ros.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert ros.domain_id == 5 and not ros.local
    assert "ROS_STATIC_PEERS=192.0.2.1;192.0.2.2 (yours)" in ros.description


def test_users_rmw_is_kept() -> None:
    ros = ros_env(17, {**CLEAN, "RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"})
    assert ros.env["RMW_IMPLEMENTATION"] == "rmw_cyclonedds_cpp"
    assert "RMW_IMPLEMENTATION=rmw_cyclonedds_cpp (yours)" in ros.description
    assert ros.local and ros.domain_id == 17


def test_blank_values_count_as_unset() -> None:
    ros = ros_env(17, {**CLEAN, "ROS_DOMAIN_ID": " ", "ROS_AUTOMATIC_DISCOVERY_RANGE": ""})
    assert ros.domain_id == 17 and ros.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


@pytest.mark.parametrize(
    ("var", "value"),
    [
        ("ROS_AUTOMATIC_DISCOVERY_RANGE", "EVERYWHERE"),
        ("ROS_DOMAIN_ID", "abc"),
        ("ROS_DOMAIN_ID", "233"),
        ("ROS_DOMAIN_ID", "-1"),
    ],
)
def test_invalid_user_values_are_named(var: str, value: str) -> None:
    with pytest.raises(RosEnvError, match=f"{var}='{value}'"):
        ros_env(17, {**CLEAN, var: value})


def test_nodes_share_one_domain_without_a_private_one() -> None:
    """``private_domain=False`` (ros2 run / ros2 launch): the user's id or 0, still local."""
    ros = ros_env(None, CLEAN, private_domain=False)
    assert ros.domain_id == 0 and not ros.owns_domain and ros.local


def test_allocates_and_releases_a_private_domain(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SOFT_GRIPPER_DOMAIN_LOCK_DIR", str(tmp_path))
    ros = ros_env(None, CLEAN)
    lock = tmp_path / "soft_gripper_ros_domains" / f"{ros.domain_id}.lock"
    assert ros.owns_domain and lock.read_text() == str(os.getpid())
    assert dom.DOMAIN_MIN <= ros.domain_id <= dom.DOMAIN_MAX
    ros.release()
    assert not lock.exists()


def test_local_ros_env_no_longer_overwrites_the_user() -> None:
    """Issue 7: it forced LOCALHOST and rmw_fastrtps_cpp over the user's values."""
    env = local_ros_env(
        9, {**CLEAN, "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "RMW_IMPLEMENTATION": "x"}
    )
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET" and env["RMW_IMPLEMENTATION"] == "x"
    assert local_ros_env(9, CLEAN)["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"


def test_launcher_children_get_ros_env(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from soft_gripper_ros.sim.launcher import Launcher

    for var in DISCOVERY_VARIABLES:
        monkeypatch.delenv(var, raising=False)
    with Launcher(tmp_path, domain_id=23) as launcher:
        assert launcher.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
        assert launcher.env["ROS_DOMAIN_ID"] == "23"
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
    monkeypatch.setenv("ROS_DOMAIN_ID", "44")
    with Launcher(tmp_path, domain_id=23) as launcher:
        assert launcher.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
        assert launcher.env["ROS_DOMAIN_ID"] == "44"


def test_applied_sets_and_restores_the_process_environment(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("ROS_STATIC_PEERS", "192.0.2.9")
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    ros = ros_env(31, CLEAN)
    with applied(ros):
        assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
        assert os.environ["ROS_DOMAIN_ID"] == "31"
        assert "ROS_STATIC_PEERS" not in os.environ
    assert os.environ["ROS_STATIC_PEERS"] == "192.0.2.9"
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE" not in os.environ


def test_init_context_uses_the_private_domain_and_leaves_environ_alone(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    pytest.importorskip("rclpy")
    for var in DISCOVERY_VARIABLES:
        monkeypatch.delenv(var, raising=False)
    before = dict(os.environ)
    domain = dom.allocate_domain_id()
    try:
        ctx, ros = init_context(domain)
        try:
            assert ctx.ok() and ctx.get_domain_id() == domain
            assert ros.local and "localhost only" in ros.description
            assert dict(os.environ) == before
        finally:
            shutdown_context(ctx, ros)
        assert not ctx.ok()
    finally:
        dom.release_domain_id(domain)


def test_init_context_allocates_when_no_domain_is_given(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("rclpy")
    for var in DISCOVERY_VARIABLES:
        monkeypatch.delenv(var, raising=False)
    ctx, ros = init_context()
    lock = dom._lock_dir() / f"{ros.domain_id}.lock"
    try:
        assert ros.owns_domain and ctx.get_domain_id() == ros.domain_id and lock.exists()
    finally:
        shutdown_context(ctx, ros)
    assert not lock.exists()


def test_init_context_on_the_default_context_for_nodes(monkeypatch: pytest.MonkeyPatch) -> None:
    """How a node's ``main`` uses it: the global context, ``--ros-args``, one shared domain."""
    rclpy = pytest.importorskip("rclpy")
    from rclpy.utilities import get_default_context

    for var in DISCOVERY_VARIABLES:
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(dom.allocate_domain_id()))
    try:
        ctx, ros = init_context(
            args=["prog", "--ros-args", "-p", "x:=1"],
            context=get_default_context(),
            private_domain=False,
        )
        try:
            assert ctx is get_default_context() and rclpy.ok()
            assert ctx.get_domain_id() == int(os.environ["ROS_DOMAIN_ID"])
            assert ros.from_user == {"ROS_DOMAIN_ID"} and ros.local
        finally:
            shutdown_context(ctx, ros)
        assert not rclpy.ok()
    finally:
        dom.release_domain_id(int(os.environ["ROS_DOMAIN_ID"]))


def test_description_never_calls_the_ros_default_domain_private() -> None:
    ros = ros_env(None, CLEAN, private_domain=False)
    assert "ROS_DOMAIN_ID=0 (ROS default)" in ros.description and "private" not in ros.description
    assert "localhost only" in ros.description


def test_consecutive_allocations_do_not_reuse_the_domain_just_released() -> None:
    """The next run of one process (the next test of a pytest worker) gets another domain: the
    node processes of the last run end without their DDS teardown, and their participants
    linger on their domain for the DDS lease."""
    first = dom.allocate_domain_id()
    dom.release_domain_id(first)
    second = dom.allocate_domain_id()
    dom.release_domain_id(second)
    assert second != first
    assert dom.DOMAIN_MIN <= second <= dom.DOMAIN_MAX
