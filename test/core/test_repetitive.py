"""plan_repetitive: one C3 trajectory from rest to rest, a cycle that repeats in its own
state, planning independent of the number of repetitions, clear errors."""

import numpy as np
import pytest

from traj5455_ros.core import (BoundaryState, Limits, PlanningError, RepetitivePlan, Trajectory,
                               interpolate, plan_min_time, plan_repetitive)
from traj5455_ros.core import repetitive

PAPER = Limits(velocity=0.225, acceleration=2.4, jerk=2.4)

# Pick and place on a 3-axis robot: approach, shuttle between two stations over lift
# points, return.
HOME, A, B, LIFT = (np.array(p) for p in ([0, 0, 0.1], [0.2, 0.1, 0], [0.4, 0.3, 0],
                                          [0, 0, 0.05]))
SPEED_UP = np.array([HOME, [0.1, 0.05, 0.08], A])
CYCLE = np.array([A, A + LIFT, B + LIFT, B, B + LIFT, A + LIFT, A])
SLOW_DOWN = np.array([A, [0.1, 0.05, 0.08], HOME])


@pytest.fixture(scope="module")
def task() -> RepetitivePlan:
    return plan_repetitive(SPEED_UP, CYCLE, SLOW_DOWN, 3, PAPER)


def largest_jump(trajectory: Trajectory, gap: float = 1e-9) -> float:
    """Largest change of position..jerk across any interior via point over ±gap, in units
    of 2·gap times the largest of velocity..snap: a continuous derivative moves by at most
    one such unit, a jump by far more."""
    samples = np.linspace(0, trajectory.duration, 20001)
    rate = max(np.abs(trajectory.evaluate(samples, order)).max() for order in range(1, 5))
    return max(np.abs(trajectory.kinematics(time + gap) - trajectory.kinematics(time - gap)).max()
               for time in trajectory.breakpoints[1:-1]) / (2 * gap * rate)


def test_the_task_is_jerk_continuous_at_every_via_point_and_junction(task):
    junctions = np.cumsum([task.speed_up.duration] + [task.cycle.duration] * 3)
    assert np.isclose(junctions[:, None], task.trajectory.breakpoints[None, :],
                      rtol=1e-12).any(axis=1).all()
    assert largest_jump(task.trajectory) <= 2  # 1 up to rounding and sampling the rate


def test_that_continuity_check_sees_a_jerk_step():
    # the cubic spline's jerk jumps at via points
    assert largest_jump(interpolate(CYCLE, np.ones(len(CYCLE) - 1), "spl3j")) > 1e3


def test_the_task_starts_and_ends_at_rest_with_zero_jerk(task):
    trajectory = task.trajectory
    np.testing.assert_allclose(trajectory.kinematics(0.0)[1:], 0.0, atol=1e-12)
    np.testing.assert_allclose(trajectory.kinematics(trajectory.duration)[1:], 0.0, atol=1e-9)
    np.testing.assert_allclose(trajectory.kinematics(0.0)[0], HOME, atol=1e-12)
    np.testing.assert_allclose(trajectory.kinematics(trajectory.duration)[0], HOME, atol=1e-9)


def test_the_cycle_ends_in_the_state_it_starts_in_and_uses_it(task):
    cycle = task.cycle.trajectory
    np.testing.assert_allclose(cycle.kinematics(0.0)[1:], task.cycle_state, atol=1e-12)
    np.testing.assert_allclose(cycle.kinematics(cycle.duration)[1:], task.cycle_state, atol=1e-9)
    # a moving state is the point: it makes this cycle faster than one through rest
    assert np.abs(task.cycle_state).max() > 1e-3
    assert task.cycle.duration < plan_min_time(CYCLE, PAPER).duration


def test_the_task_is_within_the_limits_and_passes_every_via_point(task):
    trajectory = task.trajectory
    assert np.all(trajectory.peaks().as_array() / PAPER.per_joint(3) <= 1 + 1e-9)
    expected = np.vstack([SPEED_UP[:-1]] + [CYCLE[:-1]] * 3 + [SLOW_DOWN])
    np.testing.assert_allclose(trajectory.evaluate(trajectory.breakpoints), expected, atol=1e-9)


def test_repetitions_only_tile_the_cycle(task):
    once = plan_repetitive(SPEED_UP, CYCLE, SLOW_DOWN, 1, PAPER)
    many = plan_repetitive(SPEED_UP, CYCLE, SLOW_DOWN, 10, PAPER)
    for plan in (once, many):
        np.testing.assert_array_equal(plan.cycle.durations, task.cycle.durations)
        np.testing.assert_array_equal(plan.cycle_state, task.cycle_state)
        np.testing.assert_array_equal(plan.speed_up.durations, task.speed_up.durations)
    assert many.duration == pytest.approx(once.duration + 9 * once.cycle.duration,
                                            rel=1e-12)
    assert many.duration == pytest.approx(
        many.speed_up.duration + 10 * many.cycle.duration + many.slow_down.duration)
    assert many.repetitions == 10 and many.trajectory.duration == many.duration


def test_a_cycle_state_the_short_phases_cannot_meet_is_tightened_not_refused(monkeypatch):
    # One joint, and speed-up and slow-down of a single short segment: the cycle's own
    # best state cannot be brought to rest within 0.02 m; a tighter one can.
    cycle = np.array([0.02, -0.08, -0.03, -0.19, -0.15, 0.02])
    tried = []
    real = repetitive.plan_cycle

    def recording(points, limits, method, state_bound=1.0):
        tried.append(state_bound)
        return real(points, limits, method, state_bound)

    monkeypatch.setattr(repetitive, "plan_cycle", recording)
    plan = plan_repetitive([0.0, 0.02], cycle, [0.02, 0.0], 2, PAPER)
    assert tried[0] == 1.0 and len(tried) > 1
    assert np.all(plan.trajectory.peaks().as_array() / PAPER.per_joint(1) <= 1 + 1e-9)
    np.testing.assert_allclose(plan.trajectory.kinematics(plan.duration)[1:], 0.0, atol=1e-9)
    assert plan.cycle.duration <= plan_min_time(cycle, PAPER).duration * (1 + 1e-9)


def test_a_cycle_without_motion_is_trivial():
    plan = plan_repetitive([[0.0], [0.1]], [[0.1], [0.1]], [[0.1], [0.0]], 4, PAPER)
    assert plan.cycle.status == "trivial"
    np.testing.assert_array_equal(plan.cycle_state, 0.0)
    assert np.all(plan.trajectory.peaks().as_array() / PAPER.per_joint(1) <= 1 + 1e-9)


@pytest.mark.parametrize("arguments, message", [
    (dict(speed_up=[[0, 0, 0], [0.1, 0.1, 0.1]]), r"speed_up\[-1\], cycle\[0\]: must be the "
                                                  "same via point"),
    (dict(cycle=CYCLE[:-1]), r"cycle\[0\], cycle\[-1\]: must be the same via point"),
    (dict(slow_down=SLOW_DOWN[1:]), r"cycle\[-1\], slow_down\[0\]: must be the same"),
    (dict(slow_down=[A[:2], [0.0, 0.0]]), "speed_up, cycle, slow_down: must have the same "
                                          "number of joints"),
    (dict(speed_up=[A]), "speed_up: positions: need at least 2 via points"),
    (dict(repetitions=0), "repetitions: must be a whole number from 1 to 10000, got 0"),
    (dict(repetitions=10**20), "repetitions: must be a whole number from 1 to 10000, got 1000"),
    (dict(repetitions=2.5), "repetitions: must be a whole number"),
    (dict(repetitions=True), "repetitions: must be a whole number"),
    (dict(method="434"), "method: '434' cannot impose the jerk at both ends"),
    (dict(method="545"), "method: '545' cannot impose the jerk at both ends"),
    (dict(method="nope"), "method: unknown method 'nope'"),
    (dict(limits=(0.2, 2.0, 2.0)), "limits: must be a Limits"),
])
def test_bad_tasks_are_planning_errors_naming_the_field(arguments, message):
    request = dict(speed_up=SPEED_UP, cycle=CYCLE, slow_down=SLOW_DOWN, repetitions=2,
                   limits=PAPER)
    request.update(arguments)
    with pytest.raises(PlanningError, match=message):
        plan_repetitive(**request)


def test_concatenate_refuses_parts_that_do_not_meet():
    first = interpolate([0.0, 0.1], [1.0])
    moving_off = interpolate([0.1, 0.2], [1.0], start=BoundaryState(velocity=0.05))
    elsewhere = interpolate([0.3, 0.2], [1.0])
    for second in (moving_off, elsewhere):
        with pytest.raises(PlanningError, match=r"parts\[1\]: does not start in the state"):
            Trajectory.concatenate([first, second])
    with pytest.raises(PlanningError, match=r"parts\[1\]: method '434'"):
        Trajectory.concatenate([first, interpolate([0.1, 0.0], [1.0], "434")])
    joined = Trajectory.concatenate([first, interpolate([0.1, 0.0], [2.0])])
    np.testing.assert_allclose(joined.breakpoints, [0.0, 1.0, 3.0])
    np.testing.assert_allclose(joined.evaluate([0.0, 1.0, 3.0])[:, 0], [0.0, 0.1, 0.0],
                               atol=1e-15)
