"""Which ROS 2 middleware (RMW) the nodes run on, and how its DDS stays on loopback.

The choice, the same in the tests, the launch files and the README: ``RMW_IMPLEMENTATION``
when it is set; otherwise Cyclone DDS where it is installed (common on robots; a user who
installed it means to use it), Fast DDS (Jazzy's default, the one the PyPI wheels carry)
otherwise. Both keep the closed loop's timing on the 2-core machine
(``benchmarks/bench_node_timing.py``).

"Installed" means what rmw_implementation will manage to load: it dlopens
``librmw_<name>.so`` by name, so the library must sit in a directory of
``LD_LIBRARY_PATH`` (a sourced ROS install, or the wheels' bootstrapper, which adds
``<venv>/lib``) or under a prefix of ``AMENT_PREFIX_PATH`` — and rmw_implementation itself
must be there: the PyPI wheels carry none (their rcl is linked to Fast DDS), and with them
``RMW_IMPLEMENTATION=rmw_cyclonedds_cpp`` ends rcl at start-up (exit 102), wherever a Cyclone
library lies.

Loopback: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` is enough for Fast DDS (tcpdump on the
external interface saw no packet); Cyclone still advertises the external address with it
and needs its interface pinned to ``lo`` as well (``docs/node-design.md``).

Imports no ROS package: the launch files and the test set-up use it before rclpy loads.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Mapping

CYCLONE_DDS = "rmw_cyclonedds_cpp"
FAST_DDS = "rmw_fastrtps_cpp"
CYCLONE_LOOPBACK_URI = ("<CycloneDDS><Domain><General><Interfaces>"
                        "<NetworkInterface name=\"lo\"/>"
                        "</Interfaces></General></Domain></CycloneDDS>")


def _library_directories(environ: Mapping[str, str]) -> list[Path]:
    directories = [Path(part) for part in environ.get("LD_LIBRARY_PATH", "").split(os.pathsep)
                   if part]
    directories += [Path(prefix) / "lib"
                    for prefix in environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)
                    if prefix]
    return directories + [Path(sys.prefix) / "lib"]


def is_installed(rmw: str, environ: Mapping[str, str] = os.environ) -> bool:
    """Can rmw_implementation load middleware ``rmw`` in a process with ``environ``?"""
    directories = _library_directories(environ)
    return all(any((directory / f"lib{name}.so").is_file() for directory in directories)
               for name in (rmw, "rmw_implementation"))


def chosen(environ: Mapping[str, str] = os.environ) -> str:
    """``RMW_IMPLEMENTATION`` if set, else Cyclone DDS if installed, else Fast DDS."""
    return environ.get("RMW_IMPLEMENTATION") or (
        CYCLONE_DDS if is_installed(CYCLONE_DDS, environ) else FAST_DDS)


def loopback_environment(environ: Mapping[str, str] = os.environ) -> dict[str, str]:
    """The variables that select the chosen middleware and keep its DDS on loopback."""
    rmw = chosen(environ)
    variables = {"RMW_IMPLEMENTATION": rmw, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    if rmw == CYCLONE_DDS:
        variables["CYCLONEDDS_URI"] = CYCLONE_LOOPBACK_URI
    return variables
