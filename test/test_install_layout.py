"""The ROS package as colcon builds it: manifest, executables, share/ data files."""

import configparser
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "traj5455_ros"


def console_scripts(scratch: Path) -> list[str]:
    """Executable names declared in setup.py, read from freshly built egg metadata."""
    out = subprocess.run([sys.executable, "setup.py", "-q", "egg_info", "--egg-base",
                          str(scratch)], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    parser = configparser.ConfigParser()
    parser.read(scratch / f"{PACKAGE}.egg-info" / "entry_points.txt")
    return sorted(parser["console_scripts"])


def test_manifest_is_a_valid_ament_python_package():
    package = pytest.importorskip("catkin_pkg.package")
    manifest = package.parse_package(ROOT / "package.xml")
    assert manifest.name == PACKAGE
    assert [e.content for e in manifest.exports if e.tagname == "build_type"] == ["ament_python"]
    exec_depends = {d.name for d in manifest.exec_depends}
    assert {"rclpy", "trajectory_msgs", "sensor_msgs", "std_srvs", "diagnostic_msgs",
            "geometry_msgs", "python3-numpy", "python3-scipy", "python3-yaml"} <= exec_depends


@pytest.fixture(scope="module")
def colcon_install(tmp_path_factory):
    pytest.importorskip("colcon_core")
    workspace = tmp_path_factory.mktemp("ws")
    listing = subprocess.run(["colcon", "--log-base", str(workspace / "log"), "list",
                              "--base-paths", str(ROOT)], capture_output=True, text=True)
    assert "(ros.ament_python)" in listing.stdout, listing.stdout + listing.stderr
    build = subprocess.run(
        ["colcon", "--log-base", str(workspace / "log"), "build", "--base-paths", str(ROOT),
         "--build-base", str(workspace / "build"), "--install-base", str(workspace / "install")],
        cwd=workspace, capture_output=True, text=True)
    assert build.returncode == 0, build.stdout + build.stderr
    return workspace / "install" / PACKAGE


def test_executables_land_in_lib(colcon_install, tmp_path):
    names = console_scripts(tmp_path)
    assert "traj5455" in names
    for name in names:
        assert (colcon_install / "lib" / PACKAGE / name).is_file(), name


def test_share_holds_manifest_launch_and_config(colcon_install):
    share = colcon_install / "share"
    assert (share / "ament_index" / "resource_index" / "packages" / PACKAGE).is_file()
    assert (share / PACKAGE / "package.xml").is_file()
    for folder, pattern in (("launch", "*.launch.py"), ("config", "*.yaml")):
        shipped = sorted(p.name for p in (ROOT / folder).glob(pattern))
        installed = sorted(p.name for p in (share / PACKAGE / folder).glob(pattern))
        assert installed == shipped, folder
