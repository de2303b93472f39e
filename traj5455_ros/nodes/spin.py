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
import sys
import threading
from typing import Callable

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from ..common.parameter_schema import ParameterError

# s between the main thread's checks for a signal: one received by another thread does
# not end its wait, Python runs the handler at the next check
_SIGNAL_CHECK = 0.2


def init(args: list[str] | None) -> None:
    """``rclpy.init`` with SIGINT and SIGTERM left to Python (KeyboardInterrupt)."""
    # SIGINT too: a process started in the background by a shell inherits it ignored,
    # and Python then installs no handler, so ros2 launch's Ctrl-C would not reach us.
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.default_int_handler)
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


def run_node(name: str, make_node: Callable[[], Node], make_executor: Callable[[], Executor],
             args: list[str] | None, before_shutdown: Callable[[Node], None] | None = None
             ) -> int:
    """A node's ``main``: spin until Ctrl-C or SIGTERM (0), or 1 with one line on stderr
    for unusable parameters, a configuration mistake rather than a crash (no traceback).

    ``before_shutdown`` runs first at the end, while the executor's threads still exist,
    so that a callback still running on one can finish (Jazzy's executor.shutdown does
    not wait for it).
    """
    init(args)
    node = None
    executor = make_executor()
    try:
        node = make_node()
        executor.add_node(node)
        spin_until_interrupted(executor)
    except KeyboardInterrupt:
        pass        # Ctrl-C while the node was being built (later ones end the spin)
    except (ParameterError, ParameterException) as error:
        print(f"{name}: {error}", file=sys.stderr)
        return 1
    finally:
        if node is not None and before_shutdown is not None:
            before_shutdown(node)
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
