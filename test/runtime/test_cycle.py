"""The repetitive task through the planner runtime, in simulated time."""

from dataclasses import replace

import numpy as np
import pytest

from test_planner import (PATH, Simulation, assert_each_request_ends_once,
                          assert_stream_within_limits, jerk_steps)
from traj5455_ros.core.repetitive import plan_repetitive
from traj5455_ros.cases.case_file import load_case_file
from traj5455_ros.cases.case_request import case_cycle
from traj5455_ros.simulation.case_simulation import simulate_case
from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.share import config_file

CASE = load_case_file(config_file("repetitive.yaml"))


def cycle_parameters(repetitions):
    return {"cycle_speed_up": CASE.speed_up.ravel().tolist(),
            "cycle_points": CASE.cycle.ravel().tolist(),
            "cycle_slow_down": CASE.slow_down.ravel().tolist(),
            "cycle_repetitions": repetitions, "publish_rate": 250.0}


def smooth(simulation, times, values):
    assert_stream_within_limits(simulation, times, values)
    assert jerk_steps(times, values[2]).max() < 0.05 * simulation.parameters.limit_table[2].min()


def test_a_task_by_parameters_runs_every_cycle_jerk_continuously_and_reports_each():
    repetitions = 4
    simulation = Simulation(**cycle_parameters(repetitions))
    request_id = simulation.planner.run_cycle(simulation.now)
    simulation.run_until_idle(limit=120.0)
    outcomes = simulation.outcomes(request_id)
    assert outcomes == [Outcome.PLANNED] + [Outcome.CYCLE] * repetitions + [Outcome.COMPLETED]
    reference = plan_repetitive(CASE.speed_up, CASE.cycle, CASE.slow_down, repetitions,
                                CASE.limits, "5455")
    cycles = [e for e in simulation.events if e.outcome is Outcome.CYCLE]
    assert [int(e.values["cycle"]) for e in cycles] == list(range(1, repetitions + 1))
    for event in cycles:
        assert float(event.values["cycle_time"]) == pytest.approx(reference.cycle.total_time,
                                                                 rel=1e-6)
    times, values = simulation.stream()
    # the stream is the core's whole task, sample by sample
    start = float(simulation.event(request_id, Outcome.PLANNED).values["start_time"])
    expected = reference.trajectory.evaluate(np.minimum(times - start, reference.total_time), 0)
    assert np.allclose(values[0], expected, atol=1e-9)
    assert times[-1] - start == pytest.approx(reference.total_time, abs=simulation.period)
    smooth(simulation, times, values)
    assert_each_request_ends_once(simulation)


def test_an_endless_task_runs_until_cancelled_then_slows_down_from_the_next_junction():
    simulation = Simulation(**cycle_parameters(0))
    request_id = simulation.planner.run_cycle(simulation.now)
    simulation.run(1.0)
    planned = simulation.event(request_id, Outcome.PLANNED)
    cycle_time = float(planned.values["cycle_time"])
    simulation.run(5 * cycle_time + 0.3 * cycle_time)       # well past CYCLES_AHEAD cycles
    assert len([e for e in simulation.events if e.outcome is Outcome.CYCLE]) >= 4
    cancel_time = simulation.now
    message = simulation.planner.cancel(cancel_time)
    assert message.startswith("slowing down from the next junction")
    simulation.run_until_idle(limit=120.0)
    outcomes = simulation.outcomes(request_id)
    assert outcomes[-1] is Outcome.CANCELLED and Outcome.COMPLETED not in outcomes
    times, values = simulation.stream()
    assert np.allclose(values[0, -1], CASE.slow_down[-1], atol=1e-9)     # home, at rest
    smooth(simulation, times, values)
    at_rest = float(simulation.event(request_id, Outcome.CANCELLED).values["at_rest_time"])
    assert at_rest == pytest.approx(times[-1], abs=simulation.period)
    # the slow-down began at the first cycle junction after the cancel
    reference = plan_repetitive(CASE.speed_up, CASE.cycle, CASE.slow_down, 1, CASE.limits)
    start = float(planned.values["start_time"])
    junction = at_rest - reference.slow_down.total_time
    cycles_done = (junction - start - reference.speed_up.total_time) / \
        reference.cycle.total_time
    assert cycles_done == pytest.approx(round(cycles_done), abs=1e-6)
    assert 0 < junction - cancel_time <= cycle_time
    # cycles reported before the cancel, and the cancel says how many ran in all
    reported = [e for e in simulation.events if e.outcome is Outcome.CYCLE]
    assert [int(e.values["cycle"]) for e in reported] == list(range(1, len(reported) + 1))
    assert all(e.time <= cancel_time for e in reported)
    assert int(simulation.event(request_id, Outcome.CANCELLED).values["cycles"]) \
        == round(cycles_done)
    assert_each_request_ends_once(simulation)


def test_a_cancel_in_the_speed_up_slows_down_from_the_cycle_start():
    simulation = Simulation(**cycle_parameters(3))
    request_id = simulation.planner.run_cycle(simulation.now)
    simulation.run(0.2)
    assert simulation.planner.cancel(simulation.now).startswith("slowing down")
    simulation.run_until_idle()
    assert simulation.outcomes(request_id) == [Outcome.PLANNED, Outcome.CANCELLED]
    times, values = simulation.stream()
    assert np.allclose(values[0, -1], CASE.slow_down[-1], atol=1e-9)
    smooth(simulation, times, values)


def test_a_request_during_the_task_supersedes_it_on_the_same_queue():
    simulation = Simulation(**cycle_parameters(0))
    task = simulation.planner.run_cycle(simulation.now)
    simulation.run(4.0)
    request = simulation.submit([PATH[3]])
    simulation.run_until_idle()
    assert simulation.outcomes(task)[-1] is Outcome.SUPERSEDED
    assert simulation.outcomes(request)[-1] is Outcome.COMPLETED
    times, values = simulation.stream()
    smooth(simulation, times, values)
    assert_each_request_ends_once(simulation)


@pytest.mark.parametrize("values, words", [
    ({"cycle_points": []}, "cycle_points: needs at least 2 via points"),
    ({"cycle_slow_down": [0.0, 0.0, 0.15, 0.0, 0.0, 0.0]}, "slow_down"),
])
def test_a_bad_task_is_rejected_naming_the_parameter(values, words):
    simulation = Simulation(**{**cycle_parameters(2), **values})
    request_id = simulation.planner.run_cycle(simulation.now)
    simulation.run(0.5)
    (event,) = [e for e in simulation.events if e.request_id == request_id]
    assert event.outcome is Outcome.REJECTED and words in event.reason


def test_a_task_during_a_motion_is_rejected_and_the_motion_goes_on():
    simulation = Simulation(**cycle_parameters(2))
    moving = simulation.submit(PATH)
    simulation.run(0.5)
    task = simulation.planner.run_cycle(simulation.now)
    simulation.collect()
    assert "starts from rest" in simulation.event(task, Outcome.REJECTED).reason
    simulation.run_until_idle()
    assert simulation.outcomes(moving)[-1] is Outcome.COMPLETED


def test_a_case_file_task_is_reordered_to_the_configured_joints():
    request = case_cycle(CASE, ("z", "x", "y"))
    assert np.array_equal(request.cycle, CASE.cycle[:, [2, 0, 1]])
    assert request.repetitions == CASE.repetitions


def test_the_closed_loop_harness_runs_the_task_on_the_gantry():
    task = replace(CASE, repetitions=2)
    run = simulate_case(task, "5455")
    assert run.outcome is Outcome.COMPLETED
    assert [e.outcome for e in run.events].count(Outcome.CYCLE) == 2
    planned = plan_repetitive(task.speed_up, task.cycle, task.slow_down, 2, task.limits)
    # the published plans, splices applied, are the core's task
    assert run.end_time - run.start_time == pytest.approx(planned.total_time, abs=0.011)
    expected = planned.trajectory.evaluate(run.plan_times - run.start_time, 0)
    assert np.allclose(run.plan_positions, expected, atol=1e-9)
    assert np.allclose(run.positions[-1], task.slow_down[-1], atol=1e-3)


def test_a_cancel_in_the_slow_down_is_the_smooth_stop():
    simulation = Simulation(**cycle_parameters(1))
    request_id = simulation.planner.run_cycle(simulation.now)
    simulation.run(0.1)
    planned = simulation.event(request_id, Outcome.PLANNED)
    slow_down_start = float(planned.values["start_time"]) + \
        float(planned.values["total_time"]) - 1.0      # the slow-down lasts longer than 1 s
    simulation.run(slow_down_start - simulation.now)
    assert simulation.planner.cancel(simulation.now).startswith("stopping")
    simulation.run_until_idle()
    assert simulation.outcomes(request_id)[-1] is Outcome.CANCELLED
    times, values = simulation.stream()
    smooth(simulation, times, values)
    assert not np.allclose(values[0, -1], CASE.slow_down[-1], atol=1e-4)    # short of home
