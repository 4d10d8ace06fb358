"""Shared fixtures: every test that touches DDS gets a ROS_DOMAIN_ID of its own, localhost only."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from soft_gripper_ros.sim.domain import allocate_domain_id, release_domain_id  # noqa: E402

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch):
    """A fresh domain id for this test (in-process rclpy and child processes)."""
    domain = allocate_domain_id()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        yield domain
    finally:
        release_domain_id(domain)


@pytest.fixture
def rclpy_context(ros_domain):
    """An initialised rclpy context on the test's own domain, shut down afterwards."""
    import rclpy
    from rclpy.context import Context

    from soft_gripper_ros.sim.domain import init_context

    ctx, _ = init_context(ros_domain, context=Context())
    try:
        yield ctx
    finally:
        if ctx.ok():
            rclpy.shutdown(context=ctx)
