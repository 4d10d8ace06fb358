"""``sim_clock``: publishes ``/clock`` and drives the lockstep barrier.

Parameters (all read-only): ``participants`` (names that must acknowledge every tick),
``tick_period_s``, ``real_time_factor`` (1.0 = wall-clock pace, 0 = as fast as possible),
``start_paused``, ``max_sim_time_s`` (0 = run until stopped), ``startup_grace_s``,
``stall_warn_s`` (wall seconds without progress before the clock warns which participants a
tick is waiting for), ``participant_timeout_s`` / ``ack_timeout_s`` (when a participant that
keeps a tick waiting is dropped: as fast as possible / wall-clock pace), ``rejoin_settle_s``,
``heartbeat_period_s``. Timeouts, watchdogs and rejoining: ``docs/RELIABILITY_NODES.md``.
Service ``/sim/pause`` (``std_srvs/SetBool``: true pauses, false resumes).
"""

from __future__ import annotations

import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import SetBool

from soft_gripper_ros.nodes.convert import stamp_msg
from soft_gripper_ros.nodes.lockstep_ros import (
    ACK_TOPIC,
    DROPPED_KIND,
    EVERY_KEY,
    HEARTBEAT_KIND,
    INSTANCE_KEY,
    OWN_STALL_S,
    REBASED_KEY,
    SAME_TICK_KEY,
    SYNC_QOS,
    TICK_TOPIC,
    ack_requests_stop,
    adopt_clock,
    decode_counts,
    msg_value,
    no_pub_events,
    no_sub_events,
    notice_msg,
    tick_to_msg,
    tick_topic,
)
from soft_gripper_ros.nodes.params import ParamSpec, declare_and_read
from soft_gripper_ros.nodes.runner import run_node
from soft_gripper_ros.sim.lockstep.barrier import LockstepError, TickCoordinator

CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

PARAMS = [
    ParamSpec(
        "participants",
        [],
        "Participant names that must acknowledge every tick (valve_bank, egripper_plant, ...).",
        kind="string_array",
    ),
    ParamSpec("tick_period_s", 0.002, "Simulated time per tick [s].", low=1e-5, high=0.1),
    ParamSpec(
        "real_time_factor",
        0.0,
        "Simulated seconds per wall second; 1.0 = wall-clock pace, 0 = as fast as possible.",
        low=0.0,
        high=1000.0,
    ),
    ParamSpec("start_paused", False, "Wait for /sim/pause false before tick 0."),
    ParamSpec(
        "max_sim_time_s",
        0.0,
        "End the run at this simulated time [s] (one final tick, then stop); 0 = never.",
        low=0.0,
        high=1e7,
    ),
    ParamSpec(
        "startup_grace_s",
        0.5,
        "Wall time between 'all participants ready' and tick 0 [s].",
        low=0.0,
        high=60.0,
    ),
    ParamSpec(
        "exit_when_finished",
        True,
        "Exit (code 0) once the final tick of a run is acknowledged by every participant.",
    ),
    ParamSpec(
        "participant_timeout_s",
        30.0,
        "Wall seconds a tick may wait for a participant before sim_clock drops it from the "
        "lockstep (ERROR on /diagnostics, every node told: valves vent, controller aborts) and "
        "goes on without it; 0 = wait forever.",
        low=0.0,
        high=3600.0,
    ),
    ParamSpec(
        "ack_timeout_s",
        1.0,
        "Wall-clock mode (real_time_factor > 0): wall seconds a participant may take to "
        "acknowledge a tick before sim_clock drops it (the watchdog; the machine stalls "
        "40-80 ms several times a second: keep a margin of several tick periods); "
        "0 = use participant_timeout_s.",
        low=0.0,
        high=3600.0,
    ),
    ParamSpec(
        "rejoin_settle_s",
        0.5,
        "Wall seconds a restarted participant must have been 'ready' (its subscriptions "
        "matched, their transient-local history received) before sim_clock re-admits it at "
        "the next tick boundary.",
        low=0.0,
        high=60.0,
    ),
    ParamSpec(
        "heartbeat_period_s",
        0.25,
        "While no tick goes out (paused, waiting for a participant), sim_clock sends a "
        "heartbeat on /sim/tick this often (wall), so the participants' clock watchdog "
        "(clock_timeout_s) does not fire while the clock is alive.",
        low=0.01,
        high=60.0,
    ),
    ParamSpec(
        "optional_participants",
        ["recorder", "player"],
        "Participants whose loss is not a bench fault: dropped after participant_timeout_s "
        "without telling the others to go to their safe state (the bench goes on).",
    ),
    ParamSpec(
        "summary_file",
        "",
        "Write a JSON summary of the run (ticks, simulated and wall time, messages published "
        "per topic) to this path when it finishes; '' = none.",
    ),
    ParamSpec(
        "stall_warn_s",
        10.0,
        "Warn when a tick is unacknowledged this long (wall) [s].",
        low=0.1,
        high=3600.0,
    ),
]


class SimClockNode(Node):
    """The lockstep coordinator and ``/clock`` publisher."""

    def __init__(self, **kwargs) -> None:
        super().__init__("sim_clock", **kwargs)
        p = declare_and_read(self, PARAMS)
        if not p["participants"]:
            from soft_gripper_ros.nodes.params import ParameterError

            raise ParameterError("participants=[] must name at least one participant")
        self._period_ns = int(round(p["tick_period_s"] * 1e9))
        self._rtf = p["real_time_factor"]
        self._max_ns = int(round(p["max_sim_time_s"] * 1e9))
        self._grace_s = p["startup_grace_s"]
        self._stall_warn_s = p["stall_warn_s"]
        self._paused = bool(p["start_paused"])
        self._exit_when_finished = bool(p["exit_when_finished"])
        self._summary_file = str(p["summary_file"])
        self._timeout_s = float(p["participant_timeout_s"])
        self._first_step_timeout_s = self._timeout_s  # a rejoiner's first tick (compiles)
        self._exempt_through = 1  # ticks 0 and 1: kernels compile
        if self._rtf > 0 and p["ack_timeout_s"] > 0:
            self._timeout_s = float(p["ack_timeout_s"])  # the wall-clock watchdog
        self._timeout_name = (
            "ack_timeout_s" if self._rtf > 0 and p["ack_timeout_s"] > 0 else "participant_timeout_s"
        )
        self._settle_s = float(p["rejoin_settle_s"])
        self._heartbeat_s = float(p["heartbeat_period_s"])
        self._last_sent_wall = time.monotonic()
        self._candidate_since: dict[str, float] = {}
        self._instances: dict[str, str] = {}
        self._rebase_wall = 0.0
        self._optional = set(p["optional_participants"])
        self._diag_pub = self.create_publisher(
            DiagnosticArray, "/diagnostics", SYNC_QOS, event_callbacks=no_pub_events()
        )
        self._tick0_wall: float | None = None
        self._finish_reported = False
        self._coord = TickCoordinator(p["participants"], self._period_ns)
        self._node_names: dict[str, str] = {}
        self._max_reported = False
        self._clock_pub = self.create_publisher(
            ClockMsg, "/clock", CLOCK_QOS, event_callbacks=no_pub_events()
        )
        # its own ROS time (use_sim_time, the default of every node here) is set as it issues a
        # tick, not by taking back its own /clock message (a delivery per tick to itself)
        self._ros_clock = adopt_clock(self)
        self._tick_pub = self.create_publisher(
            DiagnosticStatus, TICK_TOPIC, SYNC_QOS, event_callbacks=no_pub_events()
        )
        self._period_pubs: dict[int, Any] = {}
        """Step period n > 1 -> the publisher of ``/sim/tick/every_<n>`` (created when a
        participant's ready ack names that period)."""
        self._period_sent: dict[int, float] = {}
        """Step period n > 1 -> wall time of the clock's last message on its topic."""
        self.create_subscription(
            DiagnosticStatus, ACK_TOPIC, self._on_ack, SYNC_QOS, event_callbacks=no_sub_events()
        )
        self.create_service(SetBool, "/sim/pause", self._on_pause)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._all_ready_wall: float | None = None
        self._wall_start: float | None = None
        self._sim_start_ns = 0
        self._last_progress_wall = time.monotonic()
        self._ready_paused_logged = False
        self._last_timer_wall = self._last_progress_wall
        self._warned_at = 0.0
        # housekeeping (watchdog, heartbeat, stall warnings) every 50 ms; the ticks themselves
        # are driven by the acks and, paced, by a one-shot timer armed for the next tick's due
        # time (due times are absolute: no drift). A periodic pace timer at a quarter period
        # woke this process ~4x per tick at x1 for nothing (session 11: ~0.4 ms of CPU per tick).
        self.create_timer(0.05, self._on_timer, clock=steady)
        self._pace_timer = None
        if self._rtf > 0:
            self._pace_timer = self.create_timer(1.0, self._on_pace, clock=steady)
            self._pace_timer.cancel()
        self.get_logger().info(
            f"waiting for participants {list(self._coord.participants)}; tick "
            f"{p['tick_period_s'] * 1e3:g} ms, real_time_factor {self._rtf:g}"
            + (" (paused: call /sim/pause false)" if self._paused else "")
        )

    @property
    def sim_time_ns(self) -> int:
        """Stamp of the current tick [ns] (0 before tick 0)."""
        return max(0, self._coord.current_index) * self._period_ns

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        was = self._paused
        self._paused = bool(request.data)
        if was and not self._paused and self._wall_start is not None:
            # resume pacing from now
            self._wall_start = time.monotonic()
            self._sim_start_ns = self.sim_time_ns
        response.success = True
        response.message = "paused" if self._paused else "running"
        self._maybe_advance()
        return response

    def _on_ack(self, msg: DiagnosticStatus) -> None:
        if msg.message:
            self._node_names[msg.name] = msg.message
        same_tick = msg_value(msg, SAME_TICK_KEY)
        every = msg_value(msg, EVERY_KEY)
        rebased = msg_value(msg, REBASED_KEY)
        instance = msg_value(msg, INSTANCE_KEY)
        index = int(msg.hardware_id)
        try:
            event = self._coord.on_ack(
                msg.name,
                index,
                decode_counts(msg.values),
                stop=ack_requests_stop(msg),
                same_tick=None if same_tick is None else [t for t in same_tick.split(",") if t],
                rebased=None if rebased is None else int(rebased),
                every=None if every is None else int(every),
            )
        except (LockstepError, ValueError) as exc:
            self.get_logger().error(str(exc))
            return
        if instance:
            self._instances[msg.name] = instance
        if event is not None:
            self._candidate_since.setdefault(msg.name, time.monotonic())
        if event == "restarted":
            k = self._coord.current_index
            self._publish_diag(
                DiagnosticStatus.ERROR,
                msg.name,
                f"participant {msg.name} restarted (ready again at tick {k}): dropped from the "
                "lockstep; it rejoins at the next tick boundary",
                {"participant": msg.name, "tick": str(k), "cause": "restarted"},
            )
            self.get_logger().error(f"{msg.name} restarted at tick {k}: dropped, rejoining")
            self._announce_dropped()
        elif event == "rejoin":
            self.get_logger().warning(
                f"{msg.name} is ready again: re-admitted at a tick boundary after "
                f"{self._settle_s:g} s (rejoin_settle_s)"
            )
        if rebased is not None and self._coord.rebase_pending is None and self._rebase_wall:
            self._rebase_done()
        self._maybe_advance()

    def _publish_diag(self, level: int, name: str, text: str, values: dict[str, str]) -> None:
        """One status on /diagnostics (counted: the recorder expects it like a participant's)."""
        msg = DiagnosticArray()
        msg.header.stamp = stamp_msg(self.sim_time_ns)
        msg.status.append(
            DiagnosticStatus(
                level=level,
                name=f"sim_clock/{name}",
                message=text,
                hardware_id=self._node_names.get(name, name),
                values=[KeyValue(key=k, value=v) for k, v in values.items()],
            )
        )
        self._diag_pub.publish(msg)
        self._coord.add_own("/diagnostics")

    def _announce_dropped(self) -> None:
        """Tell the participants now (not with the next tick): consumers blocked on a dropped
        participant's same-tick output are released and finish the current tick."""
        self._send_all(
            notice_msg(
                DROPPED_KIND,
                self._coord.current_index,
                self._dropped_nodes(),
                f"dropped {sorted(self._coord.dropped)}",
                self._out(),
            ),
            time.monotonic(),
        )

    def _drop_stalled(self, now: float) -> None:
        """Drop the participants that kept the current tick waiting over the timeout
        (``participant_timeout_s``, or ``ack_timeout_s`` at wall-clock pace); only the roots:
        a participant blocked on a stalled one's same-tick output is released instead."""
        # ticks 0 and 1 are exempt: a participant's first step may compile its kernels; a
        # rebase and the tick after it wait participant_timeout_s (if longer than ack_timeout_s)
        if not self._timeout_s or self._coord.current_index < 2 or self._coord.finished:
            return
        waited = now - self._last_progress_wall
        timeout = self._timeout_s
        if (
            self._coord.rebase_pending is not None
            or self._coord.current_index <= self._exempt_through
        ):
            # the rejoiner replays its transient-local history, then compiles in its first step
            if not self._first_step_timeout_s:
                return
            timeout = max(timeout, self._first_step_timeout_s)
        if waited < timeout:
            return
        if self._coord.rebase_pending is not None:
            self._give_up_rebase(now)
            return
        missing = self._coord.missing()
        if not missing:
            return
        roots = self._coord.stalled_roots()
        k = self._coord.current_index
        for name in roots:
            self._coord.drop(name)
            optional = name in self._optional
            self._publish_diag(
                DiagnosticStatus.WARN if optional else DiagnosticStatus.ERROR,
                name,
                f"participant {name} did not acknowledge tick {k} within {timeout:g} s "
                f"(wall, {self._timeout_name}): dropped from the lockstep"
                + ("; optional, the bench goes on" if optional else "; the bench goes safe"),
                {
                    "participant": name,
                    "tick": str(k),
                    "waited_s": f"{waited:.3f}",
                    self._timeout_name: f"{timeout:g}",
                    "cause": "no acknowledgement",
                },
            )
        blocked = sorted(set(missing) - set(roots))
        self.get_logger().error(
            f"dropped {roots}: no ack for tick {k} in {waited:.1f} s ({self._timeout_name} "
            f"{timeout:g}); the bench goes on without them"
            + (
                f" ({blocked} were waiting for their same-tick outputs: released)"
                if blocked
                else ""
            )
        )
        self._announce_dropped()
        self._last_progress_wall = now
        self._maybe_advance()

    def _maybe_rejoin(self, now: float) -> bool:
        """Start a rebase for the rejoin candidates that settled; True when one was sent."""
        if self._coord.current_index < 0 or self._coord.stop_requested_at is not None:
            return False
        ready = [
            p
            for p in self._coord.rejoin_candidates
            if now - self._candidate_since.get(p, now) >= self._settle_s
        ]
        if not ready:
            return False
        reb = self._coord.begin_rebase(ready)
        self._rebase_wall = now
        self._last_progress_wall = now
        self._send_all(
            tick_to_msg(
                reb,
                self._node_names.values(),
                self._dropped_nodes(),
                self._instances,
                self._out(),
            ),
            now,
        )
        self.get_logger().info(f"rebase before tick {reb.index}: re-admitting {ready}")
        return True

    def _rebase_done(self) -> None:
        k = self._coord.current_index + 1
        self._exempt_through = k
        for name in list(self._candidate_since):
            if name not in self._coord.dropped:
                del self._candidate_since[name]
                self._publish_diag(
                    DiagnosticStatus.OK,
                    name,
                    f"participant {name} rejoined the lockstep at tick {k} (from its initial "
                    "state)",
                    {"participant": name, "tick": str(k), "cause": "rejoined"},
                )
                self.get_logger().warning(f"{name} rejoined at tick {k}")
        self._rebase_wall = 0.0

    def _give_up_rebase(self, now: float) -> None:
        """A rebase not acknowledged within the timeout: drop who did not answer."""
        reb = self._coord.rebase_pending
        assert reb is not None
        late = self._coord.rebase_missing()
        self.get_logger().error(f"rebase before tick {reb.index} not acknowledged by {late}")
        for name in late:
            self._coord.abandon_rebase(name)
            self._candidate_since.pop(name, None)
        self._last_progress_wall = now
        if self._coord.rebase_pending is None:
            self._rebase_done()
        self._announce_dropped()
        self._maybe_advance()

    def _out(self) -> list[str]:
        """Names of every dropped participant (optional ones included) that is not being
        re-admitted by the rebase in progress."""
        reb = self._coord.rebase_pending
        rejoining = set(reb.rebase or ()) if reb is not None else set()
        return sorted(set(self._coord.dropped) - rejoining)

    def _dropped_nodes(self) -> list[str]:
        """Node names of the dropped participants whose loss is a bench fault."""
        return [self._node_names.get(n, n) for n in self._coord.dropped if n not in self._optional]

    def _on_timer(self) -> None:
        now = time.monotonic()
        gap = now - self._last_timer_wall
        self._last_timer_wall = now
        if gap > OWN_STALL_S:
            # this process did not run (SIGSTOP, a swapped-out or starved machine): the
            # acknowledgements of that time may sit unread in its queue, so the time it was
            # stopped is not the participants' silence: the deadline moves by the gap
            self._last_progress_wall = min(self._last_progress_wall + gap, now)
            # (the time of the last send stays: the participants did hear nothing, so a
            # heartbeat goes out at once if one is due)
            self.get_logger().warning(
                f"sim_clock itself did not run for {gap:.2f} s: the participants' watchdog "
                "does not count that time"
            )
        self._maybe_advance()
        now = time.monotonic()
        self._drop_stalled(now)
        self._ensure_period_pubs()
        quiet = [n for n, t in self._period_sent.items() if now - t >= self._heartbeat_s]
        if now - self._last_sent_wall >= self._heartbeat_s:
            quiet.append(1)
        if quiet and not self._coord.finished:
            # on every tick topic the clock has not used for heartbeat_period_s (a topic of a
            # step period n hears it only every n-th tick)
            missing = self._coord.missing() or self._coord.rebase_missing()
            state = "paused" if self._paused else f"waiting for {missing}"
            msg = notice_msg(
                HEARTBEAT_KIND,
                self._coord.current_index,
                self._dropped_nodes(),
                state,
                self._out(),
            )
            for n in quiet:
                self._send_on(n, msg, now)
        if now - self._last_progress_wall > self._stall_warn_s and now - self._warned_at > 5.0:
            self._warned_at = now
            missing = self._coord.missing()
            if missing:
                self.get_logger().warn(
                    f"tick {self._coord.current_index} waiting for {missing} (start them with "
                    f"`ros2 run soft_gripper_ros <executable>` on ROS_DOMAIN_ID of this clock)"
                )

    def _arm_pace(self, wait_s: float) -> None:
        """Wake once when the next tick is due (one-shot: :meth:`_on_pace` cancels it)."""
        timer = self._pace_timer
        if timer is None:
            return
        timer.timer_period_ns = max(1, int(wait_s * 1e9))
        timer.reset()

    def _on_pace(self) -> None:
        if self._pace_timer is not None:
            self._pace_timer.cancel()
        self._maybe_advance()

    def _maybe_advance(self) -> None:
        if self._coord.finished:
            self._on_finished()
            return
        if self._paused:
            if (
                self._coord.current_index < 0
                and not self._ready_paused_logged
                and self._coord.ready_for_next()
            ):
                self._ready_paused_logged = True
                self.get_logger().info(
                    "every participant is ready; paused (call /sim/pause false to start)"
                )
            return
        if not self._coord.ready_for_next():
            return
        now = time.monotonic()
        if self._coord.rejoin_candidates and self._maybe_rejoin(now):
            return
        if self._coord.current_index < 0:
            if self._all_ready_wall is None:
                self._all_ready_wall = now
                self.get_logger().info("all participants ready")
            if now - self._all_ready_wall < self._grace_s:
                return
        next_ns = (self._coord.current_index + 1) * self._period_ns
        if self._max_ns and next_ns > self._max_ns and not self._max_reported:
            self._max_reported = True
            self._coord.request_stop()
            self.get_logger().info(
                f"max_sim_time_s reached at tick {self._coord.current_index}: final tick next"
            )
        if self._rtf > 0:
            if self._wall_start is None:
                self._wall_start = now
                self._sim_start_ns = next_ns
            due = self._wall_start + (next_ns - self._sim_start_ns) * 1e-9 / self._rtf
            if now < due:
                self._arm_pace(due - now)
                return
        tick = self._coord.next_tick()
        if tick.index == 0:
            self._tick0_wall = now
        self._last_progress_wall = now
        self._clock_pub.publish(ClockMsg(clock=stamp_msg(tick.stamp_ns)))
        if self._ros_clock is not None:
            self._ros_clock.set_ros_time_override(
                Time(nanoseconds=tick.stamp_ns, clock_type=ClockType.ROS_TIME)
            )
        msg = tick_to_msg(
            tick,
            self._node_names.values(),
            self._dropped_nodes(),
            self._instances if tick.index == 0 else None,
            self._out(),
        )
        self._send_on(1, msg, now)
        if tick.index == 0:
            self._ensure_period_pubs()
        for n in self._period_pubs:
            if tick.final or tick.index % n == 0:
                self._send_on(n, msg, now)

    def _ensure_period_pubs(self) -> None:
        """A publisher of ``/sim/tick/every_<n>`` for each step period n > 1 the participants
        named in their ready acks (TRANSIENT_LOCAL: a subscription matched after a message was
        sent still gets it)."""
        for n in self._coord.step_periods():
            if n > 1 and n not in self._period_pubs:
                self._period_pubs[n] = self.create_publisher(
                    DiagnosticStatus, tick_topic(n), SYNC_QOS, event_callbacks=no_pub_events()
                )
                self._period_sent[n] = time.monotonic()

    def _send_on(self, period: int, msg: DiagnosticStatus, now: float) -> None:
        """Publish a message of the clock on the tick topic of step period ``period``."""
        if period == 1:
            self._tick_pub.publish(msg)
            self._last_sent_wall = now
        else:
            self._period_pubs[period].publish(msg)
            self._period_sent[period] = now

    def _send_all(self, msg: DiagnosticStatus, now: float) -> None:
        """Publish a message of the clock that is not a tick (rebase, dropped) on every tick
        topic."""
        self._ensure_period_pubs()
        for n in (1, *self._period_pubs):
            self._send_on(n, msg, now)

    def _on_finished(self) -> None:
        if self._finish_reported:
            return
        self._finish_reported = True
        last = self._coord.current_index - 1
        sim_s = last * self._period_ns * 1e-9
        wall_s = time.monotonic() - (self._tick0_wall or time.monotonic())
        self.get_logger().info(
            f"run finished: last tick {last} at {sim_s:.3f} s simulated, {wall_s:.3f} s wall "
            f"from tick 0 (x{sim_s / wall_s if wall_s > 0 else 0:.2f})"
            + ("; exiting" if self._exit_when_finished else "")
        )
        if self._summary_file:
            import json

            with open(self._summary_file, "w", encoding="utf-8") as f:
                json.dump(
                    {
                        "last_tick": last,
                        "sim_time_s": sim_s,
                        "wall_s_from_tick0": wall_s,
                        "published": self._coord.expected_counts(),
                    },
                    f,
                    indent=1,
                    sort_keys=True,
                )
        if self._exit_when_finished:
            import rclpy

            rclpy.try_shutdown(context=self.context)


def main(args: list[str] | None = None) -> int:
    """Console script ``sim_clock``."""
    return run_node(SimClockNode, args, fast_exit=True)


if __name__ == "__main__":
    sys.exit(main())
