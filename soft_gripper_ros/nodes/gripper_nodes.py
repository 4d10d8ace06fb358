"""Console scripts of every gripper participant without a module of its own
(``ros2 run soft_gripper_ros <node name>``).

``setup.py`` names them ``soft_gripper_ros.nodes.gripper_nodes:<node name>_main``; each is the
generic :class:`~soft_gripper_ros.nodes.host.ParticipantNode` around the participant of that
node name (:data:`soft_gripper_ros.nodes.roles.EXECUTABLES`, built from
:data:`soft_gripper_ros.sim.participants.grippers.GRIPPERS`), so a new gripper needs no code
here: one line per node in ``setup.py`` (``test/test_packaging.py`` checks they match).
"""

from __future__ import annotations

import sys
from collections.abc import Callable

from soft_gripper_ros.nodes.roles import EXECUTABLES, executable_main

SUFFIX = "_main"


def main_of(executable: str) -> Callable[[list[str] | None], int]:
    """The ``main`` of the participant executable ``executable``.

    :raises ValueError: naming the known executables.
    """
    if executable not in EXECUTABLES:
        raise ValueError(f"executable={executable!r} must be one of {sorted(EXECUTABLES)}")

    def main(args: list[str] | None = None) -> int:
        return executable_main(executable, args)

    main.__name__ = main.__qualname__ = executable + SUFFIX
    main.__doc__ = f"Console script ``{executable}``."
    return main


def __getattr__(name: str) -> Callable[[list[str] | None], int]:
    # PEP 562: ``from soft_gripper_ros.nodes.gripper_nodes import cavity_plant_main`` (what the
    # console-script wrapper does) resolves here
    if name.endswith(SUFFIX) and name[: -len(SUFFIX)] in EXECUTABLES:
        return main_of(name[: -len(SUFFIX)])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":
    sys.exit(main_of(sys.argv[1])(sys.argv[2:]))
