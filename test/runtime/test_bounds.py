"""Requests the node cannot hold are refused with the bound, before any planning.

The well-formed extremes of issue 14 (a 1e12 m move, time_from_start.sec = 2**31-1, 5000
via points) are rejected on arrival, while a plan is running, without a job reaching the
worker. The duration's lower bound is checked against the optimizer's own minimum times.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from random_paths import millimetre_walks
from test_planner import PATH, Simulation, assert_each_request_ends_once
from traj5455_ros.core import Limits, plan_min_time
from traj5455_ros.runtime import job as job_module
from traj5455_ros.runtime.bounds import PlanBounds, minimum_duration
from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.runtime.request import PointData, RequestData
from traj5455_ros.runtime.splice import StartState, planning_job

JOINTS = ("x", "y", "z")
INT32_MAX = 2 ** 31 - 1


def points(rows, times=None):
    times = times or [0.0] * len(rows)
    return [PointData(row, time_from_start=t) for row, t in zip(rows, times)]


EXTREMES = [
    # (request points, parameter values, words of the reason)
    (points([[0, 0, 0], [1e12, 0, 0]]), {},
     "points: at max_velocity the via points take at least 4.444e+12 s, beyond max_duration "
     "600 s"),
    (points([[0, 0, 0], [0.1, 0, 0]], [0.0, float(INT32_MAX)]), {},
     "points[1].time_from_start: the given timing takes 2.147e+09 s, beyond max_duration"),
    (points([[-1e308, 0, 0], [1e308, 0, 0]]), {}, "take at least inf s, beyond max_duration"),
    (points([[0.001 * i, 0, 0] for i in range(5000)]), {},
     "points: 5000 via points, beyond max_via_points 1000"),
    (points([[0, 0, 0], [1e4, 0, 0]]), {"max_duration": 1e6},
     "would hold 4444446 points, beyond max_planned_trajectory_points 100000"),
    # malformed, during a long plan: rejected as fast (issue 14: 52.8 s behind a plan)
    (points([[0, float("nan"), 0], [0.1, 0, 0]]), {},
     "points[0].positions: must be finite (found NaN or inf)"),
    (points([[0, 0, 0], [0.1, 0, 0]], [0.0, 2000.0]), {"publish_rate": 1000.0,
                                                        "max_duration": 1e4},
     "at 1000 Hz would hold 2000002 points, beyond max_planned_trajectory_points"),
]


@pytest.mark.parametrize("request_points, values, words", EXTREMES)
def test_extreme_requests_are_rejected_on_arrival_during_a_plan(request_points, values,
                                                                words):
    simulation = Simulation(automatic=False, **values)
    running = simulation.submit(PATH)           # its plan never finishes here
    assert len(simulation.executor.queue) == 1
    request_id = simulation.planner.submit(RequestData(JOINTS, request_points),
                                           simulation.now)
    simulation.collect()                        # no tick, no plan finished: at once
    (event,) = [e for e in simulation.events if e.request_id == request_id]
    assert event.outcome is Outcome.REJECTED and words in event.reason
    assert "\n" not in event.reason
    assert len(simulation.executor.queue) == 1 and simulation.outcomes(running) == []
    simulation.executor.automatic = True
    simulation.run_until_idle()
    assert simulation.outcomes(running) == [Outcome.PLANNED, Outcome.COMPLETED]
    assert_each_request_ends_once(simulation)


def test_the_start_segment_counts_when_the_job_is_built():
    # the request alone is short; from where the robot is it is not
    simulation = Simulation(max_duration=5.0)
    simulation.planner.feedback(JOINTS, [100.0, 0.0, 0.0], simulation.now)
    request_id = simulation.submit(PATH[:2])
    simulation.run(0.05)
    reason = simulation.event(request_id, Outcome.REJECTED).reason
    assert reason.startswith("points: at max_velocity the via points take at least 444")
    assert "max_duration 5 s" in reason


def test_a_plan_longer_than_max_duration_is_rejected_before_it_is_sampled(monkeypatch):
    # PATH's lower bound is under 4 s, its minimum-time plan (5455) 4.9 s
    lower = minimum_duration(np.array(PATH), np.full(3, 0.225))
    simulation = Simulation(max_duration=4.0)
    sampled = []
    monkeypatch.setattr(job_module, "sample_motion",
                        lambda *args: sampled.append(args) or None)
    request_id = simulation.submit(PATH)
    simulation.run(0.05)
    reason = simulation.event(request_id, Outcome.REJECTED).reason
    assert lower < 4.0
    assert reason.startswith("points: the plan takes 4.9") and "beyond max_duration 4 s" in reason
    assert sampled == [] and simulation.messages == []


def test_running_out_of_memory_names_the_points(monkeypatch):
    def exhausted(job):
        raise MemoryError
    monkeypatch.setattr(job_module, "_plan_motion", exhausted)
    parameters = PlannerParameters.from_values({"worker": "thread"})
    start = StartState(0.0, np.vstack([np.zeros(3), np.zeros((3, 3))]), "request")
    simulation = Simulation()
    request = simulation.planner._validate(RequestData(JOINTS, points(PATH)), parameters)
    result = job_module.run_job(planning_job(1, request, start, parameters))
    assert result.error == ("points: planning 6 via points ran out of memory; send fewer "
                            "(max_via_points 1000)")


@settings(max_examples=15)
@given(millimetre_walks(2, (2, 6), 300), st.sampled_from(["5455", "5555"]))
def test_the_lower_bound_never_exceeds_the_minimum_time(positions, method):
    limits = Limits(velocity=np.array([0.225, 0.4]), acceleration=2.4, jerk=2.4)
    plan = plan_min_time(positions, limits, method)
    assert minimum_duration(positions, limits.velocity) <= plan.duration * (1 + 1e-9)
    # and the bound is not vacuous: a single move at full speed is never faster
    lone = np.abs(np.diff(positions, axis=0)) / limits.velocity
    assert minimum_duration(positions, limits.velocity) >= lone.max() * (1 - 1e-12)


@pytest.mark.parametrize("rate", [7.0, 100.0, 1000.0])
def test_the_sample_count_bounds_the_samples_the_worker_makes(rate):
    parameters = PlannerParameters.from_values({"worker": "thread", "publish_rate": rate})
    start = StartState(0.0, np.zeros((4, 3)), "request")
    simulation = Simulation()
    request = simulation.planner._validate(RequestData(JOINTS, points(PATH)), parameters)
    result = job_module.run_job(planning_job(1, request, start, parameters))
    count = PlanBounds.of(parameters).sample_count(result.motion.duration)
    assert len(result.samples.time_from_start) in (count - 1, count)


def test_a_thread_worker_is_stopped_by_the_optimizer_at_max_compute_time():
    # a thread cannot be killed: the optimizer itself abandons the plan at the deadline
    from traj5455_ros.runtime.planner import Planner
    from traj5455_ros.runtime.worker import PlanningWorker
    from traj5455_ros.simulation.closed_loop import InlineExecutor
    parameters = PlannerParameters.from_values({"worker": "thread", "max_compute_time": 0.001})
    planner = Planner(parameters, PlanningWorker(InlineExecutor))
    walk = np.cumsum(np.random.default_rng(0).uniform(-0.05, 0.05, (60, 3)), axis=0)
    request_id = planner.submit(RequestData(JOINTS, points(walk.tolist())), 0.0)
    planner.tick(0.01)
    (event,) = [e for e in planner.take_events() if e.request_id == request_id]
    assert event.outcome is Outcome.REJECTED
    assert event.reason.startswith("max_compute_time: planning took longer than 0.001 s")
    planner.close()
