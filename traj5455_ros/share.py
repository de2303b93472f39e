"""Where the installed share/ data (config/, launch/) of the package is."""

from __future__ import annotations

import site
import sys
from pathlib import Path

PACKAGE = "traj5455_ros"


def share_directory() -> Path:
    """share/traj5455_ros of this installation (ROS, pip, pip --user) or the source tree."""
    candidates = []
    try:   # a ROS installation knows its share directory
        from ament_index_python.packages import get_package_share_directory
        candidates.append(Path(get_package_share_directory(PACKAGE)))
    except ImportError:       # no ament_index_python: a plain pip install
        pass
    except LookupError:       # ament knows no such package (PackageNotFoundError)
        pass
    except OSError:           # ament_index_python from pip, AMENT_PREFIX_PATH unset
        pass
    candidates += [Path(sys.prefix) / "share" / PACKAGE,
                   Path(site.getuserbase()) / "share" / PACKAGE,
                   Path(__file__).resolve().parent.parent]   # source tree (editable install)
    for candidate in candidates:
        if (candidate / "config").is_dir():
            return candidate
    raise FileNotFoundError(
        f"{PACKAGE}: no share/{PACKAGE}/config found; looked in "
        + ", ".join(str(c) for c in candidates))


def config_file(name: str) -> Path:
    """A shipped file of config/, e.g. ``config_file("circle.yaml")``."""
    return share_directory() / "config" / name
