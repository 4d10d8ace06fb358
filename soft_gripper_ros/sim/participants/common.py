"""Helpers shared by the participants: diagnostics from device statuses, periods in ticks."""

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
