"""Helpers shared by the participants: diagnostics from device statuses, periods in ticks, and
rejected commands on ``/diagnostics``, rate-limited (:class:`RejectionReporter`)."""

from __future__ import annotations

from collections.abc import Mapping

from soft_gripper_ros.devices.status import DeviceStatus
from soft_gripper_ros.sim.participants.ports import Diagnostics, StatusEntry

DIAGNOSTICS_TOPIC = "/diagnostics"


def diagnostics(stamp_ns: int, owner: str, statuses: Mapping[str, DeviceStatus]) -> Diagnostics:
    """One ``DiagnosticStatus`` per device, named ``<owner>/<device>``."""
    return Diagnostics(
        stamp_ns,
        tuple(
            StatusEntry(
                int(st.level),
                f"{owner}/{name}",
                st.message,
                name,
                tuple((k, str(v)) for k, v in st.values.items()),
            )
            for name, st in statuses.items()
        ),
    )


def period_ticks(period_s: float, tick_period_s: float, what: str) -> int:
    """A period in simulated seconds as a whole number of ticks (>= 1).

    :raises ValueError: naming ``what`` when the period is not positive.
    """
    if not period_s > 0:
        raise ValueError(f"{what}={period_s} must be > 0 s")
    return max(1, int(round(period_s / tick_period_s)))


MAX_ECHO_CHARS = 64
"""Longest echo of a rejected value in a diagnostic key-value (longer ones are cut)."""


def bounded_echo(value: object, limit: int = MAX_ECHO_CHARS) -> str:
    """``repr``-like text of a rejected value, at most ``limit`` characters plus a suffix that
    says how long the whole was (a 1 MB command is never echoed whole). Floats print with
    ``repr`` (``nan``, ``inf``, ``-5.0``); strings are quoted with control characters escaped."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text)} characters)"


class RejectionReporter:
    """Rejected commands on ``/diagnostics``, rate-limited per field.

    The first rejection of a field is reported at once; further rejections of the same field
    within ``period_ticks`` (the diagnostics period) are counted, and one status at the end of
    the period reports the last of them with ``count`` = the rejections since the previous
    report (so a flood of 1,000 bad setpoints in one second gives two statuses, not 1,000).
    Each status is ``DiagnosticStatus`` WARN named ``<owner>/rejected`` with the key-values
    ``field`` (the topic or service), ``value`` (a bounded echo, :func:`bounded_echo`),
    ``allowed`` (the range or the choices), ``count`` and ``total`` (every rejection of the
    field so far). A change of the participant's state that changes why commands are rejected
    (an amplifier armed or tripped) starts a new burst (:meth:`new_burst`).

    :param owner: participant name (the status's name prefix).
    :param period_ticks: at most one status per field per this many ticks (>= 1).
    """

    def __init__(self, owner: str, period_ticks: int) -> None:
        self.owner = owner
        self.period_ticks = max(1, int(period_ticks))
        self._pending: dict[str, tuple[str, str, str, int]] = {}  # field -> value, allowed, msg, n
        self._last_report: dict[str, int] = {}
        self.total: dict[str, int] = {}
        """Rejections per field since the start."""

    def reject(self, field: str, value: object, allowed: str, message: str) -> None:
        """Count one rejected command of ``field`` (``value`` is echoed bounded)."""
        n = self._pending.get(field, ("", "", "", 0))[3] + 1
        self._pending[field] = (bounded_echo(value), allowed, message, n)
        self.total[field] = self.total.get(field, 0) + 1

    def due(self, tick_index: int) -> list[StatusEntry]:
        """The statuses to publish at this tick (removed from the pending set)."""
        if not self._pending:
            return []
        out = []
        for field in sorted(self._pending):
            last = self._last_report.get(field)
            if last is not None and tick_index - last < self.period_ticks:
                continue
            value, allowed, message, n = self._pending.pop(field)
            self._last_report[field] = tick_index
            out.append(
                StatusEntry(
                    1,
                    f"{self.owner}/rejected",
                    message if len(message) <= 200 else message[:200] + "...",
                    self.owner,
                    (
                        ("field", field),
                        ("value", value),
                        ("allowed", allowed),
                        ("count", str(n)),
                        ("total", str(self.total[field])),
                    ),
                )
            )
        return out

    def new_burst(self) -> None:
        """The participant's state changed (armed, tripped, ...): the next rejection of every
        field starts a new burst and is reported at once (its reason may differ now)."""
        self._last_report.clear()

    @property
    def pending(self) -> bool:
        """Rejections not reported yet (some may wait for their field's period)."""
        return bool(self._pending)
