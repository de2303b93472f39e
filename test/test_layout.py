"""The package's import rules, read from every module's imports (``ast``, nothing imported).

Layers, bottom up; each folder may import its own and the ones listed for it:

* ``core/`` (with ``core/timing/``): nothing of the package (numpy/scipy maths).
* ``common/``: core.
* ``runtime/``: core, common (the planner's execution, never the simulation or case files).
* ``cases/``: core, common, runtime (a case becomes a planner request).
* ``simulation/``: the gantry model files (``SIMULATION_MODEL``) import core and common
  only, so the plant knows nothing of the planner; the harness files
  (``SIMULATION_HARNESS``) drive the planner runtime against that model and may also
  import runtime and cases.
* ``cli/`` and ``nodes/``: everything below; nothing imports them, nor they each other.

Only ``nodes/`` imports rclpy or a ROS message, service or launch package. Comments cite
the project's own ``docs/``, and every file they cite exists.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

PACKAGE = "traj5455_ros"
ROOT = Path(__file__).resolve().parent.parent / PACKAGE
REPOSITORY = ROOT.parent
DOC_CITATION = re.compile(r"\bdocs/([\w.-]+\.md)\b")
# files that are not ours to cite: reference notes a user of the package does not have
FOREIGN_DOCS = re.compile(r"5455-method\.md|ros-notes\.md|shared/docs")

BELOW_TOP = {"core", "common", "runtime", "cases", "simulation", "share"}
ALLOWED = {
    "core": {"core"},
    "common": {"core", "common"},
    "runtime": {"core", "common", "runtime"},
    "cases": {"core", "common", "runtime", "cases"},
    "simulation": {"core", "common", "simulation"},
    "cli": BELOW_TOP | {"cli"},
    "nodes": BELOW_TOP | {"nodes"},
    "share": set(),
}
SIMULATION_MODEL = {"gantry_model", "gantry_parameters", "gantry_command", "step_clock"}
SIMULATION_HARNESS = {"closed_loop", "execution_metrics", "case_simulation", "method_comparison"}
HARNESS_ALLOWED = ALLOWED["simulation"] | {"runtime", "cases"}

ROS_PACKAGES = {"rclpy", "rcl", "rmw", "launch", "launch_ros", "launch_testing",
                "message_filters", "tf2_ros", "rosidl_runtime_py", "rosidl_parser",
                "ros2cli", "ament_index_python"}
ROS_PATTERN = re.compile(r"_(msgs|srvs|interfaces|actions)$")
# share.py finds the installed config/ with ament_index_python when it is there: a plain
# Python lookup of the ament index, not the ROS client library.
ROS_EXCEPTIONS = {(f"{PACKAGE}.share", "ament_index_python")}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(module: str, is_package: bool, source: str) -> list[tuple[int, str]]:
    """(line, absolute module name) of each import in ``source``, relative ones resolved.

    ``from traj5455_ros import a`` yields ``traj5455_ros.a``: ``a`` may be a folder; any
    other ``from X import a`` yields X, whose folder is that of ``a``."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base[:len(base) - node.level + (1 if is_package else 0)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            if target == PACKAGE:
                found.extend((node.lineno, f"{target}.{alias.name}") for alias in node.names)
            else:
                found.append((node.lineno, target))
    return found


def layer(module: str) -> str | None:
    """The folder (or top-level module) of a package module; None for the package root."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def violations(module: str, is_package: bool, source: str, where: str) -> list[str]:
    """Every import of ``source`` that breaks a rule, one line each naming the rule."""
    own = layer(module)
    problems = []
    simulation_file = module.split(".")[2] if own == "simulation" and module.count(".") >= 2 \
        else None
    allowed = HARNESS_ALLOWED if simulation_file in SIMULATION_HARNESS else ALLOWED.get(own)
    for line, target in imported_modules(module, is_package, source):
        top = target.split(".")[0]
        if top == PACKAGE:
            other = layer(target)
            if other is None or allowed is None:
                continue
            if other not in ALLOWED:
                continue        # a name imported from the package root, e.g. __version__
            if other not in allowed:
                what = (f"simulation/{simulation_file}.py is a model file "
                        f"(SIMULATION_MODEL)" if simulation_file in SIMULATION_MODEL
                        else f"{own}/")
                problems.append(f"{where}:{line} imports {target}: {what} may import only "
                                f"{', '.join(sorted(allowed)) or 'nothing of the package'}")
        elif own != "nodes" and (top in ROS_PACKAGES or ROS_PATTERN.search(top)) \
                and (module, top) not in ROS_EXCEPTIONS:
            problems.append(f"{where}:{line} imports {target}: only nodes/ may import ROS "
                            f"(rclpy, messages, services, launch)")
    return problems


def package_modules() -> list[Path]:
    return sorted(ROOT.rglob("*.py"))


def test_every_folder_of_the_package_has_a_layer():
    folders = {path.relative_to(ROOT).parts[0].removesuffix(".py") for path in package_modules()
               if path.name != "__init__.py" or len(path.relative_to(ROOT).parts) > 1}
    unplaced = sorted(folders - set(ALLOWED))
    assert not unplaced, (f"{', '.join(unplaced)}: not in test_layout.ALLOWED; say which "
                          f"layers it may import")


def test_every_simulation_file_is_model_or_harness():
    files = {path.stem for path in (ROOT / "simulation").glob("*.py")} - {"__init__"}
    unplaced = sorted(files - SIMULATION_MODEL - SIMULATION_HARNESS)
    assert not unplaced, (
        f"simulation/{unplaced[0]}.py: add it to SIMULATION_MODEL (imports core and common "
        f"only) or SIMULATION_HARNESS (drives the planner runtime) in test/test_layout.py")


def test_every_module_keeps_the_import_rules():
    problems = []
    for path in package_modules():
        problems += violations(module_name(path), path.name == "__init__.py",
                               path.read_text(encoding="utf-8"),
                               str(path.relative_to(ROOT.parent)))
    assert not problems, "import rules broken (see test/test_layout.py):\n" + \
        "\n".join(problems)


def test_the_rules_catch_each_kind_of_violation():
    cases = {
        ("traj5455_ros.core.peaks", "from ..runtime.job import run_job"): "core/ may import",
        ("traj5455_ros.core.timing.solver", "from ...common import joints"): "core/ may",
        ("traj5455_ros.common.joints", "from traj5455_ros.cases import case_file"): "common/",
        ("traj5455_ros.runtime.job", "from ..simulation.gantry_model import G"): "runtime/",
        ("traj5455_ros.cases.case_file", "from ..nodes import conversions"): "cases/",
        ("traj5455_ros.simulation.gantry_model", "from ..runtime import planner"): "model file",
        ("traj5455_ros.runtime.worker", "from ..cli.plan import plan_case"): "runtime/",
        ("traj5455_ros.cli.plan", "from traj5455_ros.nodes import spin"): "cli/",
        ("traj5455_ros.nodes.spin", "from ..cli import main"): "nodes/",
        ("traj5455_ros.runtime.planner", "import rclpy"): "only nodes/",
        ("traj5455_ros.cli.plan", "from trajectory_msgs.msg import JointTrajectory"): "nodes/",
        ("traj5455_ros.simulation.closed_loop",
         "def f():\n    from std_srvs.srv import Trigger"): "only nodes/",
    }
    for (module, source), words in cases.items():
        found = violations(module, False, source, "x.py")
        assert len(found) == 1 and words in found[0], (module, source, found)
    allowed = {
        ("traj5455_ros.simulation.closed_loop", "from ..runtime.planner import Planner"),
        ("traj5455_ros.simulation.case_simulation", "from ..cases.case_file import Case"),
        ("traj5455_ros.nodes.planner_node", "import rclpy\nfrom ..runtime import planner"),
        ("traj5455_ros.cli", "from traj5455_ros import __version__"),
        ("traj5455_ros.core.timing", "from . import solver\nfrom ..assembly import System"),
    }
    for module, source in allowed:
        assert violations(module, module.count(".") == 1 or "timing" in module, source,
                          "x.py") == [], (module, source)


def cited_sources() -> list[Path]:
    return sorted([*ROOT.rglob("*.py"), *(REPOSITORY / "test").rglob("*.py"),
                   *(REPOSITORY / "benchmarks").rglob("*.py"), REPOSITORY / "README.md",
                   *(REPOSITORY / "docs").glob("*.md")])


def test_comments_cite_only_docs_that_exist():
    problems = []
    for path in cited_sources():
        if path == Path(__file__).resolve():
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            where = f"{path.relative_to(REPOSITORY)}:{number}"
            if FOREIGN_DOCS.search(line):
                problems.append(f"{where}: cites a note outside the repository; cite docs/")
            for name in DOC_CITATION.findall(line):
                if not (REPOSITORY / "docs" / name).is_file():
                    problems.append(f"{where}: cites docs/{name}, which does not exist")
    assert not problems, "\n".join(problems)
