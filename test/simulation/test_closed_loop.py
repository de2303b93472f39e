"""The planner runtime driving the simulated gantry in simulated time.

Independent references: the minimum-time plan straight from the core (``plan_min_time``),
the closed-form error envelope of the second-order servo once its command is constant,
the servo's steady lag behind a ramp (2ζ/ωn) less the average lead of the sampled stream
(half a publish period: each message's first point is one period ahead and is held for
one period), and the gantry's own rates.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from traj5455_ros.cases.case_file import load_case_file, parse_case
from traj5455_ros.cases.case_request import case_cycle, case_request
from traj5455_ros.common.parameter_schema import ParameterError
from traj5455_ros.core.timing import plan_min_time
from traj5455_ros.core.stop import plan_stop
from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.share import config_file
from traj5455_ros.simulation.case_simulation import case_setup, simulate_case
from traj5455_ros.simulation.closed_loop import SETTLE_TIME, ClosedLoopError, InlineExecutor, \
    run_closed_loop
from traj5455_ros.simulation.execution_metrics import execution_metrics
from traj5455_ros.simulation.gantry_parameters import GantryNodeParameters

CASES = ("pick_and_place", "circle")
METHODS = ("5455", "spl3j")
# floating point left in positions of order 1 after ~10^3 exact-discretization steps
ROUNDING = 1e-12


@pytest.fixture(scope="module")
def runs():
    """(case name, method) -> (case, setup, run), each simulated once for the module."""
    table = {}
    for name in CASES:
        case = load_case_file(config_file(f"{name}.yaml"))
        setup = case_setup(case)
        for method in METHODS:
            table[name, method] = case, setup, simulate_case(case, method, setup)
    return table


def servo(setup):
    gantry = setup.gantry
    return gantry.servo_bandwidth[0], gantry.servo_damping[0]


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("method", METHODS)
def test_the_motion_is_the_cores_minimum_time_plan_and_completes(runs, name, method):
    """The planner runs the core's plan; a plan that ends with a jerk (spl3j) gets the
    planner's stop appended (a fraction of a millisecond: the jerk step, made smooth)."""
    case, setup, run = runs[name, method]
    assert run.outcome is Outcome.COMPLETED, run.reason
    trajectory = plan_min_time(case.positions, case.limits, method).trajectory
    stop = plan_stop(trajectory.kinematics(trajectory.duration), setup.planner.limit_table)
    assert (stop is not None) == (method == "spl3j")
    expected = trajectory.duration + (stop.duration if stop is not None else 0.0)
    assert run.start_time == 0.0
    assert run.end_time - run.start_time == pytest.approx(expected, rel=1e-9)
    np.testing.assert_allclose(run.plan_positions[-1], case.positions[-1], atol=1e-12)
    assert run.times[-1] == pytest.approx(run.end_time + SETTLE_TIME, abs=2 * run.publish_period)


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("method", METHODS)
def test_after_the_last_command_the_error_decays_inside_the_servos_envelope(runs, name, method):
    """Constant command: e'' + 2ζωn e' + ωn² e = 0, so |e(τ)| ≤ e^{-ζωn τ}
    sqrt(e0² + ((ė0 + ζωn e0)/ωd)²) from the state (e0, ė0) when the command last changed."""
    case, setup, run = runs[name, method]
    target = case.positions[-1]
    np.testing.assert_allclose(run.commands[-1], target, atol=1e-12)
    changes = np.flatnonzero(np.any(np.diff(run.commands, axis=0) != 0, axis=1))
    last = changes[-1] + 1
    assert run.times[last] <= run.end_time + run.publish_period
    wn, zeta = servo(setup)
    sigma, wd = zeta * wn, wn * math.sqrt(1 - zeta ** 2)
    e0, de0 = run.positions[last] - target, run.velocities[last]
    tau = (run.times[last:] - run.times[last])[:, None]
    envelope = np.exp(-sigma * tau) * np.sqrt(e0 ** 2 + ((de0 + sigma * e0) / wd) ** 2)
    error = np.abs(run.positions[last:] - target)
    assert np.all(error <= envelope + ROUNDING)
    # and the final error is what that envelope allows after SETTLE_TIME: ~0
    assert execution_metrics(run, target).final_error <= envelope[-1].max() + ROUNDING


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("method", METHODS)
def test_tracking_error_is_the_servo_lag_at_peak_velocity(runs, name, method):
    case, setup, run = runs[name, method]
    wn, zeta = servo(setup)
    lag = 2 * zeta / wn - run.publish_period / 2
    expected = np.abs(run.plan_velocities).max() * lag
    measured = execution_metrics(run, case.positions[-1]).tracking_error
    # acceleration terms of the servo's error add a little where the plan accelerates
    assert expected * 0.97 <= measured <= expected * 1.03


@pytest.mark.parametrize("name", CASES)
def test_5455_leaves_much_less_residual_vibration_than_the_cubic_spline(runs, name):
    """The paper's claim, in this model: measured ratios 1/16 (pick & place) and 1/12
    (circle). The cubic spline's jerk steps, the last one at arrival, excite the 6 Hz
    end-effector mode; 5455 arrives with zero jerk."""
    case = runs[name, "5455"][0]
    residual = {method: execution_metrics(runs[name, method][2],
                                          case.positions[-1]).residual_vibration
                for method in METHODS}
    assert residual["5455"] < 0.25 * residual["spl3j"]


def test_the_configured_rates_drive_the_loop():
    """Stream at 50 Hz, gantry at 400 Hz: samples every 2.5 ms, commands change only on
    the 20 ms tick grid, and the lag follows the slower stream's half period."""
    case = load_case_file(config_file("pick_and_place.yaml"))
    setup = case_setup(case, {"publish_rate": 50.0}, {"state_rate": 400.0})
    run = simulate_case(case, "5455", setup)
    assert run.outcome is Outcome.COMPLETED
    np.testing.assert_allclose(np.diff(run.times), 0.0025, rtol=1e-9)
    changed = np.flatnonzero(np.any(np.diff(run.commands, axis=0) != 0, axis=1)) + 1
    # the first message (tick 0) is taken by the first step; later ones at their tick
    assert run.times[changed[0]] == pytest.approx(0.0025)
    ticks = run.times[changed[1:]] / 0.02
    np.testing.assert_allclose(ticks, np.round(ticks), atol=1e-6)
    assert np.all(np.diff(changed[1:]) >= 8)    # at most one new command per tick
    wn, zeta = servo(setup)
    expected = np.abs(run.plan_velocities).max() * (2 * zeta / wn - 0.01)
    assert execution_metrics(run, case.positions[-1]).tracking_error == \
        pytest.approx(expected, rel=0.03)


SMALL = {"name": "small", "joint_names": ["a", "b"],
         "positions": [[0.0, 0.0], [0.05, 0.02], [0.08, 0.0]],
         "limits": {"velocity": 0.2, "acceleration": 1.0, "jerk": 5.0}}


def test_a_rejected_request_ends_the_run_with_its_reason_and_no_score():
    case = parse_case(SMALL | {"end": {"velocity": 1.0}})
    run = simulate_case(case, "5455")
    assert run.outcome is Outcome.REJECTED and "beyond max_velocity" in run.reason
    assert run.start_time is None and len(run.plan_times) == 0
    assert run.times[-1] <= SETTLE_TIME + 2 * run.publish_period
    with pytest.raises(ValueError, match="rejected"):
        execution_metrics(run, case.positions[-1])


def test_a_plan_that_outlasts_the_runs_timeout_is_refused_at_once():
    case = parse_case(SMALL)
    setup = case_setup(case)
    with pytest.raises(ClosedLoopError, match=r"^points: the planned motion ends ([\d.]+) s "
                       r"into the run, beyond the 0.2 s") as refused:
        run_closed_loop(case_request(case), setup.planner, setup.gantry.make_model(),
                        setup.gantry.joint_names, settle_time=0.1, timeout=0.2)
    planned = plan_min_time(case.positions, case.limits, method=setup.planner.method)
    assert float(str(refused.value).split()[5]) == pytest.approx(planned.duration, rel=1e-5)


@pytest.mark.parametrize("repetitions, field", [
    (10_000, r"repetitions: the planned motion ends \d+ s into the run, beyond the 600 s"),
    (0, r"repetitions: 0 repeats until cancelled; a simulated run lasts at most 600 s")])
def test_a_repetitive_task_longer_than_the_timeout_is_refused_at_once(repetitions, field):
    task = load_case_file(config_file("repetitive.yaml"))
    request = replace(case_cycle(task, task.joint_names), repetitions=repetitions)
    setup = case_setup(task)
    with pytest.raises(ClosedLoopError, match=field):
        run_closed_loop(request, setup.planner, setup.gantry.make_model(),
                        setup.gantry.joint_names)


def test_joints_are_matched_by_name_whatever_the_gantrys_order():
    case = parse_case(SMALL)
    setup = case_setup(case)
    gantry = GantryNodeParameters.from_values({"joint_names": ["b", "a"],
                                               "initial_positions": [0.0, 0.0]})
    run = run_closed_loop(case_request(case), setup.planner, gantry.make_model(),
                          gantry.joint_names, method="5455")
    assert run.outcome is Outcome.COMPLETED
    np.testing.assert_allclose(run.positions[-1], [0.0, 0.08], atol=1e-9)
    np.testing.assert_allclose(run.plan_positions[-1], [0.0, 0.08], atol=1e-12)


@pytest.mark.parametrize("planner_joints, gantry_joints, axes, problem", [
    (["a", "b"], ["a", "c"], 2, "joint_names: the planner plans a, b but the gantry has a, c"),
    (["a", "b"], ["a", "b"], 3, "gantry_joints: 2 names for a gantry of 3 axes"),
])
def test_planner_and_gantry_that_do_not_fit_are_refused(planner_joints, gantry_joints, axes,
                                                         problem):
    planner = PlannerParameters.from_values({"joint_names": planner_joints})
    gantry = GantryNodeParameters.from_values({"joint_names": [f"j{i}" for i in range(axes)],
                                               "initial_positions": [0.0] * axes})
    with pytest.raises(ClosedLoopError, match=problem):
        run_closed_loop(case_request(parse_case(SMALL)), planner, gantry.make_model(),
                        tuple(gantry_joints))


def test_a_case_that_does_not_start_at_rest_is_refused():
    with pytest.raises(ClosedLoopError, match="start: the simulated gantry starts at rest"):
        case_setup(parse_case(SMALL | {"start": {"velocity": 0.1}}))


def test_inline_executor_runs_at_once_and_keeps_errors_in_the_future():
    executor = InlineExecutor()
    assert executor.submit(lambda x, y=1: x + y, 2, y=3).result() == 5
    future = executor.submit(lambda: 1 / 0)
    assert future.done() and isinstance(future.exception(), ZeroDivisionError)


def test_every_method_runs_and_an_unknown_one_is_refused_naming_the_parameter():
    case = parse_case(SMALL)
    setup = case_setup(case)
    for method in ("434", "445", "545"):
        run = run_closed_loop(case_request(case), setup.planner, setup.gantry.make_model(),
                              setup.gantry.joint_names, method=method)
        assert run.outcome is Outcome.COMPLETED and run.method == method
    with pytest.raises(ParameterError, match="method: '4345' is not one of"):
        run_closed_loop(case_request(case), setup.planner, setup.gantry.make_model(),
                        setup.gantry.joint_names, method="4345")
