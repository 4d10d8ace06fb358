"""Replays recorded values into a bench: the in-process counterpart of the ``player`` node.

At tick k it publishes every value whose recorded log time is <= t_k and was not published yet
(the recorder logs a message with the simulated time of the tick it was published in), so the
bench sees it exactly when it saw the original. Stands in for the participant that published
those topics (e.g. the grasp controller's valve and rig commands).
"""

from __future__ import annotations

from collections.abc import Iterable

from soft_gripper_ros.sim.participants.base import Participant, TickInfo
from soft_gripper_ros.sim.participants.ports import PortSpec, Published, TickInputs


class Replay(Participant):
    """Publishes recorded ``(log_time_ns, topic, value)`` at their ticks.

    :param records: the values, any order (sorted by log time, stable per topic).
    :param ports: the output port of every replayed topic.
    """

    default_name = "player"

    def __init__(self, records: Iterable[tuple[int, str, object]], ports: Iterable[PortSpec]):
        self._records = sorted(records, key=lambda r: r[0])
        self._ports = [p for p in ports]
        self._next = 0

    def inputs(self) -> list[PortSpec]:
        return []

    def outputs(self) -> list[PortSpec]:
        return list(self._ports)

    @property
    def done(self) -> bool:
        """Every record was published."""
        return self._next >= len(self._records)

    def step(self, tick: TickInfo, inputs: TickInputs) -> list[Published]:
        out = []
        while self._next < len(self._records) and self._records[self._next][0] <= tick.stamp_ns:
            _, topic, value = self._records[self._next]
            out.append(Published(topic, value))
            self._next += 1
        return out
