"""``traj5455_send``: send a case file to the planner and report what becomes of it.

    ros2 run traj5455_ros traj5455_send CASE.yaml [--planner traj5455_planner] [--timeout S]

Publishes the case's via points (and its start and end states) as one request on the
planner's ``~/via_points`` and prints each outcome of it from ``~/outcome`` until a final
one (completed, superseded, cancelled, aborted, rejected) or the timeout. A repetitive
case (``config/repetitive.yaml``) sets the planner's ``cycle_*`` parameters, in the
planner's joint order, and calls ``~/run_cycle``; its outcomes include one per cycle.
Exit status 0 on completed, 1 otherwise, 2 for a case file that cannot be sent.

The planner plans with its own limits (parameters max_velocity, ...), not the case's: a
request carries none. When the planner's differ from the case's, a note says so.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.utilities import remove_ros_args
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from ..core.errors import JointNamesError
from ..cases.case_file import Case, CaseFileError, RepetitiveCase, load_case_file
from ..cases.case_request import CaseRequestError, case_limit_values, case_request, \
    cycle_parameter_values
from ..runtime.outcome import FINAL, Outcome
from ..runtime.request import RequestData
from .conversions import REQUEST_QOS, outcome_fields, request_message

PROG = "traj5455_send"
DEFAULT_PLANNER = "traj5455_planner"
DEFAULT_TIMEOUT = 60.0
EXIT_COMPLETED, EXIT_NOT_COMPLETED, EXIT_USAGE = 0, 1, 2
_FINAL_WORDS = {outcome.value for outcome in FINAL}
_SPIN_PERIOD = 0.05         # s: how long one spin waits for a message
# Discovery matches each side on its own: once this end sees the planner, give the
# planner's end the same moment, so an immediate outcome (a rejection) is not lost.
_MATCH_GRACE = 0.3          # s
_PARAMETER_WAIT = 2.0       # s for the planner's parameter services (only for a note)


def parse_arguments(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog=PROG, description="Send a case file's via points to the traj5455 planner as "
        "one request and print its outcomes until a final one. Exit status: 0 completed, "
        "1 not completed (or timeout), 2 a case file that cannot be sent.")
    parser.add_argument("case", metavar="CASE.yaml",
                        help="via-point case (the format of `traj5455 plan`)")
    parser.add_argument("--planner", default=DEFAULT_PLANNER, metavar="NODE",
                        help=f"the planner node's name, relative or absolute (default: "
                        f"{DEFAULT_PLANNER})")
    parser.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="S",
                        help=f"seconds to wait for the planner and for a final outcome "
                        f"(default: {DEFAULT_TIMEOUT:g})")
    arguments = parser.parse_args(argv)
    if not arguments.timeout > 0:
        parser.error(f"--timeout: must be a positive number of seconds, got {arguments.timeout:g}")
    return arguments


def load_request(path: str) -> tuple[Case | RepetitiveCase, RequestData | None]:
    """The case and its request (None for a repetitive case: it goes by parameters);
    CaseFileError or CaseRequestError naming the field."""
    case = load_case_file(path)
    if isinstance(case, RepetitiveCase):
        return case, None
    return case, case_request(case)


def cycle_parameters(case: RepetitiveCase, joint_names) -> list[Parameter]:
    """The planner's cycle_* parameters for ``case``, rows in ``joint_names`` order;
    JointNamesError if the case's joints are not those."""
    return [Parameter(name, value=value)
            for name, value in cycle_parameter_values(case, joint_names).items()]


def describe(outcome: str, values: dict[str, str]) -> str:
    """One line for an outcome: the word, the reason, and for a plan its details."""
    reason = values.get("reason", "")
    line = f"request {values.get('request_id', '?')}: {outcome}" + (f": {reason}" if reason else "")
    if outcome == Outcome.PLANNED.value:
        details = ", ".join(f"{key} {value}" for key, value in values.items()
                            if key not in ("request_id", "reason") and value)
        line += f" ({details})"
    elif outcome == Outcome.CYCLE.value:
        line += f" {values.get('cycle', '?')} ({values.get('cycle_time', '?')} s)"
    return line


class ViaPointSender(Node):
    """Sends one request and follows its outcomes."""

    def __init__(self, planner: str) -> None:
        # a name of its own, so two senders at once do not collide
        super().__init__(f"send_via_points_{os.getpid()}")
        self._planner = planner
        self._publisher = self.create_publisher(JointTrajectory, f"{planner}/via_points",
                                                REQUEST_QOS)
        self._outcomes: list[tuple[str, dict[str, str]]] = []
        self._subscription = self.create_subscription(
            DiagnosticStatus, f"{planner}/outcome", self._on_outcome, 100)

    def _on_outcome(self, status: DiagnosticStatus) -> None:
        self._outcomes.append(outcome_fields(status))

    def _spin_until(self, done, deadline: float) -> bool:
        while not done():
            if time.monotonic() >= deadline:
                return False
            rclpy.spin_once(self, timeout_sec=_SPIN_PERIOD)
        return True

    def wait_for_planner(self, deadline: float) -> bool:
        matched = self._spin_until(lambda: self._publisher.get_subscription_count() > 0
                                   and self._subscription.get_publisher_count() > 0, deadline)
        if matched:
            self._spin_until(lambda: False, min(deadline, time.monotonic() + _MATCH_GRACE))
        return matched

    def limit_note(self, case: Case) -> str | None:
        """A note when the planner's joints or limits differ from the case's (None: same,
        or the planner's parameters could not be read in time)."""
        wanted = case_limit_values(case)
        client = AsyncParameterClient(self, self._planner)
        if not client.wait_for_services(_PARAMETER_WAIT):
            return None
        future = client.get_parameters(list(wanted))
        rclpy.spin_until_future_complete(self, future, timeout_sec=_PARAMETER_WAIT)
        if not future.done() or future.result() is None:
            return None
        actual = {name: parameter_value_to_python(value)
                  for name, value in zip(wanted, future.result().values)}
        if list(actual["joint_names"]) != list(wanted["joint_names"]):
            return (f"note: the planner plans joints {', '.join(actual['joint_names'])}, the "
                    f"case names {', '.join(wanted['joint_names'])}")
        differing = [name for name in wanted if name != "joint_names" and not np.allclose(
            np.broadcast_to(actual[name], len(wanted[name])), wanted[name])]
        if not differing:
            return None
        return ("note: the planner plans with its own limits, which differ from the case's: "
                + "; ".join(f"{name} {list(actual[name])} (case: {list(wanted[name])})"
                            for name in differing))

    def send(self, request: RequestData, deadline: float) -> int:
        """Publish ``request``; print its outcomes; the exit status."""
        self._outcomes.clear()      # outcomes of earlier requests are not ours
        self._publisher.publish(request_message(request))
        return self._follow(deadline)

    def run_task(self, case: RepetitiveCase, deadline: float) -> int:
        """Set the planner's cycle_* parameters to ``case`` and call ~/run_cycle; print
        the task's outcomes; the exit status."""
        client = AsyncParameterClient(self, self._planner)
        remaining = max(0.0, deadline - time.monotonic())
        if not client.wait_for_services(remaining):
            print(f"{PROG}: the planner's parameter services did not answer", file=sys.stderr)
            return EXIT_NOT_COMPLETED
        future = client.get_parameters(["joint_names"])
        rclpy.spin_until_future_complete(self, future, timeout_sec=remaining)
        if not future.done() or future.result() is None:
            print(f"{PROG}: could not read the planner's joint_names", file=sys.stderr)
            return EXIT_NOT_COMPLETED
        joint_names = parameter_value_to_python(future.result().values[0])
        try:
            parameters = cycle_parameters(case, joint_names)
        except JointNamesError as error:
            print(f"{PROG}: error: {case.name}: {error}", file=sys.stderr)
            return EXIT_USAGE
        future = client.set_parameters(parameters)
        rclpy.spin_until_future_complete(self, future, timeout_sec=remaining)
        refused = [] if not future.done() or future.result() is None else \
            [r.reason for r in future.result().results if not r.successful]
        if not future.done() or refused:
            print(f"{PROG}: the planner refused the task's parameters: "
                  f"{'; '.join(refused) or 'no answer'}", file=sys.stderr)
            return EXIT_NOT_COMPLETED
        run_cycle = self.create_client(Trigger, f"{self._planner}/run_cycle")
        if not run_cycle.wait_for_service(timeout_sec=max(0.0, deadline - time.monotonic())):
            print(f"{PROG}: no {self._planner}/run_cycle service", file=sys.stderr)
            return EXIT_NOT_COMPLETED
        self._outcomes.clear()
        run_cycle.call_async(Trigger.Request())
        return self._follow(deadline)

    def _follow(self, deadline: float) -> int:
        """Print the outcomes of the next request until its final one; the exit status."""
        ours = None
        final = None

        def follow() -> bool:
            nonlocal ours, final
            while self._outcomes:
                outcome, values = self._outcomes.pop(0)
                if ours is None:
                    ours = values.get("request_id")
                if values.get("request_id") != ours:
                    continue
                print(describe(outcome, values), flush=True)
                if outcome in _FINAL_WORDS:
                    final = outcome
            return final is not None

        if not self._spin_until(follow, deadline):
            print(f"{PROG}: no final outcome within --timeout"
                  + (f" (request {ours})" if ours else " (no outcome at all)"), file=sys.stderr)
            return EXIT_NOT_COMPLETED
        return EXIT_COMPLETED if final == Outcome.COMPLETED.value else EXIT_NOT_COMPLETED


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv if argv is None else argv
    arguments = parse_arguments(remove_ros_args(argv)[1:])
    try:
        case, request = load_request(arguments.case)
    except (CaseFileError, CaseRequestError) as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    deadline = time.monotonic() + arguments.timeout
    rclpy.init(args=argv)
    node = None
    try:
        node = ViaPointSender(arguments.planner)
        if not node.wait_for_planner(deadline):
            print(f"{PROG}: no planner at {node.resolve_topic_name(arguments.planner)} within "
                  f"--timeout ({arguments.timeout:g} s): nobody reads its via_points or "
                  "writes its outcome", file=sys.stderr)
            return EXIT_NOT_COMPLETED
        note = node.limit_note(case)
        if note:
            print(note, flush=True)
        if request is None:
            print(f"running {case.name}: speed-up, {case.repetitions} x the cycle, slow-down",
                  flush=True)
            return node.run_task(case, deadline)
        print(f"sending {case.name}: {len(request.points)} via points", flush=True)
        return node.send(request, deadline)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
