"""Planning off the executor, one job at a time; the newest request wins.

A job runs on an executor with one worker. While it runs, newer requests wait in a
single pending slot: a newer one replaces an older waiting one, which is superseded
without being planned. The job of a waiting request is built only when it starts
(``build(now)``), so its splice time and start state are taken then, not when it arrived.

A running job is stopped — by a cancel, a newer request, or ``max_compute_time`` — where
the executor can ``terminate``: the process executor kills its process (SLSQP has no
hook to interrupt it, and a 5000-point plan runs for minutes) and a warm spare process,
started beforehand, takes the next job at once while a new spare starts in the
background. A newer request stops it only once that spare is ready (has imported numpy
and scipy); until then the running job goes on, and the newer one takes its process if
it ends first. A thread cannot be killed: there the job runs on, its result dropped, until
it ends or the optimizer abandons it at ``max_compute_time`` (``bounds.py``), and the next
job waits for it.

Thread or process: planning is mostly Python, which holds the GIL, so a thread worker
delays the stream's timer; a process worker does not, at the cost of pickling the job
and the result (see benchmarks/bench_stream_jitter.py for the measured periods). Both
executors run daemon threads, so a job still running never holds up the interpreter's
exit.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import queue
import signal
import threading
from collections import deque
from concurrent.futures import BrokenExecutor, Executor, Future
from dataclasses import dataclass
from typing import Callable

from ..core.errors import PlanningError
from .job import JobResult, PlanningJob, run_job

_NICENESS = 5      # the planner process's priority below the node's


@dataclass(frozen=True)
class Finished:
    """A request whose planning ended: ``result``, or ``error`` when its job could not
    be built or was abandoned, or neither when it was stopped for a newer request;
    ``superseded``: a newer request arrived while it was planned."""

    request_id: int
    result: JobResult | None
    error: str | None
    superseded: bool


def _warm_up() -> None:
    """Nothing: submitted once so that the process starts (imports numpy, scipy) now."""


def _serve(connection) -> None:
    """The planner process: run each call received, send back (True, result) or
    (False, exception), until the parent closes the pipe."""
    # Ctrl-C reaches the whole process group: the parent ends this process, so it must
    # not die on its own with a KeyboardInterrupt traceback.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # below the node: on a busy machine the stream's timer must get the CPU first
    os.nice(_NICENESS)
    while True:
        try:
            fn, args, kwargs = connection.recv()
        except (EOFError, OSError):
            return
        try:
            reply = (True, fn(*args, **kwargs))
        except Exception as error:      # noqa: BLE001 — reported to the parent as the job's
            reply = (False, error)
        try:
            connection.send(reply)
        except Exception as error:      # noqa: BLE001 — an unpicklable result or exception
            connection.send((False, RuntimeError(f"{type(error).__name__}: {error}")))


class ProcessExecutor(Executor):
    """One spawned process (no fork of a threaded node) running calls in order;
    ``terminate`` kills it at once. A reader thread resolves the futures."""

    def __init__(self):
        context = multiprocessing.get_context("spawn")
        self._connection, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child,),
                                        name="traj5455-planner", daemon=True)
        self._process.start()
        child.close()
        self._lock = threading.Lock()
        self._futures: deque[Future] = deque()
        self._ended = False
        self._reader = threading.Thread(target=self._read, name="traj5455-planner-results",
                                        daemon=True)
        self._reader.start()
        self._warm = self.submit(_warm_up)

    @property
    def pid(self) -> int:
        return self._process.pid

    @property
    def ready(self) -> bool:
        """True once the process has imported numpy and scipy and waits for calls."""
        return self._warm.done()

    def submit(self, fn, /, *args, **kwargs) -> Future:
        with self._lock:
            if self._ended:
                raise BrokenExecutor("planner process: ended")
            future: Future = Future()
            self._futures.append(future)
            try:
                self._connection.send((fn, args, kwargs))
            except (OSError, ValueError) as error:
                self._futures.pop()
                raise BrokenExecutor(f"planner process: {error}") from None
            return future

    def _read(self) -> None:
        while True:
            try:
                ok, value = self._connection.recv()
            except (EOFError, OSError):
                break
            with self._lock:
                future = self._futures.popleft()
            if future.set_running_or_notify_cancel():
                if ok:
                    future.set_result(value)
                else:
                    future.set_exception(value)
        with self._lock:
            self._ended = True
            futures, self._futures = list(self._futures), deque()
        for future in futures:
            if future.set_running_or_notify_cancel():
                future.set_exception(BrokenExecutor("planner process: ended"))
        self._process.join()
        self._connection.close()

    def terminate(self) -> None:
        """Kill the process now; its futures fail with BrokenExecutor (unless cancelled).
        The reader thread reaps it, so this does not wait."""
        with self._lock:
            self._ended = True
        self._process.kill()

    def shutdown(self, wait=True, *, cancel_futures=False) -> None:
        self.terminate()


class ThreadExecutor(Executor):
    """One daemon thread running calls in order (concurrent.futures' threads are joined
    at exit, which would wait for a running plan)."""

    def __init__(self):
        self._calls: queue.SimpleQueue = queue.SimpleQueue()
        threading.Thread(target=self._serve, name="traj5455-planner", daemon=True).start()

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        self._calls.put((future, fn, args, kwargs))
        return future

    def _serve(self) -> None:
        while (call := self._calls.get()) is not None:
            future, fn, args, kwargs = call
            if future.set_running_or_notify_cancel():
                try:
                    future.set_result(fn(*args, **kwargs))
                except Exception as error:  # noqa: BLE001 — reported as the job's failure
                    future.set_exception(error)

    def shutdown(self, wait=True, *, cancel_futures=False) -> None:
        self._calls.put(None)


def make_executor(kind: str) -> Executor:
    """A one-worker executor: "thread", or "process"."""
    if kind == "thread":
        return ThreadExecutor()
    if kind == "process":
        return ProcessExecutor()
    raise ValueError(f"worker: {kind!r} is not one of thread, process")


def _terminable(executor: Executor) -> bool:
    return callable(getattr(executor, "terminate", None))


class PlanningWorker:
    """Not thread-safe: the planner calls it under its own lock.

    ``executor_factory`` makes the one-worker executor, again if it breaks (a worker
    process that died), so one lost process costs one request, not the node. When its
    executors can ``terminate``, a spare one is kept ready. ``max_compute_time``: a job
    running longer (by the ``now`` of ``poll``) is abandoned.
    """

    def __init__(self, executor_factory: Callable[[], Executor],
                 run: Callable[[PlanningJob], JobResult] = run_job,
                 max_compute_time: float = math.inf):
        self._executor_factory = executor_factory
        self._executor = executor_factory()
        self._spare = executor_factory() if _terminable(self._executor) else None
        self._run = run
        self.max_compute_time = max_compute_time
        self._running: tuple[int, Future, float] | None = None     # id, future, start
        self._pending: tuple[int, Callable[[float], PlanningJob]] | None = None
        self._newest = 0            # newest request id submitted
        self._ready: list[Finished] = []    # jobs that failed to build

    @property
    def busy(self) -> bool:
        return self._running is not None or self._pending is not None

    @property
    def stops_running_jobs(self) -> bool:
        """True when a running job can be stopped (a process worker), not only dropped."""
        return self._spare is not None

    def submit(self, request_id: int, build: Callable[[float], PlanningJob],
               now: float) -> list[int]:
        """Plan the request whose job ``build(now)`` makes when it starts; returns the ids
        it superseded: a waiting request, and a running one when it can be stopped now."""
        self._newest = max(self._newest, request_id)
        superseded = []
        if self._pending is not None:
            superseded.append(self._pending[0])
        self._pending = (request_id, build)
        if self._takes_over():
            superseded.append(self._stop_running())
        if self._running is None:
            self._start_pending(now)
        return superseded

    def _takes_over(self) -> bool:
        """True when the running job is to be stopped for the waiting one: a spare is
        ready to take it. A spare still importing would make the waiting job wait as
        long, and a burst of requests would kill and respawn a process per request; the
        running job goes on meanwhile, and is stopped once the spare is ready (poll)."""
        return (self._running is not None and self._pending is not None
                and self.stops_running_jobs and getattr(self._spare, "ready", True))

    def poll(self, now: float) -> list[Finished]:
        """Requests whose planning ended since the last poll; starts the waiting one."""
        finished = []
        if self._running is not None and self._running[1].done():
            request_id, future, _ = self._running
            self._running = None
            try:
                finished.append(Finished(request_id, future.result(), None,
                                         request_id < self._newest))
            except BrokenExecutor:
                self._replace_executor()
                finished.append(Finished(request_id, None, "planning failed: the planner "
                                         "process died (out of memory?)",
                                         request_id < self._newest))
            except Exception as error:   # noqa: BLE001 — a crashed job must not stop the node
                finished.append(Finished(request_id, None,
                                         f"planning failed: {type(error).__name__}: {error}",
                                         request_id < self._newest))
        elif self._running is not None and now - self._running[2] > self.max_compute_time:
            request_id = self._stop_running()
            finished.append(Finished(
                request_id, None, f"max_compute_time: still planning after "
                f"{self.max_compute_time:g} s; abandoned (send fewer via points, or raise "
                f"max_compute_time)", request_id < self._newest))
        elif self._takes_over():
            finished.append(Finished(self._stop_running(), None, None, True))
        if self._running is None and self._pending is not None:
            self._start_pending(now)
        finished.extend(self._ready)
        self._ready = []
        return finished

    def discard(self) -> list[int]:
        """Forget the running and the waiting request (a cancel); returns their ids.

        A running job is stopped where the executor can terminate; elsewhere it
        finishes in the background and its result is dropped.
        """
        ids = [entry[0] for entry in (self._running, self._pending) if entry is not None]
        if self._running is not None:
            self._stop_running()
        self._pending = None
        self._ready = [f for f in self._ready if f.request_id not in ids]
        return ids

    def close(self) -> None:
        """Stop at once: the running job is killed (process) or left to a daemon thread."""
        self.discard()
        for executor in (self._executor, self._spare):
            if executor is not None:
                executor.shutdown(wait=False, cancel_futures=True)

    def _stop_running(self) -> int:
        request_id, future, _ = self._running
        self._running = None
        future.cancel()
        if self.stops_running_jobs:
            self._executor.terminate()
            self._executor, self._spare = self._spare, self._executor_factory()
        return request_id

    def _replace_executor(self) -> None:
        self._executor.shutdown(wait=False)
        if self._spare is not None:
            self._executor, self._spare = self._spare, self._executor_factory()
        else:
            self._executor = self._executor_factory()

    def _start_pending(self, now: float) -> None:
        request_id, build = self._pending
        self._pending = None
        try:
            job = build(now)
        except PlanningError as error:
            self._ready.append(Finished(request_id, None, str(error),
                                        request_id < self._newest))
            return
        try:
            future = self._executor.submit(self._run, job)
        except BrokenExecutor:
            self._replace_executor()
            try:
                future = self._executor.submit(self._run, job)
            except BrokenExecutor as error:     # the fresh one died as well
                self._ready.append(Finished(request_id, None, f"planning failed: {error}",
                                            request_id < self._newest))
                return
        self._running = (request_id, future, now)
