"""Running a node's executor until Ctrl-C (or SIGTERM) without racing the shutdown.

Found on Jazzy by stopping the nodes with SIGINT in a loop, early and late:

* Python raises KeyboardInterrupt in the main thread at whatever line it is running.
  Inside an executor that can be between the start of a thread-pool worker and its
  registration for shutdown (concurrent.futures): the interpreter then waits for that
  worker forever at exit (the planner node hung so after an early Ctrl-C).
* rclpy's own SIGINT/SIGTERM handling shuts the context down from a thread of its own,
  while the executor builds its wait set or a callback publishes (RCLError: context not
  valid, and a traceback).
* A thread still inside rclpy when the interpreter exits aborts the process
  ("terminate called without an active exception"). Python 3.11's ``Thread.join``,
  interrupted by KeyboardInterrupt, marks the thread as stopped although it still runs.

So rclpy installs no signal handlers here, SIGTERM raises KeyboardInterrupt as SIGINT
does, and the executor spins in a thread of its own while the main thread only waits
(on an event, not a join, in short waits). On KeyboardInterrupt the main thread
completes the future the spin runs until, which wakes it and ends it without starting
another callback; the caller then shuts executor, node and context down from the main
thread, in that order. (Any other wake-up, a guard condition or a timeout, starts one
more callback that may still run on the executor's threads while they are destroyed:
"exception was never retrieved: cannot use Destroyable".)
"""

from __future__ import annotations

import signal
import threading

import rclpy
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

# s between the main thread's checks for a signal: one received by another thread does
# not end its wait, Python runs the handler at the next check
_SIGNAL_CHECK = 0.2


def init(args: list[str] | None) -> None:
    """``rclpy.init`` with SIGINT and SIGTERM left to Python (KeyboardInterrupt)."""
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)


def spin_until_interrupted(executor: Executor) -> None:
    """Spin ``executor`` until KeyboardInterrupt or a shutdown of its context; an
    exception of a callback is raised here."""
    stop = Future()
    ended = threading.Event()
    failures: list[BaseException] = []

    def spin() -> None:
        try:
            executor.spin_until_future_complete(stop)
        except ExternalShutdownException:
            pass
        except BaseException as error:  # noqa: BLE001 — re-raised in the main thread
            failures.append(error)
        finally:
            ended.set()

    spinner = threading.Thread(target=spin, name="executor")
    spinner.start()
    try:
        while not ended.wait(_SIGNAL_CHECK):    # not spinner.join(), see above
            pass
    except KeyboardInterrupt:
        stop.set_result(None)
    spinner.join()
    if failures:
        raise failures[0]
