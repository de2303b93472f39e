"""Planning off the executor, one job at a time; the newest request wins.

A job runs on a ``concurrent.futures`` executor with one worker. While it runs, newer
requests wait in a single pending slot: a newer one replaces an older waiting one, which
is superseded without being planned. The job of a waiting request is built only when it
starts (``build(now)``), so its splice time and start state are taken then, not when
it arrived. A running job cannot be interrupted (SLSQP has no hook); its result is marked
``superseded`` when a newer request arrived meanwhile.

Thread or process: planning is mostly Python, which holds the GIL, so a thread worker
delays the stream's timer; a process worker does not, at the cost of pickling the job
and the result (see benchmarks/bench_stream_jitter.py for the measured periods).
"""

from __future__ import annotations

import multiprocessing
import signal
from concurrent.futures import (BrokenExecutor, Executor, Future, ProcessPoolExecutor,
                                ThreadPoolExecutor)
from dataclasses import dataclass
from typing import Callable

from ..core.errors import PlanningError
from .job import JobResult, PlanningJob, run_job


@dataclass(frozen=True)
class Finished:
    """A request whose planning ended: ``result``, or ``error`` when its job could not
    even be built; ``superseded``: a newer request arrived while it was planned."""

    request_id: int
    result: JobResult | None
    error: str | None
    superseded: bool


def _ignore_interrupts() -> None:
    # Ctrl-C reaches the whole process group: the parent shuts the worker down, so the
    # child must not die on its own with a KeyboardInterrupt traceback.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _warm_up() -> None:
    """Nothing: submitted once so the process starts (and imports numpy, scipy) now."""


def make_executor(kind: str) -> Executor:
    """A one-worker executor: "thread", or "process" (spawned: no fork of a threaded node)."""
    if kind == "thread":
        return ThreadPoolExecutor(max_workers=1, thread_name_prefix="traj5455-planner")
    if kind == "process":
        executor = ProcessPoolExecutor(max_workers=1, initializer=_ignore_interrupts,
                                       mp_context=multiprocessing.get_context("spawn"))
        executor.submit(_warm_up)
        return executor
    raise ValueError(f"worker: {kind!r} is not one of thread, process")


class PlanningWorker:
    """Not thread-safe: the planner calls it under its own lock.

    ``executor_factory`` makes the one-worker executor, again if it breaks (a worker
    process that died), so one lost process costs one request, not the node.
    """

    def __init__(self, executor_factory: Callable[[], Executor],
                 run: Callable[[PlanningJob], JobResult] = run_job):
        self._executor_factory = executor_factory
        self._executor = executor_factory()
        self._run = run
        self._running: tuple[int, Future] | None = None
        self._pending: tuple[int, Callable[[float], PlanningJob]] | None = None
        self._newest = 0            # newest request id submitted
        self._ready: list[Finished] = []    # jobs that failed to build

    @property
    def busy(self) -> bool:
        return self._running is not None or self._pending is not None

    def submit(self, request_id: int, build: Callable[[float], PlanningJob],
               now: float) -> int | None:
        """Plan the request whose job ``build(now)`` makes when it starts; returns the id
        of a waiting request this one superseded, if any."""
        self._newest = max(self._newest, request_id)
        superseded = None
        if self._pending is not None:
            superseded = self._pending[0]
        self._pending = (request_id, build)
        if self._running is None:
            self._start_pending(now)
        return superseded

    def poll(self, now: float) -> list[Finished]:
        """Requests whose planning ended since the last poll; starts the waiting one."""
        finished = []
        if self._running is not None and self._running[1].done():
            request_id, future = self._running
            self._running = None
            try:
                finished.append(Finished(request_id, future.result(), None,
                                         request_id < self._newest))
            except Exception as error:   # noqa: BLE001 — a crashed job must not stop the node
                finished.append(Finished(request_id, None,
                                         f"planning failed: {type(error).__name__}: {error}",
                                         request_id < self._newest))
        if self._running is None and self._pending is not None:
            self._start_pending(now)
        finished.extend(self._ready)
        self._ready = []
        return finished

    def discard(self) -> list[int]:
        """Forget the running and the waiting request (a cancel); returns their ids.

        A running job still finishes in the background; its result is dropped.
        """
        ids = [entry[0] for entry in (self._running, self._pending) if entry is not None]
        if self._running is not None:
            self._running[1].cancel()
        self._running = self._pending = None
        self._ready = [f for f in self._ready if f.request_id not in ids]
        return ids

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
            self._executor.shutdown(wait=False)
            self._executor = self._executor_factory()
            future = self._executor.submit(self._run, job)
        self._running = (request_id, future)

    def close(self) -> None:
        """Stop the executor: waiting jobs are dropped, a running one is waited for."""
        self.discard()
        self._executor.shutdown(wait=True, cancel_futures=True)
