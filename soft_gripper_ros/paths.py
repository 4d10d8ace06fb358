"""Where the package's data lives: config/ and bags/.

Installed (colcon or pip), the files are under ``share/soft_gripper_ros`` and found with
``ament_index_python.get_package_share_directory``. Run from a source checkout (an editable
install, or ``PYTHONPATH`` on the tree), the checkout's own ``config/`` is used so an edit or a
fresh calibration takes effect without reinstalling. ``SOFT_GRIPPER_CONFIG_DIR`` overrides both.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path

PACKAGE = "soft_gripper_ros"


@lru_cache(maxsize=1)
def _source_root() -> Path | None:
    root = Path(__file__).resolve().parents[1]
    if (root / "package.xml").is_file() and (root / "config").is_dir():
        return root
    return None


@lru_cache(maxsize=1)
def share_dir() -> Path:
    """The package's data root (source checkout or installed share directory)."""
    root = _source_root()
    if root is not None:
        return root
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory(PACKAGE))


def config_dir() -> Path:
    """Directory of the YAML configuration files."""
    override = os.environ.get("SOFT_GRIPPER_CONFIG_DIR")
    return Path(override) if override else share_dir() / "config"


def config_path(name: str) -> Path:
    """Path of ``config/<name>``; a path with a directory part is returned as is."""
    p = Path(name)
    if p.is_absolute() or p.parent != Path("."):
        return p
    return config_dir() / name


def bags_dir() -> Path:
    """Directory of the reference bags."""
    return share_dir() / "bags"
