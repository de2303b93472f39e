"""One exception family: every exception class the package defines derives from
Traj5455Error, and the ones for bad input are InputErrors (so also ValueErrors)."""

import importlib
import pkgutil

import traj5455_ros
from traj5455_ros.core.errors import (EvaluationError, FeedbackError, InfeasibleError,
                                      InputError, JointNamesError, PlanningError,
                                      Traj5455Error)
from traj5455_ros.runtime.outcome import LifecycleError


def defined_exceptions() -> list[type]:
    """Exception classes defined in the package's modules (nodes/ when rclpy imports)."""
    found = []
    for info in pkgutil.walk_packages(traj5455_ros.__path__, "traj5455_ros."):
        if info.name.endswith("__main__"):
            continue
        try:
            module = importlib.import_module(info.name)
        except ImportError as error:
            if info.name.startswith("traj5455_ros.nodes."):
                continue        # no rclpy here: test/nodes covers them where it is
            raise error
        found += [value for value in vars(module).values()
                  if isinstance(value, type) and issubclass(value, BaseException)
                  and value.__module__ == info.name]
    return found


def test_every_exception_of_the_package_is_a_traj5455_error():
    classes = defined_exceptions()
    assert len(classes) >= 15
    outside = [f"{cls.__module__}.{cls.__qualname__}" for cls in classes
               if not issubclass(cls, Traj5455Error)]
    assert not outside, f"derive these from core.errors.Traj5455Error: {', '.join(outside)}"


def test_bad_input_is_a_value_error_and_a_bug_is_not():
    for cls in (PlanningError, InfeasibleError, JointNamesError, FeedbackError,
                EvaluationError):
        assert issubclass(cls, InputError) and issubclass(cls, ValueError), cls
    for cls in (JointNamesError, FeedbackError, EvaluationError):
        assert not issubclass(cls, PlanningError), cls
    assert issubclass(LifecycleError, RuntimeError)
    assert not issubclass(LifecycleError, InputError)

