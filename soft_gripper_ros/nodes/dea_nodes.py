"""Console scripts of the DEA bench's executables (``ros2 run soft_gripper_ros <name>``).

Each is the generic :class:`~soft_gripper_ros.nodes.host.ParticipantNode` around the participant
of one role of the ``dea`` gripper (:data:`soft_gripper_ros.sim.participants.grippers.DEA_ROLES`),
built from the node's ``bench_config`` (default ``dea_bench.yaml``) by
:func:`soft_gripper_ros.nodes.roles.executable_main`.
"""

from __future__ import annotations

import sys

from soft_gripper_ros.nodes.roles import executable_main


def hv_amplifier_main(args: list[str] | None = None) -> int:
    """Console script ``hv_amplifier``."""
    return executable_main("hv_amplifier", args)


def dea_plant_main(args: list[str] | None = None) -> int:
    """Console script ``dea_plant``."""
    return executable_main("dea_plant", args)


def bench_camera_main(args: list[str] | None = None) -> int:
    """Console script ``bench_camera``."""
    return executable_main("bench_camera", args)


def dea_controller_main(args: list[str] | None = None) -> int:
    """Console script ``dea_controller``."""
    return executable_main("dea_controller", args)


if __name__ == "__main__":
    sys.exit(dea_controller_main())
