"""The rclpy tests skip where rclpy is missing; with ``TRAJ5455_REQUIRE_ROS=1`` (CI sets it)
that, or any skipped node test, fails the run instead, so a green CI means they ran.

The skips allowed then are those of what the PyPI wheels do not carry: the launch test's
(marked ``launch``) where ros2launch is not installed, the action and JTC test modules'
where control_msgs is not, and the JTC tests' (marked ``ros2_control``) where ros2_control is
not.
"""

import importlib.util
import os

import pytest

REQUIRED = os.environ.get("TRAJ5455_REQUIRE_ROS") == "1"
_LAUNCH_INSTALLED = importlib.util.find_spec("ros2launch") is not None
# test modules needing a package the wheels do not carry (they skip themselves without it)
_OPTIONAL_PACKAGE = {"test_follow_joint_trajectory.py": "control_msgs",
                     "test_joint_trajectory_controller.py": "control_msgs"}
_unexpected_skips: list[str] = []
_ran: list[str] = []

if REQUIRED:
    import rclpy  # noqa: F401 — an ImportError here stops the run, naming the module


def pytest_configure(config):
    config.addinivalue_line("markers", "launch: needs ros2launch (skips without it)")
    config.addinivalue_line("markers", "ros2_control: needs ros2_control and JTC (skips "
                                       "without them)")


def _reason(report) -> str:
    longrepr = report.longrepr
    return longrepr[2] if isinstance(longrepr, tuple) else str(longrepr)


# A conftest's collection and test hooks see only the files under its folder: test/nodes.
def pytest_collectreport(report):
    package = _OPTIONAL_PACKAGE.get(os.path.basename(report.nodeid))
    allowed = package is not None and importlib.util.find_spec(package) is None
    if report.skipped and not allowed:
        _unexpected_skips.append(f"{report.nodeid}: {_reason(report)}")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.when == "call" and report.passed:
        _ran.append(item.nodeid)
    allowed = (item.get_closest_marker("launch") is not None and not _LAUNCH_INSTALLED) or \
        (item.get_closest_marker("ros2_control") is not None and not _ros2_control_installed())
    if report.skipped and not allowed:
        _unexpected_skips.append(f"{item.nodeid}: {_reason(report)}")


def _ros2_control_installed() -> bool:
    from jtc_rig import ros2_control_prefix
    return ros2_control_prefix() is not None


def _problems(config) -> list[str]:
    if not REQUIRED or config.option.collectonly:
        return []
    return _unexpected_skips + ([] if _ran else ["no rclpy test passed"])


def pytest_sessionfinish(session, exitstatus):
    if _problems(session.config):
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    problems = _problems(config)
    if problems:
        terminalreporter.section("TRAJ5455_REQUIRE_ROS=1: the rclpy tests must run, not skip",
                                 red=True)
        for problem in problems:
            terminalreporter.write_line(problem, red=True)
