"""The controller's plain gripper services: ``/gripper/set_closed`` (SetBool), ``/grasp/cancel``.

A service call takes the route of an external ``/grasp/command`` message
(``LockstepParticipant.inject_external``): applied at the next tick, answered on ``/grasp/status``.
"""

from __future__ import annotations

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Int64, String
from std_srvs.srv import SetBool, Trigger

# the in-process bench graph and its spin helper (test/ is on sys.path under pytest)
from test_nodes_inprocess import TICK_S, _graph, _spin_until

from soft_gripper_ros.nodes.lockstep_ros import (
    COMMAND_QOS,
    EXTERNAL_SUFFIX,
    LockstepParticipant,
    tick_to_msg,
)
from soft_gripper_ros.nodes.roles import make_node
from soft_gripper_ros.sim.lockstep.barrier import Tick
from soft_gripper_ros.sim.participants.grasp_controller import (
    CANCEL_SERVICE,
    COMMAND_TOPIC,
    SET_CLOSED_SERVICE,
    STATUS_TOPIC,
)

pytestmark = pytest.mark.ros

FINGERS = ("p1", "p2", "p3")
TICK_BUDGET = 300
"""Simulated ticks a service command may take to show its effect."""
TICK_PERIOD_S = TICK_S
"""config/bench.yaml ``tick_period_s``."""

OPEN_ONLY_YAML = """\
sequences:
  open:
    description: Vent every finger segment.
    steps:
      - {kind: release, channels: [p1, p2, p3]}
"""


class ServiceUser(Node):
    """What a user's script does: service clients plus a /grasp/status listener."""

    def __init__(self, **kw) -> None:
        super().__init__("service_user", **kw)
        self.set_closed = self.create_client(SetBool, SET_CLOSED_SERVICE)
        self.cancel = self.create_client(Trigger, CANCEL_SERVICE)
        self.statuses: list[dict[str, str]] = []
        self.create_subscription(
            DiagnosticStatus,
            STATUS_TOPIC,
            lambda m: self.statuses.append({kv.key: kv.value for kv in m.values}),
            COMMAND_QOS,
        )

    def seen(self, sequence: str, phases: tuple[str, ...], since: int = 0) -> bool:
        return any(
            s["sequence"] == sequence and s["phase"] in phases for s in self.statuses[since:]
        )


def _call(ctx, nodes, client, request):
    future = client.call_async(request)
    assert _spin_until(ctx, nodes, future.done, 30.0), f"no response from {client.srv_name}"
    return future.result()


def _setpoints(valve) -> dict[str, float]:
    core = valve.participant.core
    return {ch: core.channels[ch].read().setpoint_gauge_pa for ch in FINGERS}


def test_services_close_cancel_open_through_the_command_path(rclpy_context) -> None:
    ctx = rclpy_context
    nodes = _graph(ctx, [])  # no autostart: nothing runs until a service call
    valve, ctl = nodes[1], nodes[4]
    user = ServiceUser(context=ctx)
    everything = [*nodes, user]
    try:
        assert _spin_until(
            ctx,
            everything,
            lambda: (
                ctl.lock.last_tick_index >= 5
                and user.set_closed.service_is_ready()
                and user.cancel.service_is_ready()
            ),
            60.0,
        ), "graph not ticking or services not up"
        assert all(v == 0.0 for v in _setpoints(valve).values())

        def within_budget(done):
            start = ctl.lock.last_tick_index
            return lambda: done() or ctl.lock.last_tick_index > start + TICK_BUDGET

        # close
        n0 = len(user.statuses)
        before = ctl.lock.last_tick_index
        res = _call(ctx, everything, user.set_closed, SetBool.Request(data=True))
        assert res.success, res.message
        assert "'close'" in res.message and "next tick" in res.message

        def closed() -> bool:
            return user.seen("close", ("running", "succeeded"), n0) and all(
                v > 0.0 for v in _setpoints(valve).values()
            )

        _spin_until(ctx, everything, within_budget(closed))
        assert closed(), (user.statuses[n0:], _setpoints(valve))
        # applied at a tick after the call, never retroactively
        first = next(s for s in user.statuses[n0:] if s["sequence"] == "close")
        assert float(first["time_s"]) >= (before + 1) * TICK_PERIOD_S - 1e-6
        # the command went through the inbox; the controller republishes the commands it applies
        # on /grasp/command (the bag holds them, stamped with the tick they take effect from)
        assert user.count_publishers(COMMAND_TOPIC) == 1

        # cancel (cancel_action hold: the setpoints stay)
        n1 = len(user.statuses)
        res = _call(ctx, everything, user.cancel, Trigger.Request())
        assert res.success, res.message
        assert "cancel" in res.message

        def canceled() -> bool:
            return any(
                s["sequence"] == "close" and s["phase"] == "canceled" and s["outcome"] == "canceled"
                for s in user.statuses[n1:]
            )

        _spin_until(ctx, everything, within_budget(canceled))
        assert canceled(), user.statuses[n1:]
        assert all(v > 0.0 for v in _setpoints(valve).values())

        # open: every finger line back to 0 gauge
        n2 = len(user.statuses)
        res = _call(ctx, everything, user.set_closed, SetBool.Request(data=False))
        assert res.success, res.message
        assert "'open'" in res.message

        def opened() -> bool:
            return user.seen("open", ("running", "succeeded"), n2) and all(
                v == 0.0 for v in _setpoints(valve).values()
            )

        _spin_until(ctx, everything, within_budget(opened))
        assert opened(), (user.statuses[n2:], _setpoints(valve))
    finally:
        for n in everything:
            n.destroy_node()


def test_set_closed_without_a_close_sequence_fails_cleanly(rclpy_context, tmp_path) -> None:
    ctx = rclpy_context
    seq = tmp_path / "open_only.yaml"
    seq.write_text(OPEN_ONLY_YAML, encoding="utf-8")
    ctl = make_node(
        "controller",
        context=ctx,
        parameter_overrides=[Parameter("sequences_file", value=str(seq))],
    )
    user = ServiceUser(context=ctx)
    nodes = [ctl, user]
    external = COMMAND_TOPIC + EXTERNAL_SUFFIX
    try:
        assert _spin_until(ctx, nodes, user.set_closed.service_is_ready, 30.0)
        res = _call(ctx, nodes, user.set_closed, SetBool.Request(data=True))
        assert not res.success
        assert "'close'" in res.message and "not loaded" in res.message
        assert "open" in res.message
        assert ctl.lock._inbox.received(external) == 0  # nothing queued
        # the node is still serving: false -> open is loaded and queued for the next tick
        res = _call(ctx, nodes, user.set_closed, SetBool.Request(data=False))
        assert res.success, res.message
        assert ctl.lock._inbox.received(external) == 1
    finally:
        for n in nodes:
            n.destroy_node()


def test_inject_external_needs_an_external_subscription(rclpy_context) -> None:
    node = Node("inject_probe", context=rclpy_context)
    delivered: list[list[tuple[str, object]]] = []
    lock = LockstepParticipant(node, "probe", lambda tick, d: delivered.append(d))
    try:
        lock.subscribe(Int64, "/toy/counted")
        lock.subscribe(String, "/toy/cmd", COMMAND_QOS, external=True)
        with pytest.raises(ValueError, match="/toy/counted"):
            lock.inject_external("/toy/counted", Int64(data=1))
        with pytest.raises(ValueError, match="/toy/never_subscribed"):
            lock.inject_external("/toy/never_subscribed", String(data="x"))
        msg = String(data="close")
        lock.inject_external("/toy/cmd", msg)
        assert delivered == []  # not before the next tick
        # the next tick (as the /sim/tick callback gets it) delivers it under the plain name
        lock._on_tick_msg(tick_to_msg(Tick(0, 0, {"/toy/counted": 0}), ["inject_probe"]))
        assert delivered == [[("/toy/cmd", msg)]]
    finally:
        node.destroy_node()
