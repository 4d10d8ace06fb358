"""The grasp-controller participant: latest measurements in, valve commands and status out.

Pure (no rclpy): the ``grasp_controller`` node and the in-process bench both drive this class,
so a run gives the same commands in either. It wraps the pure state machine
:class:`soft_gripper_ros.control.sequencer.GraspSequencer` and adds what a bench operator wants:
an ``autostart`` list of sequences run one after the other from tick 0 (deterministic; the demo
uses it), status publication on change (plus a periodic heartbeat), and result rows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from soft_gripper_ros.control.outcomes import Outcome, Phase, ResultRow, Status
from soft_gripper_ros.control.sequencer import GraspSequencer
from soft_gripper_ros.control.types import (
    CHANNELS,
    LASERS,
    SEGMENT_NAMES,
    Measurements,
    ValveCommands,
)
from soft_gripper_ros.models.constants import P_ATM_PA


@dataclass
class ControllerOutput:
    """What one controller tick produced.

    :param commands: valve commands that changed this tick.
    :param status: the status, when it changed (or the heartbeat is due), else None.
    :param new_results: result rows recorded this tick.
    :param autostart_done: True on the tick the last autostart sequence ended.
    """

    commands: ValveCommands
    status: Status | None
    new_results: list[ResultRow] = field(default_factory=list)
    autostart_done: bool = False
    replies: list[Status] = field(default_factory=list)
    """Statuses of commands that did not change the running sequence (rejected ones), published
    before ``status`` so a user sees why a command was refused."""


class ControllerParticipant:
    """Grasp controller bench participant.

    :param sequences: the loaded sequences by name.
    :param cancel_action: ``hold`` or ``vent`` (what ``cancel`` does).
    :param autostart: sequence names to run one after the other from tick 0.
    :param status_period_s: heartbeat period of the status in simulated time [s].
    """

    def __init__(
        self,
        sequences: Mapping[str, object],
        cancel_action: str = "hold",
        autostart: Sequence[str] = (),
        status_period_s: float = 0.5,
    ) -> None:
        unknown = [name for name in autostart if name not in sequences]
        if unknown:
            raise ValueError(
                f"autostart={list(autostart)} names unknown sequences {unknown}; known: "
                f"{sorted(sequences)}"
            )
        if not status_period_s > 0:
            raise ValueError(f"status_period_s={status_period_s} must be > 0")
        self.sequencer = GraspSequencer(sequences, cancel_action=cancel_action)
        self._autostart = list(autostart)
        self._status_period_s = status_period_s
        self._last_status_key: tuple | None = None
        self._last_status_time = -math.inf
        self._n_results = 0
        self._pending_commands: list[str] = []
        self.autostart_done = not self._autostart
        self._autostart_started = False
        # latest measurements (absolute Pa for pressures)
        self.channel_pressure_pa = {ch: P_ATM_PA for ch in CHANNELS}
        self.laser_distance_m = {name: math.nan for name in LASERS}
        self.laser_time_s: dict[str, float] = {}
        self.joint_time_s: float | None = None
        self.tension_n = 0.0
        n = len(SEGMENT_NAMES)
        self.segment_angle_rad = [0.0] * n
        self.segment_velocity_rad_s = [0.0] * n
        self.segment_moment_nm = [0.0] * n

    # -- inputs ---------------------------------------------------------------------------------
    def on_command(self, text: str) -> None:
        """Queue a command (a sequence name or ``cancel``) for the next tick."""
        self._pending_commands.append(text.strip())

    def on_pressure(self, channel: str, pressure_pa: float) -> None:
        """A transducer reading [Pa abs]."""
        self.channel_pressure_pa[channel] = pressure_pa

    def on_laser(self, name: str, distance_m: float, stamp_s: float | None = None) -> None:
        """A laser reading [m] (inf/nan out of range), taken at ``stamp_s`` [s] if given."""
        self.laser_distance_m[name] = distance_m
        if stamp_s is not None:
            self.laser_time_s[name] = stamp_s

    def on_tension(self, force_n: float) -> None:
        """A tension-sensor reading [N]."""
        self.tension_n = force_n

    def on_joint_state(
        self,
        angle_rad: Sequence[float],
        velocity_rad_s: Sequence[float],
        moment_nm: Sequence[float],
        stamp_s: float | None = None,
    ) -> None:
        """The segments' joint state (order :data:`SEGMENT_NAMES`), taken at ``stamp_s``."""
        self.joint_time_s = stamp_s
        self.segment_angle_rad = list(angle_rad)
        self.segment_velocity_rad_s = list(velocity_rad_s)
        self.segment_moment_nm = list(moment_nm)

    # -- tick -----------------------------------------------------------------------------------
    def measurements(self, time_s: float) -> Measurements:
        """The current measurements as the state machine sees them."""
        return Measurements(
            time_s=time_s,
            channel_pressure_pa=dict(self.channel_pressure_pa),
            laser_distance_m=dict(self.laser_distance_m),
            tension_n=self.tension_n,
            segment_angle_rad=tuple(self.segment_angle_rad),
            segment_velocity_rad_s=tuple(self.segment_velocity_rad_s),
            segment_moment_nm=tuple(self.segment_moment_nm),
            laser_time_s=dict(self.laser_time_s),
            joint_time_s=self.joint_time_s,
        )

    def tick(self, time_s: float) -> ControllerOutput:
        """Run one controller tick at simulated time ``time_s``."""
        forced_status: Status | None = None
        replies: list[Status] = []
        if not self._autostart_started and self._autostart:
            self._autostart_started = True
            forced_status = self.sequencer.command(self._autostart.pop(0), time_s)
        for text in self._pending_commands:
            forced_status = self.sequencer.command(text, time_s)
            if forced_status.outcome == Outcome.REJECTED:
                replies.append(forced_status)
        self._pending_commands.clear()
        commands, status = self.sequencer.step(self.measurements(time_s))
        done_now = False
        if status.phase.terminal and self._autostart_started and not self.autostart_done:
            if self._autostart and status.phase == Phase.SUCCEEDED:
                self.sequencer.command(self._autostart.pop(0), time_s)
            else:
                self.autostart_done = True
                done_now = True
        publish: Status | None = None
        if (
            forced_status is not None
            or status.event_key != self._last_status_key
            or time_s - self._last_status_time >= self._status_period_s - 1e-12
        ):
            publish = status
            self._last_status_key = status.event_key
            self._last_status_time = time_s
        new = self.sequencer.results_since(self._n_results)
        self._n_results += len(new)
        return ControllerOutput(commands, publish, new, done_now, replies)
