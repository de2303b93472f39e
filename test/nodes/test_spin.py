"""spin_until_interrupted on real rclpy executors (skipped where rclpy is not installed).

Ctrl-C is simulated by a timer callback sending SIGINT to the process, as a terminal
does: Python then raises KeyboardInterrupt in the main thread (this test's), which by then
waits inside spin_until_interrupted while the executor spins in its own thread. Python's
SIGINT handler is installed for the test, as ``spin.init`` installs it for a node: a
process started in the background by a shell inherits SIGINT ignored (and then Python
installs no handler), and the test hung so.
"""

import os
import signal
import threading

import pytest

rclpy = pytest.importorskip("rclpy")

from rclpy.context import Context  # noqa: E402
from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor  # noqa: E402

from ros_environment import LOOPBACK, domain_id  # noqa: E402
from traj5455_ros.nodes.spin import spin_until_interrupted  # noqa: E402

DOMAIN = domain_id(__name__)
PERIOD = 0.05       # s of the test timers


@pytest.fixture
def interruptible():
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture
def context(monkeypatch):
    for name, value in LOOPBACK.items():
        monkeypatch.setenv(name, value)
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.mark.parametrize("make_executor", [SingleThreadedExecutor, MultiThreadedExecutor])
def test_ctrl_c_ends_the_spin_and_leaves_no_thread_running(interruptible, context,
                                                           make_executor):
    executor = make_executor(context=context)
    node = rclpy.create_node("spun", context=context)
    ticks = []

    def tick():
        ticks.append(threading.current_thread().name)
        if len(ticks) == 3:
            os.kill(os.getpid(), signal.SIGINT)

    node.create_timer(PERIOD, tick)
    executor.add_node(node)
    try:
        spin_until_interrupted(executor)        # returns: it took the KeyboardInterrupt
    finally:
        executor.shutdown()
        node.destroy_node()
    assert len(ticks) >= 3
    assert threading.main_thread().name not in ticks    # callbacks ran off the main thread
    assert "executor" not in [thread.name for thread in threading.enumerate()]


def test_a_failing_callback_is_raised_in_the_caller(context):
    executor = SingleThreadedExecutor(context=context)
    node = rclpy.create_node("failing", context=context)

    def fail():
        raise ValueError("callback failed")

    node.create_timer(PERIOD, fail)
    executor.add_node(node)
    try:
        with pytest.raises(ValueError, match="callback failed"):
            spin_until_interrupted(executor)
    finally:
        executor.shutdown()
        node.destroy_node()
