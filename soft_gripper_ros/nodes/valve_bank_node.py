"""``valve_bank``: the generic participant node around this role (see :mod:`soft_gripper_ros.nodes.roles`)."""

from __future__ import annotations

import sys

from soft_gripper_ros.nodes.roles import valve_bank_main as main

__all__ = ["main"]

if __name__ == "__main__":
    sys.exit(main())
