"""Phases, outcomes, status and result rows of the grasp sequencer (pure data)."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field


class Phase(enum.Enum):
    """Where the sequencer is. IDLE until the first command; terminal phases stay until the next."""

    IDLE = "idle"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELED = "canceled"
    PREEMPTED = "preempted"

    @property
    def terminal(self) -> bool:
        """True for a phase a sequence ends in."""
        return self not in (Phase.IDLE, Phase.RUNNING)


class Outcome(enum.Enum):
    """Why a sequence ended (or why a command was refused).

    ``SUCCESS``: every step done, nothing left grasped; ``GRASPED``: every step done and the
    last contact/stall detection was not followed by a release (the object is held, the
    GripperCommand ``stalled`` case); ``TIMEOUT``: a wait step with ``on_timeout: fail`` ran
    out of time; ``REJECTED``: the command was refused (unknown name, nothing to cancel);
    ``ERROR``: a measurement was missing or malformed.
    """

    NONE = "none"
    SUCCESS = "success"
    GRASPED = "grasped"
    TIMEOUT = "timeout"
    REJECTED = "rejected"
    CANCELED = "canceled"
    PREEMPTED = "preempted"
    ERROR = "error"


@dataclass(frozen=True)
class Status:
    """Snapshot of the sequencer.

    :param sequence: name of the current (or last) sequence; for a rejected command, the text.
    :param phase: where the sequencer is.
    :param outcome: why the sequence ended, NONE while running.
    :param step_index: index of the current step in the flattened step list (0-based).
    :param step_count: number of steps of the flattened sequence.
    :param step_name: name of the current step.
    :param progress: fraction of the sequence done, in [0, 1].
    :param message: one human-readable line; constant within a step phase (no running numbers),
        so :attr:`event_key` changes only on events.
    :param elapsed_s: simulated time since the sequence started [s].
    """

    sequence: str = ""
    phase: Phase = Phase.IDLE
    outcome: Outcome = Outcome.NONE
    step_index: int = 0
    step_count: int = 0
    step_name: str = ""
    progress: float = 0.0
    message: str = "idle"
    elapsed_s: float = 0.0

    @property
    def event_key(self) -> tuple[str, Phase, Outcome, int, str]:
        """The fields that change only on events (not ``progress``/``elapsed_s``)."""
        return (self.sequence, self.phase, self.outcome, self.step_index, self.message)


@dataclass(frozen=True)
class ResultRow:
    """One measured quantity of a test sequence.

    :param sequence: sequence that measured it.
    :param quantity: e.g. ``response_time``, ``gripping_force``, ``first_contact_pressure``.
    :param condition: test condition in the units of its keys, e.g. ``{"pressure_kpa": 30.0}``.
    :param value: the value in ``unit`` (SI); nan when the measurement failed (``null`` once
        serialised as JSON).
    :param unit: ``"s"``, ``"N"``, ``"Pa"`` ...
    :param time_s: simulated time the row was recorded [s].
    :param note: empty, or why the value is missing/only a bound.
    """

    sequence: str
    quantity: str
    condition: dict[str, float] = field(default_factory=dict)
    value: float = math.nan
    unit: str = ""
    time_s: float = 0.0
    note: str = ""
