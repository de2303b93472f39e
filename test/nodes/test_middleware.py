"""The middleware rule: RMW_IMPLEMENTATION, else Cyclone DDS where loadable, else Fast DDS.

Needs no ROS: "installed" is where rmw_implementation's dlopen looks, faked here with an
empty library file in a temporary directory.
"""

import pytest

from traj5455_ros.nodes import middleware


@pytest.fixture
def cyclone_library(tmp_path):
    (tmp_path / "lib").mkdir()
    for name in ("rmw_cyclonedds_cpp", "rmw_implementation"):
        (tmp_path / "lib" / f"lib{name}.so").touch()
    return tmp_path


def test_rmw_implementation_wins(cyclone_library):
    environ = {"RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
               "LD_LIBRARY_PATH": str(cyclone_library / "lib")}
    assert middleware.chosen(environ) == middleware.FAST_DDS
    assert "CYCLONEDDS_URI" not in middleware.loopback_environment(environ)


@pytest.mark.parametrize("variable, suffix", [("LD_LIBRARY_PATH", "lib"),
                                              ("AMENT_PREFIX_PATH", "")])
def test_cyclone_where_installed_pinned_to_loopback(cyclone_library, variable, suffix):
    environ = {variable: f"/nonexistent:{cyclone_library / suffix}"}
    assert middleware.chosen(environ) == middleware.CYCLONE_DDS
    assert middleware.loopback_environment(environ) == {
        "RMW_IMPLEMENTATION": middleware.CYCLONE_DDS,
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "CYCLONEDDS_URI": middleware.CYCLONE_LOOPBACK_URI}
    assert '<NetworkInterface name="lo"/>' in middleware.CYCLONE_LOOPBACK_URI


def test_fast_dds_otherwise(tmp_path, monkeypatch):
    monkeypatch.setattr(middleware.sys, "prefix", str(tmp_path))    # a venv without Cyclone
    environ = {"LD_LIBRARY_PATH": str(tmp_path)}
    assert middleware.loopback_environment(environ) == {
        "RMW_IMPLEMENTATION": middleware.FAST_DDS, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def test_fast_dds_where_rcl_cannot_choose_cyclone(cyclone_library, tmp_path, monkeypatch):
    # the PyPI wheels: no rmw_implementation, rcl linked to Fast DDS (Cyclone: exit 102)
    monkeypatch.setattr(middleware.sys, "prefix", str(tmp_path))
    (cyclone_library / "lib" / "librmw_implementation.so").unlink()
    environ = {"LD_LIBRARY_PATH": str(cyclone_library / "lib")}
    assert middleware.chosen(environ) == middleware.FAST_DDS
