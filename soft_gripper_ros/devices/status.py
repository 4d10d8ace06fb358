"""Device health, shared by every emulated device (mapped to diagnostic_msgs by the nodes)."""

from __future__ import annotations

from dataclasses import dataclass, field

OK = 0
WARN = 1
ERROR = 2


@dataclass(frozen=True)
class DeviceStatus:
    """Health of one emulated device.

    :param level: 0 OK, 1 WARN, 2 ERROR (the values of diagnostic_msgs/DiagnosticStatus).
    :param message: one human-readable line, e.g. the last rejected command with its range.
    :param values: key/value details (strings, units in the keys).
    """

    level: int = OK
    message: str = "ok"
    values: dict[str, str] = field(default_factory=dict)
