"""The grasp controller as a pure, deterministic state machine (no ROS, no wall clock).

Modelled on ``check_for_success`` of ros2_controllers' gripper action controller: one
transition function :meth:`GraspSequencer.step` of (state, measurements) called every lockstep
tick, enum phases and outcomes, stall detection with a velocity threshold and a time window,
preemption by a new goal and cancel = hold (or vent, configurable).

Commands are text (in ROS: the ``grasp_controller`` node's ``/grasp/command`` topic,
std_msgs/String, or its ``/gripper/set_closed`` (SetBool: close / open) and ``/grasp/cancel``
(Trigger) services, which send the same text): a sequence name starts it,
preempting a running one (that one ends PREEMPTED); ``cancel`` ends the running one CANCELED;
anything else is REJECTED with the known names, and the running sequence is not disturbed.
When a sequence fails (TIMEOUT, ERROR) or is canceled, the ``cancel_action`` is applied:
``hold`` keeps every current setpoint and valve state, ``vent`` sets every setpoint to 0 and
vents every line.

Valve commands are edge-triggered: :meth:`GraspSequencer.step` returns only the channels whose
wanted setpoint or directional state changed since the last returned command (call
:meth:`GraspSequencer.resend_all` when the valve side restarted). Status events are cheap to
detect: :attr:`GraspSequencer.revision` increments whenever :attr:`Status.event_key` changes.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping

from soft_gripper_ros.control.outcomes import Outcome, Phase, ResultRow, Status
from soft_gripper_ros.control.runners import (
    Context,
    MeasurementError,
    Runner,
    StepResult,
    make_runner,
)
from soft_gripper_ros.control.sequences import RESERVED_NAMES, Sequence
from soft_gripper_ros.control.types import CHANNELS, Measurements, ValveCommands

CANCEL_COMMAND = "cancel"
"""The command word that cancels the running sequence."""

CANCEL_ACTIONS = ("hold", "vent")
"""What cancel (and a failure) does to the valves."""

HISTORY_LENGTH = 64
"""Terminal statuses kept in :attr:`GraspSequencer.finished`."""


class SequencerError(ValueError):
    """Invalid sequencer configuration."""


__all__ = [
    "CANCEL_ACTIONS",
    "CANCEL_COMMAND",
    "GraspSequencer",
    "Outcome",
    "Phase",
    "ResultRow",
    "SequencerError",
    "Status",
]


class GraspSequencer:
    """Runs one sequence at a time, one :meth:`step` per controller tick.

    :param sequences: the validated sequences by name (:func:`sequences.load_sequences`).
    :param cancel_action: ``hold`` (keep setpoints) or ``vent`` (all channels vented) on cancel
        and on failure.
    :raises SequencerError: for an unknown ``cancel_action`` or a reserved/mismatched name.
    """

    def __init__(self, sequences: Mapping[str, Sequence], cancel_action: str = "hold") -> None:
        if cancel_action not in CANCEL_ACTIONS:
            raise SequencerError(
                f"cancel_action={cancel_action!r} must be one of {list(CANCEL_ACTIONS)}"
            )
        for name, seq in sequences.items():
            if not isinstance(seq, Sequence) or seq.name != name or name in RESERVED_NAMES:
                raise SequencerError(
                    f"sequences[{name!r}] must be a Sequence named {name!r}, not one of "
                    f"{sorted(RESERVED_NAMES)}"
                )
            if not seq.steps:
                raise SequencerError(f"sequences[{name!r}].steps=() must hold at least one step")
        self._sequences = dict(sequences)
        self._cancel_action = cancel_action
        self._setpoint_pa: dict[str, float | None] = {ch: None for ch in CHANNELS}
        self._charge: dict[str, bool | None] = {ch: None for ch in CHANNELS}
        self._sent_setpoint_pa: dict[str, float | None] = {ch: None for ch in CHANNELS}
        self._sent_charge: dict[str, bool | None] = {ch: None for ch in CHANNELS}
        self._rig: dict[str, bool | None] = {"object_mounted": None}
        self._sent_rig: bool | None = None
        self._aux: dict[str, object] = {}
        self._sent_aux: dict[str, object] = {}
        self._results: list[ResultRow] = []
        self._finished: deque[Status] = deque(maxlen=HISTORY_LENGTH)
        self._status = Status()
        self._revision = 0
        self._seq: Sequence | None = None
        self._ctx: Context | None = None
        self._index = 0
        self._runner: Runner | None = None
        self._started_at_s = 0.0

    # ------------------------------------------------------------------ properties
    @property
    def sequence_names(self) -> tuple[str, ...]:
        """Known sequence names, in configuration order."""
        return tuple(self._sequences)

    @property
    def cancel_action(self) -> str:
        """``hold`` or ``vent``."""
        return self._cancel_action

    @property
    def status(self) -> Status:
        """The latest status."""
        return self._status

    @property
    def revision(self) -> int:
        """Increments whenever the status :attr:`Status.event_key` changes (publish on change)."""
        return self._revision

    @property
    def running(self) -> bool:
        """True while a sequence runs."""
        return self._status.phase is Phase.RUNNING

    @property
    def results(self) -> list[ResultRow]:
        """Every result row recorded so far, oldest first (a copy)."""
        return list(self._results)

    def results_since(self, index: int) -> list[ResultRow]:
        """Result rows from position ``index`` on (for publishing new rows only)."""
        return self._results[max(0, index) :]

    @property
    def finished(self) -> list[Status]:
        """Terminal statuses of the last sequences (including PREEMPTED ones), oldest first."""
        return list(self._finished)

    def setpoints_pa(self) -> dict[str, float | None]:
        """Wanted setpoint per channel [Pa gauge] (None = never commanded)."""
        return dict(self._setpoint_pa)

    def charges(self) -> dict[str, bool | None]:
        """Wanted directional state per channel (None = never commanded)."""
        return dict(self._charge)

    def resend_all(self) -> None:
        """Forget what was sent: the next :meth:`step` returns every known command again."""
        self._sent_setpoint_pa = {ch: None for ch in CHANNELS}
        self._sent_charge = {ch: None for ch in CHANNELS}
        self._sent_rig = None
        self._sent_aux = {}

    # ------------------------------------------------------------------ commands
    def command(self, text: str, now_s: float) -> Status:
        """Handle a text command.

        :param text: a sequence name, or ``cancel``; surrounding white space is ignored.
        :param now_s: simulated time of the command [s].
        :returns: the new status, or for a rejected command a status with phase IDLE and
            outcome REJECTED (the sequencer's own :attr:`status` is then unchanged).
        """
        word = text.strip() if isinstance(text, str) else ""
        if word == CANCEL_COMMAND:
            if not self.running:
                return self._rejected(word, "nothing to cancel: no sequence is running")
            action = self._apply_cancel_action()
            self._finish(Phase.CANCELED, Outcome.CANCELED, f"canceled ({action})", now_s)
            return self._status
        if word not in self._sequences:
            known = ", ".join(self._sequences) or "none"
            return self._rejected(
                word, f"unknown command {word!r}: known sequences are [{known}], or 'cancel'"
            )
        note = ""
        if self.running:
            old = self._status
            self._finish(
                Phase.PREEMPTED,
                Outcome.PREEMPTED,
                f"preempted by '{word}' at step {old.step_index + 1}/{old.step_count}",
                now_s,
            )
            note = f" (preempted '{old.sequence}')"
        seq = self._sequences[word]
        self._seq = seq
        self._ctx = Context(
            word, now_s, self._setpoint_pa, self._charge, rig=self._rig, aux=self._aux
        )
        self._index = 0
        self._runner = None
        self._started_at_s = now_s
        self._set_status(
            Status(
                sequence=word,
                phase=Phase.RUNNING,
                outcome=Outcome.NONE,
                step_index=0,
                step_count=len(seq.steps),
                step_name=seq.steps[0].name,
                progress=0.0,
                message="started" + note,
                elapsed_s=0.0,
            )
        )
        return self._status

    def abort(self, cause: str, now_s: float) -> Status:
        """A bench fault the controller detected (``control/supervision.py``): every channel
        vented and every drive set to 0 whatever ``cancel_action`` says (the safe state; the
        commands go out with the next :meth:`step`), and a running sequence ends FAILED with
        outcome ERROR and the message ``bench fault: <cause>``.

        :returns: the sequencer's new status if a sequence was running, else a FAILED/ERROR
            status for the caller to publish (the last sequence's own status is kept).
        """
        for ch in CHANNELS:
            self._setpoint_pa[ch] = 0.0
            self._charge[ch] = False
        for key in self._aux:
            if key.startswith("voltage_v/"):
                self._aux[key] = 0.0
        message = f"bench fault: {cause}; every channel vented"
        if not self.running:
            return Status(
                sequence=self._status.sequence,
                phase=Phase.FAILED,
                outcome=Outcome.ERROR,
                message=message,
            )
        self._finish(Phase.FAILED, Outcome.ERROR, message, now_s)
        return self._status

    def step(self, m: Measurements) -> tuple[ValveCommands, Status]:
        """Advance the state machine by one tick.

        :param m: the measurements of this tick (``m.time_s`` = simulated time).
        :returns: the valve commands that changed, and the status after this tick.
        """
        if self.running and self._seq is not None and self._ctx is not None:
            self._advance(self._seq, self._ctx, m)
        return self._diff_commands(), self._status

    # ------------------------------------------------------------------ internals
    def _advance(self, seq: Sequence, ctx: Context, m: Measurements) -> None:
        n_rows_before = len(ctx.results)
        try:
            for _ in range(len(seq.steps) + 1):
                if self._runner is None:
                    self._runner = make_runner(seq.steps[self._index])
                    self._runner.start(ctx, m)
                result: StepResult = self._runner.tick(ctx, m)
                if not result.done:
                    break
                if result.outcome is not None:
                    self._collect(ctx, n_rows_before)
                    self._apply_cancel_action()
                    self._finish(Phase.FAILED, result.outcome, result.message, m.time_s)
                    return
                self._index += 1
                self._runner = None
                if self._index >= len(seq.steps):
                    self._collect(ctx, n_rows_before)
                    self._complete(ctx, m.time_s)
                    return
        except MeasurementError as exc:
            self._collect(ctx, n_rows_before)
            self._apply_cancel_action()
            self._finish(Phase.FAILED, Outcome.ERROR, f"measurement error: {exc}", m.time_s)
            return
        self._collect(ctx, n_rows_before)
        runner = self._runner
        step = seq.steps[self._index]
        fraction = runner.fraction(m.time_s) if runner is not None else 0.0
        detail = runner.detail if runner is not None and runner.detail else step.name
        self._set_status(
            Status(
                sequence=seq.name,
                phase=Phase.RUNNING,
                outcome=Outcome.NONE,
                step_index=self._index,
                step_count=len(seq.steps),
                step_name=step.name,
                progress=min(1.0, (self._index + fraction) / len(seq.steps)),
                message=f"step {self._index + 1}/{len(seq.steps)} {step.name}: {detail}",
                elapsed_s=max(0.0, m.time_s - self._started_at_s),
            )
        )

    def _collect(self, ctx: Context, n_before: int) -> None:
        self._results.extend(ctx.results[n_before:])
        del ctx.results[:]

    def _complete(self, ctx: Context, now_s: float) -> None:
        outcome = Outcome.GRASPED if ctx.grasped else Outcome.SUCCESS
        n_rows = sum(1 for r in self._results if r.sequence == ctx.sequence)
        text = f"completed, {outcome.value}"
        if n_rows:
            text += f", {n_rows} result rows"
        if ctx.warnings:
            text += f"; {len(ctx.warnings)} warning(s), first: {ctx.warnings[0]}"
        self._finish(Phase.SUCCEEDED, outcome, text, now_s, progress=1.0)

    def _apply_cancel_action(self) -> str:
        if self._cancel_action == "vent":
            for ch in CHANNELS:
                self._setpoint_pa[ch] = 0.0
                self._charge[ch] = False
            for key in self._aux:  # other benches' drives (e.g. the DEA voltages) to zero
                if key.startswith("voltage_v/"):
                    self._aux[key] = 0.0
            return "vent: every channel vented"
        return "hold: setpoints kept"

    def _finish(
        self,
        phase: Phase,
        outcome: Outcome,
        message: str,
        now_s: float,
        progress: float | None = None,
    ) -> None:
        old = self._status
        index, name = old.step_index, old.step_name
        if self._seq is not None:  # the step the sequence ended in (may have started this tick)
            index = min(self._index, len(self._seq.steps) - 1)
            name = self._seq.steps[index].name
        status = Status(
            sequence=old.sequence,
            phase=phase,
            outcome=outcome,
            step_index=index,
            step_count=old.step_count,
            step_name=name,
            progress=old.progress if progress is None else progress,
            message=message,
            elapsed_s=max(0.0, now_s - self._started_at_s),
        )
        self._set_status(status)
        self._finished.append(status)
        self._runner = None
        self._seq = None
        self._ctx = None

    def show_idle(self, word: str, message: str) -> None:
        """An idle status naming ``word`` (e.g. a ``reset`` that cleared a bench fault), so the
        heartbeat stops repeating the last sequence's outcome; no-op while a sequence runs."""
        if not self.running:
            self._set_status(Status(sequence=word, phase=Phase.IDLE, message=message))

    def _rejected(self, word: str, message: str) -> Status:
        return Status(sequence=word, phase=Phase.IDLE, outcome=Outcome.REJECTED, message=message)

    def _set_status(self, status: Status) -> None:
        if status.event_key != self._status.event_key:
            self._revision += 1
        self._status = status

    def _diff_commands(self) -> ValveCommands:
        setpoints: dict[str, float] = {}
        charges: dict[str, bool] = {}
        for ch in CHANNELS:
            sp = self._setpoint_pa[ch]
            if sp is not None and sp != self._sent_setpoint_pa[ch]:
                setpoints[ch] = sp
                self._sent_setpoint_pa[ch] = sp
            charge = self._charge[ch]
            if charge is not None and charge != self._sent_charge[ch]:
                charges[ch] = charge
                self._sent_charge[ch] = charge
        mounted = self._rig["object_mounted"]
        rig = None
        if mounted is not None and mounted != self._sent_rig:
            rig = self._sent_rig = mounted
        aux: dict[str, object] = {}
        for key, value in self._aux.items():
            if key not in self._sent_aux or self._sent_aux[key] != value:
                aux[key] = value
                self._sent_aux[key] = value
        return ValveCommands(setpoints, charges, rig, aux)
