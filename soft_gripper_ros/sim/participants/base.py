"""The participant contract: a pure class that declares its ports and steps from its inputs.

Pure (no rclpy). One declaration drives both the in-process graph
(:class:`soft_gripper_ros.sim.lockstep.graph.Graph`) and the generic ROS node
(:class:`soft_gripper_ros.nodes.host.ParticipantNode`): ports in, ports out, lockstep. A new
gripper is a plant participant, its config and its sequences; no routing code.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from soft_gripper_ros.sim.participants.ports import (
    PortSpec,
    Published,
    ServiceSpec,
    TickInputs,
    Timing,
)


@dataclass(frozen=True)
class TickInfo:
    """The tick a participant steps through: from ``stamp_ns - dt_ns`` to ``stamp_ns``.

    :param index: tick number k >= 0 (tick 0 only publishes the initial state: dt = 0).
    :param stamp_ns: simulated time t_k [ns].
    :param dt_ns: t_k - t_{k-1} [ns] (0 at tick 0).
    """

    index: int
    stamp_ns: int
    dt_ns: int

    @property
    def time_s(self) -> float:
        """t_k [s]."""
        return self.stamp_ns * 1e-9

    @property
    def dt_s(self) -> float:
        """Step length [s]."""
        return self.dt_ns * 1e-9


@dataclass(frozen=True)
class ServiceReply:
    """The answer to a service call, and what it queues for the next tick.

    :param success: accepted (True) or rejected (False).
    :param message: why, for the caller.
    :param inject: ``(topic, value)`` delivered at the next tick as an external input of the
        participant (exactly like a user's message on that topic).
    """

    success: bool
    message: str
    inject: tuple[tuple[str, Any], ...] = ()


def step_period(participant: Participant, name: str | None = None) -> int:
    """A participant's :attr:`~Participant.step_every_ticks`, checked against its outputs.

    :raises ValueError: naming the participant, when the period is not an integer >= 1, when
        it has a same-tick output (published every tick by definition) or a periodic output
        whose period is not a multiple of its step period.
    """
    who = name or participant.default_name
    n = participant.step_every_ticks
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"{who}: step_every_ticks={n!r} must be an integer >= 1")
    if n > 1:
        for spec in participant.outputs():
            if spec.timing is Timing.SAME_TICK:
                raise ValueError(
                    f"{who}: step_every_ticks={n} but {spec.topic} is a same-tick output "
                    "(published every tick)"
                )
            if spec.every_ticks > 0 and spec.every_ticks % n:
                raise ValueError(
                    f"{who}: {spec.topic} every_ticks={spec.every_ticks} is not a multiple of "
                    f"step_every_ticks={n}"
                )
    return n


class Participant(ABC):
    """A bench participant (valve bank, plant, sensors, controller, ...).

    Subclasses set :attr:`default_name` and implement :meth:`inputs`, :meth:`outputs` and
    :meth:`step`. :meth:`step` must be deterministic in its inputs (seeded noise only) and must
    publish every ``SAME_TICK`` output exactly once per tick and every periodic output when
    :meth:`PortSpec.due`.
    """

    default_name: str = "participant"

    @abstractmethod
    def inputs(self) -> Sequence[PortSpec]:
        """The ports this participant reads."""

    @abstractmethod
    def outputs(self) -> Sequence[PortSpec]:
        """The ports this participant writes."""

    def services(self) -> Sequence[ServiceSpec]:
        """Services it offers (default none)."""
        return ()

    @abstractmethod
    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        """Apply the delivered inputs, advance from t_{k-1} to t_k, return the outputs."""

    def call_service(self, name: str, request: Any) -> ServiceReply:
        """Answer a service call (``request``: the SetBool bool, or None for Trigger)."""
        return ServiceReply(False, f"service {name!r} is not offered by {self.default_name}")

    def on_participants_lost(self, nodes: Sequence[str]) -> list[Published]:
        """The clock dropped these participants (they stopped acknowledging): go to the safe
        state a real device would (vent, 0 V, abort) and return what to publish now."""
        return []

    @property
    def step_every_ticks(self) -> int:
        """Step only at the ticks k with k % n == 0 (and the final tick); 1 = every tick. A
        participant with a lower rate (a view publishing at 25 Hz) receives at its step every
        value published since the last one, in order per topic, and its periodic outputs must
        fall on its steps. Across processes it then takes no part in the other ticks' barrier
        (no acknowledgement), which is what makes a lower rate cheaper there."""
        return 1

    @property
    def wants_stop(self) -> bool:
        """True once the participant asks the clock to end the run (e.g. autostart done)."""
        return False

    def input_spec(self, topic: str) -> PortSpec | None:
        """The input port on ``topic`` (None if not an input)."""
        for spec in self.inputs():
            if spec.topic == topic:
                return spec
        return None
