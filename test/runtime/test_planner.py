"""The planner runtime end to end in simulated time: requests in, setpoints out.

Planning runs on a ``ManualExecutor``: jobs complete when the test says, so a plan can
take as long (in simulated time) as a test needs. Continuity is checked on the sampled
stream itself, by finite differences of its accelerations (an estimate of the jerk).
"""

from concurrent.futures import Executor, Future
from dataclasses import replace

import numpy as np
import pytest

from traj5455_ros.core.errors import InfeasibleError
from traj5455_ros.runtime.job import DIRECT, VIA_STOP
from traj5455_ros.runtime.outcome import FINAL, Level, Outcome
from traj5455_ros.runtime.parameters import REST_ONLY_METHODS, PlannerParameters
from traj5455_ros.runtime.planner import Planner
from traj5455_ros.runtime.request import PointData, RequestData
from traj5455_ros.runtime.splice import MAX_ATTEMPTS
from traj5455_ros.runtime.worker import PlanningWorker

JOINTS = ("x", "y", "z")
PATH = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.1, 0.06, 0.18], [0.3, 0.18, 0.2],
        [0.45, 0.27, 0.1], [0.45, 0.27, 0.0]]
DETOUR = [[0.3, 0.3, 0.25], [0.1, 0.4, 0.1], [0.0, 0.4, 0.0]]
ONWARD = [[0.3, 0.2, 0.2], [0.6, 0.3, 0.0]]
COMPUTE_SECONDS = 0.02


class ManualExecutor(Executor):
    """Runs submitted jobs only when ``run`` is called (or at every tick if ``automatic``).

    Each result reports ``COMPUTE_SECONDS`` of planning — the simulated time it took —
    so the splice lead, which grows with compute times, is the same on every machine.
    """

    def __init__(self, automatic=True):
        self.automatic = automatic
        self.queue = []

    def submit(self, fn, *args, **kwargs):
        future = Future()
        self.queue.append((future, fn, args, kwargs))
        return future

    def run(self):
        while self.queue:
            future, fn, args, kwargs = self.queue.pop(0)
            if future.set_running_or_notify_cancel():
                future.set_result(replace(fn(*args, **kwargs), compute_seconds=COMPUTE_SECONDS))

    def shutdown(self, wait=True, *, cancel_futures=False):
        self.queue.clear()


class KillableExecutor(ManualExecutor):
    """A process worker's model: ``terminate`` ends the job it runs, and the same object
    serves as the spare that takes over (its queue is empty again)."""

    def __init__(self, automatic=True):
        super().__init__(automatic)
        self.terminated = 0
        self.ready = True       # as the spare: started, it can take a job

    def terminate(self):
        self.terminated += 1
        self.queue.clear()


class Simulation:
    """A planner on a simulated clock, recording every message and event."""

    def __init__(self, automatic=True, killable=False, **values):
        self.parameters = PlannerParameters.from_values({"worker": "thread", **values})
        self.executor = (KillableExecutor if killable else ManualExecutor)(automatic)
        self.planner = Planner(self.parameters, PlanningWorker(lambda: self.executor))
        self.period = self.parameters.period
        self.step = 0
        self.messages, self.events, self.plans = [], [], []
        self.plan_arrivals = []     # clock time each plan was taken
        self.feedback = None        # callable(now, last message) -> positions, or None

    @property
    def now(self):
        return self.step * self.period     # no accumulated rounding over long runs

    def tick(self):
        self.step += 1
        if self.feedback is not None and self.messages:
            self.planner.feedback(JOINTS, self.feedback(self.now, self.messages[-1]), self.now)
        if self.executor.automatic:
            self.executor.run()
        self.messages += self.planner.tick(self.now)
        self.collect()

    def collect(self):
        self.events += self.planner.take_events()
        plans = self.planner.take_plans()
        self.plans += plans
        self.plan_arrivals += [self.now] * len(plans)

    def run(self, seconds):
        for _ in range(int(round(seconds / self.period))):
            self.tick()

    def run_until_idle(self, limit=60.0):
        for _ in range(int(limit / self.period)):
            self.tick()
            if not self.planner._timeline.is_moving(self.now) and not self.planner._worker.busy:
                return
        raise AssertionError("still moving")

    def submit(self, positions, joint_names=JOINTS, **point_fields):
        request_id = self.planner.submit(
            RequestData(joint_names, [PointData(p, **point_fields) for p in positions]),
            self.now)
        self.collect()
        return request_id

    def outcomes(self, request_id):
        return [e.outcome for e in self.events if e.request_id == request_id]

    def event(self, request_id, outcome):
        return next(e for e in self.events if e.request_id == request_id
                    and e.outcome is outcome)

    def stream(self):
        """(K,) times and (3, K, J) values of the first point of every message."""
        times = np.array([m.stamp + m.time_from_start[0] for m in self.messages])
        values = np.stack([np.array([getattr(m, name)[0] for m in self.messages])
                           for name in ("positions", "velocities", "accelerations")])
        return times, values


def assert_each_request_ends_once(simulation):
    """Every received request has exactly one final outcome, and nothing after it."""
    ids = {e.request_id for e in simulation.events}
    for request_id in ids:
        outcomes = simulation.outcomes(request_id)
        assert sum(o in FINAL for o in outcomes) == 1, (request_id, outcomes)
        assert outcomes[-1] in FINAL, (request_id, outcomes)


def jerk_steps(times, accelerations):
    """|change| of the finite-difference jerk between consecutive sample intervals, (K-2, J).

    A C3 stream changes its jerk by at most |snap|·dt per step; a jerk discontinuity of
    size ΔJ shows as a step of ~ΔJ however small dt is.
    """
    jerk = np.diff(accelerations, axis=0) / np.diff(times)[:, None]
    return np.abs(np.diff(jerk, axis=0))


def one_sided(times, values, t, side, samples=8):
    """(4, J) position, velocity, acceleration and jerk at t from polynomial fits of the
    stream samples strictly before (side -1) or from (side 1) t."""
    chosen = np.flatnonzero(times < t if side < 0 else times >= t)
    chosen = chosen[-samples:] if side < 0 else chosen[:samples]
    offsets = times[chosen] - t
    state = []
    for order, degree in ((0, 5), (1, 4), (2, 3)):
        fits = [np.polynomial.Polynomial.fit(offsets, column, degree)
                for column in values[order][chosen].T]
        state.append([fit(0.0) for fit in fits])
        if order == 2:
            state.append([fit.deriv()(0.0) for fit in fits])
    return np.array(state)


def assert_stream_within_limits(simulation, times, values):
    limits = simulation.parameters.limit_table
    dt = np.diff(times)[:, None]
    slack = 1 + 1e-9
    assert np.all(np.abs(values[1]) <= limits[0] * slack)
    assert np.all(np.abs(values[2]) <= limits[1] * slack)
    assert np.all(np.abs(np.diff(values[2], axis=0)) <= limits[2] * dt * slack)


def test_a_request_from_idle_without_feedback_runs_to_rest():
    simulation = Simulation()
    request_id = simulation.submit(PATH)
    simulation.run_until_idle()
    assert simulation.outcomes(request_id) == [Outcome.PLANNED, Outcome.COMPLETED]
    planned = simulation.event(request_id, Outcome.PLANNED)
    assert planned.level is Level.WARN and "request's first point" in planned.reason
    assert planned.values["start"] == "request" and planned.values["method"] == "5455"
    assert planned.values["status"] in ("optimal", "not_converged")     # the text, not the Enum
    times, values = simulation.stream()
    assert np.allclose(values[0, 0], PATH[0], atol=1e-6)
    final = simulation.messages[-1]
    assert np.allclose(final.positions, PATH[-1], atol=1e-12)
    assert np.all(final.velocities == 0) and np.all(final.accelerations == 0)
    # the whole plan went out once, and passes through the via points
    (plan,) = simulation.plans
    assert np.allclose(plan.positions[0], PATH[0]) and np.allclose(plan.positions[-1], PATH[-1])
    assert_stream_within_limits(simulation, times, values)
    assert_each_request_ends_once(simulation)


def refuse_moving_starts(monkeypatch):
    """Make the optimizer find no timing from a moving start (what it often answers)."""
    from traj5455_ros.runtime import job as job_module
    real = job_module.plan_min_time

    def plan_min_time(positions, limits, method, start, end, cost, **options):
        if np.any(start.derivatives(len(JOINTS), "start")):
            raise InfeasibleError("limits: no timing (test double)")
        return real(positions, limits, method, start, end, cost, **options)

    monkeypatch.setattr(job_module, "plan_min_time", plan_min_time)


@pytest.mark.parametrize("splice_kind", [DIRECT, VIA_STOP])
def test_a_request_during_a_motion_is_spliced_jerk_continuously_on_the_stream(splice_kind,
                                                                             monkeypatch):
    if splice_kind == VIA_STOP:
        refuse_moving_starts(monkeypatch)
    simulation = Simulation(publish_rate=500.0)
    first = simulation.submit(PATH)
    simulation.run(1.5)
    second = simulation.submit(ONWARD)
    simulation.run_until_idle()
    assert simulation.outcomes(first) == [Outcome.PLANNED, Outcome.SUPERSEDED]
    assert simulation.outcomes(second) == [Outcome.PLANNED, Outcome.COMPLETED]
    planned = simulation.event(second, Outcome.PLANNED)
    assert planned.values["start"] == "running plan"
    assert planned.values["splice"] == splice_kind
    splice = float(planned.values["start_time"])
    times, values = simulation.stream()
    assert times[0] < splice - 0.1 and times[-1] > splice + 0.1
    assert_stream_within_limits(simulation, times, values)
    # each side of the splice is polynomial (acceleration a cubic within a piece): fits
    # of the samples on either side meet at the splice time with the same derivatives
    limits = simulation.parameters.limit_table
    left, right = (one_sided(times, values, splice, side) for side in (-1, 1))
    assert np.allclose(left[0], right[0], rtol=0, atol=1e-9)                    # position
    assert np.allclose(left[1], right[1], rtol=0, atol=1e-7)                    # velocity
    assert np.allclose(left[2], right[2], rtol=0, atol=1e-6)                    # acceleration
    assert np.allclose(left[3], right[3], rtol=0, atol=1e-3 * limits[2].min())  # jerk
    # the same check flags a jerk step of 1 % of the jerk limit at the splice
    stepped = values.copy()
    later = times >= splice
    stepped[2, later] += 0.01 * limits[2].min() * (times[later] - splice)[:, None]
    left, right = (one_sided(times, stepped, splice, side) for side in (-1, 1))
    assert np.abs(left[3] - right[3]).max() > 5e-3 * limits[2].min()
    assert_each_request_ends_once(simulation)


@pytest.mark.parametrize("method", REST_ONLY_METHODS)
def test_a_method_without_start_jerk_plans_from_rest_and_rejects_a_splice(method):
    reference, simulation = Simulation(method=method), Simulation(method=method)
    for s in (reference, simulation):
        first = s.submit(PATH)
        s.run(1.0)
    during = simulation.submit(ONWARD)
    for s in (reference, simulation):
        s.run_until_idle()
    assert simulation.outcomes(first) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert simulation.event(first, Outcome.PLANNED).values["method"] == method
    assert simulation.outcomes(during) == [Outcome.REJECTED]
    reason = simulation.event(during, Outcome.REJECTED).reason
    assert reason.startswith(f"method: {method} cannot start from a running motion")
    # the running motion went on as if the request had never come
    assert len(simulation.messages) == len(reference.messages)
    for ours, theirs in zip(simulation.messages, reference.messages):
        assert np.array_equal(ours.positions, theirs.positions)
    # at rest again, the same request is planned (from the last command) and runs
    again = simulation.submit(ONWARD)
    simulation.run_until_idle()
    assert simulation.outcomes(again) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert np.allclose(simulation.messages[-1].positions[0], ONWARD[-1], atol=1e-12)
    assert_each_request_ends_once(simulation)


def test_newest_request_wins_while_one_is_being_planned():
    simulation = Simulation(automatic=False)
    a = simulation.submit(PATH)             # starts planning
    b = simulation.submit(PATH[::-1])       # waits
    c = simulation.submit(DETOUR)           # replaces b, which never gets planned
    assert simulation.outcomes(b) == [Outcome.SUPERSEDED]
    assert "before it was planned" in simulation.event(b, Outcome.SUPERSEDED).reason
    simulation.executor.run()               # a's plan arrives, but c is newer
    simulation.tick()
    assert simulation.outcomes(a) == [Outcome.PLANNED, Outcome.SUPERSEDED]
    simulation.executor.automatic = True
    simulation.run_until_idle()
    assert simulation.outcomes(c) == [Outcome.PLANNED, Outcome.COMPLETED]
    times, values = simulation.stream()
    assert np.allclose(values[0, -1], DETOUR[-1], atol=1e-12)
    assert_each_request_ends_once(simulation)


def test_cancel_stops_smoothly_within_limits_and_cancels_what_waits():
    simulation = Simulation(publish_rate=500.0)
    request_id = simulation.submit(PATH)
    simulation.run(2.0)
    simulation.executor.automatic = False
    waiting = simulation.submit(DETOUR)
    message = simulation.planner.cancel(simulation.now)
    simulation.collect()
    assert "stopping" in message
    simulation.executor.automatic = True
    simulation.run_until_idle()
    assert simulation.outcomes(request_id) == [Outcome.PLANNED, Outcome.CANCELLED]
    assert simulation.outcomes(waiting) == [Outcome.CANCELLED]
    times, values = simulation.stream()
    assert_stream_within_limits(simulation, times, values)
    steps = jerk_steps(times, values[2])
    assert steps.max() < 0.05 * simulation.parameters.limit_table[2].min()
    final = simulation.messages[-1]
    assert np.all(final.velocities == 0) and np.all(final.accelerations == 0)
    assert not np.allclose(final.positions[0], PATH[-1])        # stopped on the way
    assert simulation.planner.cancel(simulation.now) == "nothing was moving"
    assert_each_request_ends_once(simulation)


def test_a_cancel_after_slow_plans_stops_within_its_own_search_lead():
    # the splice lead follows planning times (seconds after a long plan); a stop waits
    # only for its own search, so a cancel early in a motion still stops it on the way
    simulation = Simulation(publish_rate=500.0)
    request_id = simulation.submit(PATH)
    simulation.run(0.3)
    simulation.planner._lead.record(30.0)          # as after a 30 s plan
    message = simulation.planner.cancel(simulation.now)
    simulation.collect()
    simulation.run_until_idle()
    assert simulation.outcomes(request_id) == [Outcome.PLANNED, Outcome.CANCELLED]
    at_rest_in = float(message.rpartition("at rest in ")[2].split()[0])
    limits = simulation.parameters.limit_table
    # from anywhere below the velocity limit, a stop within the limits takes at most
    # v/a + a/j (the trapezoidal bound); the search lead adds a few periods
    assert at_rest_in < float(np.max(limits[0] / limits[1] + limits[1] / limits[2])) + 0.1
    times, values = simulation.stream()
    assert_stream_within_limits(simulation, times, values)
    assert not np.allclose(simulation.messages[-1].positions[0], PATH[-1])


def test_a_motion_that_completes_while_its_stop_is_searched_is_not_said_to_stop():
    simulation = Simulation(publish_rate=500.0)
    request_id = simulation.submit(PATH)
    simulation.run(0.5)
    search = simulation.planner._first_stop

    def stalled_search(timeline, earliest):     # the machine stalls it past the end
        found = search(timeline, earliest)
        simulation.run_until_idle()
        return found

    simulation.planner._first_stop = stalled_search
    message = simulation.planner.cancel(simulation.now)
    simulation.collect()
    assert message.startswith("nothing was moving"), message
    assert simulation.outcomes(request_id) == [Outcome.PLANNED, Outcome.COMPLETED]
    simulation.run(0.1)
    final = simulation.messages[-1]
    assert np.allclose(final.positions[0], PATH[-1], atol=1e-12)
    assert np.all(final.velocities == 0)
    assert_each_request_ends_once(simulation)


def test_a_newer_request_stops_the_running_plan_once_the_spare_is_ready():
    simulation = Simulation(automatic=False, killable=True)
    simulation.executor.ready = False       # the spare process is still starting
    first = simulation.submit(PATH)
    second = simulation.submit(DETOUR)
    simulation.tick()
    assert simulation.outcomes(first) == [] and simulation.executor.terminated == 0
    simulation.executor.ready = True
    simulation.tick()
    assert simulation.outcomes(first) == [Outcome.SUPERSEDED]
    assert simulation.event(first, Outcome.SUPERSEDED).reason == \
        "a newer request arrived while it was planned"
    assert simulation.executor.terminated == 1
    simulation.executor.automatic = True
    simulation.run_until_idle()
    assert simulation.outcomes(second) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert_each_request_ends_once(simulation)


NAN = float("nan")
BAD = [
    ({"positions": [[0.1, NAN, 0.0], [0.2, 0.2, 0.2]]}, "points[0].positions"),
    ({"positions": [[0.1, 0.1]], "joint_names": ("x", "y")}, "joint_names"),
    ({"positions": [[0.1, 0.1, 0.1], [0.2, 0.2, 0.2]], "joint_names": ("x", "q", "z")},
     "unknown joint 'q'"),
    ({"positions": []}, "points: empty"),
    ({"positions": [[0.1, 0.1, 0.1], [0.4, 0.4, 0.4]], "time_from_start": 0.01},
     "points[1].time_from_start"),
]


@pytest.mark.parametrize("request_fields, words", BAD)
def test_bad_requests_are_rejected_and_leave_the_motion_alone(request_fields, words):
    reference, simulation = Simulation(), Simulation()
    for s in (reference, simulation):
        s.submit(PATH)
        s.run(1.0)
    request_id = simulation.submit(**request_fields)
    for s in (reference, simulation):
        s.run_until_idle()
    assert simulation.outcomes(request_id) == [Outcome.REJECTED]
    rejected = simulation.event(request_id, Outcome.REJECTED)
    assert words in rejected.reason and rejected.level is Level.ERROR
    assert len(simulation.messages) == len(reference.messages)
    for ours, theirs in zip(simulation.messages, reference.messages):
        assert np.array_equal(ours.positions, theirs.positions)
    assert_each_request_ends_once(simulation)


def test_a_user_timing_within_the_limits_runs_as_given():
    simulation = Simulation()
    request_id = simulation.planner.submit(RequestData(JOINTS, [
        PointData(p, time_from_start=t) for p, t in zip(PATH, [0.0, 2.0, 4.0, 6.0, 8.0, 10.0])]),
        simulation.now)
    simulation.run_until_idle()
    assert simulation.outcomes(request_id) == [Outcome.PLANNED, Outcome.COMPLETED]
    planned = simulation.event(request_id, Outcome.PLANNED)
    assert planned.values["status"] == "user timing" and planned.values["iterations"] == "0"
    assert float(planned.values["total_time"]) == pytest.approx(10.0)


def test_a_user_timing_beyond_the_limits_is_rejected_after_planning_and_changes_nothing():
    simulation = Simulation()
    simulation.submit(PATH)
    simulation.run(1.0)
    times = [0.0, 0.05, 0.1]
    request_id = simulation.planner.submit(RequestData(JOINTS, [
        PointData(p, time_from_start=t) for p, t in zip(DETOUR, times)]), simulation.now)
    simulation.run_until_idle()
    reason = simulation.event(request_id, Outcome.REJECTED).reason
    # its first point is far from the running plan and its first time is 0
    assert "points[0].time_from_start" in reason
    request_id = simulation.planner.submit(RequestData(JOINTS, [
        PointData(p, time_from_start=t) for p, t in zip(DETOUR, [0.1, 0.15, 0.2])]),
        simulation.now)
    simulation.run_until_idle()
    reason = simulation.event(request_id, Outcome.REJECTED).reason
    assert "time_from_start" in reason and "beyond max_" in reason
    assert np.allclose(simulation.messages[-1].positions[0], PATH[-1], atol=1e-12)
    assert_each_request_ends_once(simulation)


def test_fresh_feedback_sets_the_idle_start_and_its_absence_is_reported():
    simulation = Simulation()
    measured = np.array([0.02, -0.01, 0.0])
    simulation.planner.feedback(JOINTS, measured, simulation.now)
    first = simulation.submit(PATH)
    simulation.run_until_idle()
    planned = simulation.event(first, Outcome.PLANNED)
    assert planned.values["start"] == "measured" and planned.level is Level.OK
    assert np.allclose(simulation.plans[-1].positions[0], measured)     # prepended
    # no feedback since: the next motion starts where the last one was commanded to
    simulation.run(1.0)
    second = simulation.submit(DETOUR)
    simulation.run_until_idle()
    planned = simulation.event(second, Outcome.PLANNED)
    assert planned.values["start"] == "last command" and planned.level is Level.WARN
    assert "no feedback within feedback_timeout" in planned.reason
    assert np.allclose(simulation.plans[-1].positions[0], PATH[-1], atol=1e-12)
    status = simulation.planner.status(simulation.now)
    assert status.level is Level.WARN and status.message == "idle"
    assert_each_request_ends_once(simulation)


def reach(limits, tau):
    """(J,) the farthest a robot at rest can be commanded to go in tau s within the limits."""
    velocity, acceleration, jerk = limits
    return np.minimum.reduce([velocity * tau, acceleration * tau ** 2 / 2, jerk * tau ** 3 / 6])


def messages_after(simulation, t):
    """The stream messages made at or after clock time t (a tick's time, on the grid)."""
    return [m for m in simulation.messages if m.stamp >= t - 1e-9]


def test_a_robot_that_ignores_commands_is_held_where_it_is_after_the_abort():
    # closed loop in simulated time: the robot stays at the start whatever it is sent
    simulation = Simulation(publish_rate=500.0)
    simulation.planner.feedback(JOINTS, PATH[0], simulation.now)
    request_id = simulation.submit(PATH)
    simulation.feedback = lambda now, message: PATH[0]
    simulation.run_until_idle()
    aborted = simulation.event(request_id, Outcome.ABORTED)
    assert "tracking error" in aborted.reason
    abort_time = aborted.time
    after = messages_after(simulation, abort_time)
    assert after
    limits = simulation.parameters.limit_table
    for message in after:
        for offset, position in zip(message.time_from_start, message.positions):
            tau = message.stamp + offset - abort_time
            assert np.all(np.abs(position - PATH[0]) <= reach(limits, tau) + 1e-12)
    final = simulation.messages[-1]
    assert np.allclose(final.positions[-1], PATH[0], atol=1e-12)
    assert np.all(final.velocities == 0) and np.all(final.accelerations == 0)
    # the plan itself had gone on well past the tracking bound: a stop from the plan's
    # state would have come to rest that far from the robot
    before = [m for m in simulation.messages if m not in after]
    assert np.abs(before[-1].positions[1] - PATH[0]).max() > \
        simulation.parameters.max_tracking_error
    assert_each_request_ends_once(simulation)


def test_a_lagging_robot_is_stopped_from_its_measured_state_within_the_limits():
    simulation = Simulation(publish_rate=500.0, max_tracking_error=0.01)
    request_id = simulation.submit(PATH)
    measured = {}

    def lagging(now, message):      # the robot falls behind, more and more
        measured[now] = message.positions[0] - 0.004 * now
        return measured[now]

    simulation.feedback = lagging
    simulation.run(1.0)
    waiting = simulation.submit(DETOUR)
    simulation.executor.automatic = False
    simulation.run_until_idle()
    aborted = simulation.event(request_id, Outcome.ABORTED)
    assert "tracking error" in aborted.reason and aborted.level is Level.ERROR
    assert simulation.outcomes(waiting)[-1] in (Outcome.CANCELLED,)
    after = messages_after(simulation, aborted.time)
    times = np.array([m.stamp + m.time_from_start[0] for m in after])
    values = np.stack([np.array([getattr(m, name)[0] for m in after])
                       for name in ("positions", "velocities", "accelerations")])
    # it starts where the robot is, moving as it moves, and stops within the limits
    robot = measured[aborted.time]
    limits = simulation.parameters.limit_table
    tau = times[0] - aborted.time
    assert np.all(np.abs(values[0, 0] - robot) <= limits[0] * tau * (1 + 1e-9))
    assert_stream_within_limits(simulation, times, values)
    assert jerk_steps(times, values[2]).max() < 0.05 * limits[2].min()
    assert np.all(simulation.messages[-1].velocities == 0)
    assert_each_request_ends_once(simulation)


def test_a_plan_later_than_its_splice_is_replanned_and_finally_rejected():
    simulation = Simulation(automatic=False)
    simulation.submit(PATH)
    simulation.executor.run()
    simulation.run(0.5)
    late = simulation.submit(DETOUR)
    for attempt in range(MAX_ATTEMPTS):
        (_, _, (job,), _), = simulation.executor.queue
        assert job.attempt == attempt and job.start_source == "running plan"
        simulation.run(job.start_time - simulation.now + 0.05)   # the plan comes too late
        assert simulation.outcomes(late) == []
        simulation.executor.run()
        simulation.tick()
    assert simulation.outcomes(late) == [Outcome.REJECTED]
    assert "outlasted the splice lead" in simulation.event(late, Outcome.REJECTED).reason
    simulation.executor.automatic = True
    simulation.run_until_idle()
    assert_each_request_ends_once(simulation)


def test_a_plan_that_outlasted_its_lead_is_retried_with_a_lead_from_its_compute_time():
    """A splice that turns back can cost 20x a plan from rest (0.9 s after 0.04 s, issue
    15's pick and place): the retry's lead follows that compute time, and is not doubled
    on top of it, so the new motion still takes over the running one."""
    simulation = Simulation(automatic=False)
    simulation.submit(PATH)
    simulation.executor.run()
    simulation.run(0.5)
    end = simulation.planner._timeline.end_time
    late = simulation.submit(DETOUR)
    (future, fn, args, kwargs), = simulation.executor.queue
    simulation.executor.queue.clear()
    job = args[0]
    simulation.run(job.start_time - simulation.now + 0.05)       # it comes too late
    compute = 0.5
    future.set_running_or_notify_cancel()
    future.set_result(replace(fn(*args, **kwargs), compute_seconds=compute))
    simulation.tick()
    (_, _, (retry,), _), = simulation.executor.queue
    lead = retry.start_time - simulation.now
    assert retry.attempt == 1 and retry.start_source == "running plan"
    assert 2 * compute <= lead <= 2 * compute + 0.2 < end - simulation.now
    simulation.executor.automatic = True
    simulation.run_until_idle()
    assert simulation.outcomes(late) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert Outcome.SUPERSEDED in simulation.outcomes(late - 1)
    assert_each_request_ends_once(simulation)


def test_a_moving_end_state_is_brought_to_rest_and_completes():
    simulation = Simulation()
    request_id = simulation.planner.submit(RequestData(JOINTS, [
        PointData(PATH[0]), PointData(PATH[2]),
        PointData(PATH[3], velocities=[0.1, 0.05, 0.0])]), simulation.now)
    simulation.run_until_idle()
    assert simulation.outcomes(request_id) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert np.all(simulation.messages[-1].velocities == 0)
    times, values = simulation.stream()
    assert_stream_within_limits(simulation, times, values)


def test_via_points_parameter_and_window_size():
    rows = np.array(PATH[:4]).ravel().tolist()
    simulation = Simulation(via_points=rows, window_size=3)
    request_id = simulation.planner.plan_via_points(simulation.now)
    simulation.run_until_idle()
    assert simulation.outcomes(request_id) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert all(m.positions.shape == (4, 3) for m in simulation.messages)  # stamp + 3 ahead
    assert np.allclose(simulation.messages[0].time_from_start, [0.0, 0.01, 0.02, 0.03])
    empty = Simulation()
    request_id = empty.planner.plan_via_points(empty.now)
    empty.collect()
    assert "via_points: empty" in empty.event(request_id, Outcome.REJECTED).reason


@pytest.mark.parametrize("points, words", [
    # within the limits one by one, but the velocity must overshoot: 0.2 + 2²/(2·2.4) > 0.225
    ([PointData(PATH[0], velocities=[0.2, 0, 0], accelerations=[2.0, 0, 0]),
      PointData(PATH[3])], "start"),
    ([PointData(PATH[0])], "nothing to move"),    # one point, and the robot is there
])
def test_idle_requests_that_cannot_start_are_rejected(points, words):
    simulation = Simulation()
    simulation.planner.submit(RequestData(JOINTS, points), simulation.now)
    simulation.run(0.1)
    (event,) = simulation.events
    assert event.outcome is Outcome.REJECTED and words in event.reason
    assert simulation.messages == []


def test_a_cancel_during_planning_stops_the_computation_and_says_so():
    simulation = Simulation(automatic=False, killable=True)
    request_id = simulation.submit(PATH)
    message = simulation.planner.cancel(simulation.now)
    simulation.collect()
    assert message == ("cancelled request 1 before it was planned (its planning stopped); "
                       "nothing was moving")
    assert simulation.executor.terminated == 1 and simulation.executor.queue == []
    assert simulation.outcomes(request_id) == [Outcome.CANCELLED]
    # a thread cannot be stopped: the answer says so
    thread = Simulation(automatic=False)
    thread.submit(PATH)
    assert thread.planner.cancel(thread.now).endswith("(its planning finishes unused); "
                                                      "nothing was moving")
    # the worker is free for the next request at once
    after = simulation.submit(DETOUR)
    assert len(simulation.executor.queue) == 1
    simulation.executor.automatic = True
    simulation.run_until_idle()
    assert simulation.outcomes(after) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert_each_request_ends_once(simulation)


@pytest.mark.parametrize("killable", [True, False])
def test_requests_behind_a_long_plan_all_get_an_outcome(killable):
    simulation = Simulation(automatic=False, killable=killable)
    long = simulation.submit(PATH)          # its plan does not finish while the others come
    later = []
    for positions in (DETOUR, ONWARD, PATH[::-1], DETOUR[::-1], ONWARD):
        later.append(simulation.submit(positions))
        simulation.tick()
    if killable:
        # each newer request stopped the running plan and took its place
        assert simulation.executor.terminated == 5
        assert simulation.outcomes(long) == [Outcome.SUPERSEDED]
    for request_id in later[:-1]:
        assert simulation.outcomes(request_id) == [Outcome.SUPERSEDED]
    simulation.executor.automatic = True
    simulation.run_until_idle()
    if not killable:
        assert simulation.outcomes(long) == [Outcome.PLANNED, Outcome.SUPERSEDED]
    assert simulation.outcomes(later[-1]) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert np.allclose(simulation.messages[-1].positions[-1], ONWARD[-1], atol=1e-12)
    assert_each_request_ends_once(simulation)


def test_a_plan_beyond_max_compute_time_is_abandoned_and_rejected():
    simulation = Simulation(automatic=False, killable=True, max_compute_time=0.5)
    slow = simulation.submit(PATH)
    simulation.run(0.5)
    assert simulation.outcomes(slow) == []
    simulation.run(0.02)
    rejected = simulation.event(slow, Outcome.REJECTED)
    assert rejected.reason.startswith("max_compute_time: still planning after 0.5 s; abandoned")
    assert simulation.executor.terminated == 1
    quick = simulation.submit(DETOUR)
    assert len(simulation.executor.queue) == 1      # started at once
    simulation.executor.automatic = True
    simulation.run_until_idle()
    assert simulation.outcomes(quick) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert_each_request_ends_once(simulation)


def test_close_stops_a_running_plan():
    simulation = Simulation(automatic=False, killable=True)
    simulation.submit(PATH)
    simulation.planner.close()
    assert simulation.executor.terminated == 1
