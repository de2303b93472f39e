"""The planning worker: newest request wins, builds jobs late, survives a broken executor,
stops a running job (a real process is killed and a spare takes over)."""

import math
import os
import time
from concurrent.futures import BrokenExecutor, Executor, Future

import pytest

from traj5455_ros.core.errors import PlanningError
from traj5455_ros.runtime.worker import (PlanningWorker, ProcessExecutor, ThreadExecutor,
                                         make_executor)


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


def test_make_executor_names_the_kind():
    assert isinstance(make_executor("thread"), ThreadExecutor)
    with pytest.raises(ValueError, match="worker: 'fiber' is not one of thread, process"):
        make_executor("fiber")


def test_an_abandoned_job_is_reported_and_the_next_one_starts():
    executors = []
    worker = make(executors)
    worker.max_compute_time = 2.0
    worker.submit(1, lambda now: "slow", now=0.0)
    assert worker.poll(now=2.0) == []
    worker.submit(2, lambda now: "next", now=2.5)        # a thread: waits behind it
    (finished,) = worker.poll(now=2.01 + 1)
    assert finished.request_id == 1 and finished.result is None
    assert finished.error.startswith("max_compute_time: still planning after 2 s")
    executors[0].release()
    (finished,) = worker.poll(now=4.0)
    assert finished.request_id == 2 and finished.result == ("planned", "next")


class WarmingExecutor(HeldExecutor):
    """A process executor's model: ``terminate`` drops its jobs, ``ready`` says whether
    it has finished starting."""

    def __init__(self):
        super().__init__()
        self.ready, self.terminated = False, False

    def terminate(self):
        self.terminated, self.held = True, []


def test_a_newer_request_stops_the_running_job_only_once_the_spare_is_ready():
    executors = []
    worker = PlanningWorker(lambda: executors.append(WarmingExecutor()) or executors[-1],
                            run=lambda job: ("planned", job))
    running, spare = executors
    worker.submit(1, lambda now: "long", now=0.0)
    assert worker.submit(2, lambda now: "b", now=0.1) == []     # the spare still starts
    assert worker.submit(3, lambda now: "c", now=0.2) == [2]    # replaces the waiting one
    assert worker.poll(now=0.3) == [] and not running.terminated
    spare.ready = True
    (stopped,) = worker.poll(now=0.4)
    assert (stopped.request_id, stopped.result, stopped.error, stopped.superseded) == \
        (1, None, None, True)
    assert running.terminated and worker._executor is spare and len(executors) == 3
    spare.release()
    (finished,) = worker.poll(now=0.5)
    assert finished.request_id == 3 and finished.result == ("planned", "c")
    # a running job that ends before the spare is ready leaves its process to the next
    worker.submit(4, lambda now: "d", now=0.6)
    worker.submit(5, lambda now: "e", now=0.7)
    spare.release()
    (superseded,) = worker.poll(now=0.8)
    assert superseded.request_id == 4 and superseded.superseded
    assert worker._executor is spare and [e.terminated for e in executors] == [True, False,
                                                                                False]
    spare.release()
    (finished,) = worker.poll(now=0.9)
    assert finished.request_id == 5 and finished.result == ("planned", "e")


def alive(pid, within=5.0):
    """False once the process is gone (killed and reaped) within ``within`` s."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        time.sleep(0.01)
    return True


def wait_for(worker, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        finished = worker.poll(now=0.0)
        if finished:
            return finished
        time.sleep(0.01)
    raise AssertionError("no job finished")


def test_a_running_process_job_is_killed_and_the_spare_takes_the_next():
    # time.sleep stands for a plan that does not end: run(job) = sleep(job seconds)
    worker = PlanningWorker(ProcessExecutor, run=time.sleep)
    try:
        assert worker.stops_running_jobs
        worker.submit(1, lambda now: 600, now=0.0)
        killed, spare = worker._executor.pid, worker._spare.pid
        assert worker.discard() == [1]
        assert not alive(killed) and worker._executor.pid == spare
        assert alive(worker._spare.pid, within=0)           # a new spare, starting
        worker.submit(2, lambda now: 0.0, now=0.0)
        (finished,) = wait_for(worker)
        assert finished.request_id == 2 and finished.error is None
        # a newer request stops a running one the same way, once the spare is ready
        worker.submit(3, lambda now: 600, now=0.0)
        running = worker._executor.pid
        deadline = time.monotonic() + 30
        while not worker._spare.ready and time.monotonic() < deadline:
            time.sleep(0.01)
        assert worker.submit(4, lambda now: 0.0, now=0.0) == [3]
        assert not alive(running)
        (finished,) = wait_for(worker)
        assert finished.request_id == 4 and not finished.superseded
    finally:
        pids = [worker._executor.pid, worker._spare.pid]
        worker.close()
    assert not any(alive(pid) for pid in pids)


def test_the_process_reports_a_failing_call_and_refuses_work_once_terminated():
    executor = ProcessExecutor()
    try:
        with pytest.raises(ValueError, match="math domain error"):
            executor.submit(math.sqrt, -1.0).result(timeout=30)
        running = executor.submit(time.sleep, 600)
    finally:
        executor.terminate()
    with pytest.raises(BrokenExecutor):
        running.result(timeout=5)
    with pytest.raises(BrokenExecutor):
        executor.submit(math.sqrt, 4.0)


def test_thread_executor_runs_on_a_daemon_thread():
    executor = ThreadExecutor()
    assert executor.submit(sum, [1, 2]).result(timeout=5) == 3
    with pytest.raises(ZeroDivisionError):
        executor.submit(lambda: 1 / 0).result(timeout=5)
    executor.shutdown()
