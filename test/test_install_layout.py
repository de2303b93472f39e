"""The package as colcon and pip install it: manifest, version, executables, share/ data."""

import ast
import configparser
import os
import subprocess
import sys
from pathlib import Path

import pytest

import traj5455_ros
from traj5455_ros import share

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "traj5455_ros"
# rosdep keys of the pip dependencies the package imports unconditionally
ROSDEP_KEYS = {"numpy": "python3-numpy", "scipy": "python3-scipy", "yaml": "python3-yaml"}
# imported only inside a function that works (or says what is missing) without them
OPTIONAL = {"threadpoolctl", "matplotlib"}
EXECUTABLES = {"traj5455_planner": "planner", "traj5455_gantry": "gantry",
               "traj5455_send": "send"}


def egg_info(scratch: Path) -> Path:
    """setup.py's metadata, freshly built into ``scratch``: the .egg-info folder."""
    out = subprocess.run([sys.executable, "setup.py", "-q", "egg_info", "--egg-base",
                          str(scratch)], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return scratch / f"{PACKAGE}.egg-info"


def console_scripts(scratch: Path) -> dict[str, str]:
    """Executable name -> entry point declared in setup.py."""
    parser = configparser.ConfigParser()
    parser.read(egg_info(scratch) / "entry_points.txt")
    return dict(parser["console_scripts"])


def imported_top_level_modules(paths) -> set[str]:
    """The top-level module of every absolute import in the files ``paths``."""
    modules = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                modules |= {alias.name.partition(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                modules.add(node.module.partition(".")[0])
    return modules


@pytest.fixture(scope="module")
def manifest():
    package = pytest.importorskip("catkin_pkg.package")
    return package.parse_package(ROOT / "package.xml")


def test_manifest_is_a_valid_ament_python_package(manifest):
    assert manifest.name == PACKAGE
    assert [e.content for e in manifest.exports if e.tagname == "build_type"] == ["ament_python"]


def test_manifest_declares_exactly_what_the_package_and_its_launch_files_import(manifest):
    sources = [*(ROOT / PACKAGE).rglob("*.py"), *(ROOT / "launch").glob("*.launch.py")]
    third_party = imported_top_level_modules(sources) - set(sys.stdlib_module_names) \
        - {PACKAGE} - OPTIONAL
    assert {ROSDEP_KEYS.get(module, module) for module in third_party} \
        == {dependency.name for dependency in manifest.exec_depends}


def test_one_version_number_in_package_xml_and_setup_py(manifest, tmp_path):
    metadata = (egg_info(tmp_path) / "PKG-INFO").read_text(encoding="utf-8")
    assert f"\nVersion: {manifest.version}\n" in metadata
    assert traj5455_ros.__version__ == manifest.version      # the installed metadata's
    assert not [path for path in [ROOT / "setup.py", *(ROOT / PACKAGE).rglob("*.py")]
                if manifest.version in path.read_text(encoding="utf-8")]


@pytest.mark.parametrize("executable", sorted(EXECUTABLES))
def test_executables_without_rclpy_print_one_line_naming_it_and_exit_1(executable, tmp_path):
    entry_point = console_scripts(tmp_path)[executable]
    assert entry_point == f"traj5455_ros.nodes.executables:{EXECUTABLES[executable]}"
    module, function = entry_point.split(":")
    # None in sys.modules makes `import rclpy` fail as if it were not installed
    hide_rclpy = (f"import sys; sys.modules['rclpy'] = None; import {module} as m; "
                  f"sys.exit(m.{function}())")
    out = subprocess.run([sys.executable, "-c", hide_rclpy], capture_output=True, text=True,
                         cwd=ROOT, timeout=60)
    assert out.returncode == 1 and out.stdout == ""
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert out.stderr.startswith(f"{executable}: needs the Python package 'rclpy'")


def test_share_directory_is_found_with_and_without_an_ament_index(tmp_path, monkeypatch):
    """The shipped config/ is found through ament where it knows the package, and where
    ament_index_python is installed but no index is set (the PyPI wheels) or knows no
    traj5455_ros (another workspace sourced), from the installation or the source tree."""
    pytest.importorskip("ament_index_python")

    def ships_the_cases(directory: Path) -> bool:
        return (directory / "config" / "pick_and_place.yaml").is_file()

    assert ships_the_cases(share.share_directory())
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    assert ships_the_cases(share.share_directory())
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))      # an index without us
    assert ships_the_cases(share.share_directory())
    index = tmp_path / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True)
    (index / PACKAGE).touch()
    indexed = tmp_path / "share" / PACKAGE
    (indexed / "config").mkdir(parents=True)
    assert share.share_directory() == indexed                   # ament's answer first
