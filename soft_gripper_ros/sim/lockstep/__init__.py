"""Lockstep simulated time: the barrier across processes and the in-process graph.

* :mod:`.barrier` — the coordinator's barrier and a participant's inbox (message counts).
* :mod:`.graph` — every participant of a bench in one process, with the same timing.
"""

from soft_gripper_ros.sim.lockstep.barrier import (
    READY_TICK,
    LockstepError,
    LockstepInbox,
    PublishCounter,
    Tick,
    TickCoordinator,
)

__all__ = [
    "READY_TICK",
    "LockstepError",
    "LockstepInbox",
    "PublishCounter",
    "Tick",
    "TickCoordinator",
]
