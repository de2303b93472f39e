"""The planning worker: newest request wins, builds jobs late, survives a broken executor."""

from concurrent.futures import BrokenExecutor, Executor, Future

from traj5455_ros.core.errors import PlanningError
from traj5455_ros.runtime.worker import PlanningWorker, make_executor


class HeldExecutor(Executor):
    """Completes jobs only on ``release``; ``broken`` refuses the next submit."""

    def __init__(self):
        self.held, self.broken = [], False

    def submit(self, fn, *args):
        if self.broken:
            raise BrokenExecutor("worker died")
        future = Future()
        self.held.append((future, fn, args))
        return future

    def release(self):
        for future, fn, args in self.held:
            if future.set_running_or_notify_cancel():
                future.set_result(fn(*args))
        self.held = []

    def shutdown(self, wait=True, *, cancel_futures=False):
        pass


def make(executors):
    return PlanningWorker(lambda: executors.append(HeldExecutor()) or executors[-1],
                          run=lambda job: ("planned", job))


def test_a_waiting_request_is_replaced_and_jobs_are_built_when_they_start():
    executors, built = [], []
    worker = make(executors)

    def build(name):
        return lambda now: built.append((name, now)) or name

    assert worker.submit(1, build("a"), now=0.0) == []
    assert worker.submit(2, build("b"), now=1.0) == []       # a, running, cannot be stopped
    assert worker.submit(3, build("c"), now=2.0) == [2]      # b never started
    assert built == [("a", 0.0)] and worker.busy
    executors[0].release()
    (finished,) = worker.poll(now=3.0)
    assert finished.request_id == 1 and finished.superseded and finished.result[1] == "a"
    assert built[-1] == ("c", 3.0)                          # built when it started
    executors[0].release()
    (finished,) = worker.poll(now=4.0)
    assert finished.request_id == 3 and not finished.superseded and not worker.busy


def test_build_errors_and_discard():
    executors = []
    worker = make(executors)

    def failing(now):
        raise PlanningError("points: nothing to move")

    worker.submit(1, failing, now=0.0)
    (finished,) = worker.poll(now=0.1)
    assert finished.error == "points: nothing to move" and finished.result is None
    worker.submit(2, lambda now: "x", now=0.2)
    worker.submit(3, lambda now: "y", now=0.3)
    assert sorted(worker.discard()) == [2, 3] and not worker.busy
    executors[0].release()
    assert worker.poll(now=0.4) == []                       # the dropped result is ignored


def test_a_broken_executor_is_replaced():
    executors = []
    worker = make(executors)
    executors[0].broken = True
    worker.submit(1, lambda now: "job", now=0.0)
    assert len(executors) == 2
    executors[1].release()
    (finished,) = worker.poll(now=1.0)
    assert finished.result == ("planned", "job")


def test_thread_executor_runs_jobs():
    executor = make_executor("thread")
    assert executor.submit(sum, [1, 2]).result(timeout=5) == 3
    executor.shutdown()
