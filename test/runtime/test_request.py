"""Request validation: reordering, boundary states, timing, and the bad-input catalog."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from traj5455_ros.common.joints import joint_indices
from traj5455_ros.core.errors import InputError, JointNamesError
from traj5455_ros.runtime.request import (PointData, RequestData, validate_request,
                                          via_point_request)

JOINTS = ("x", "y", "z")
LIMITS = np.array([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [5.0, 5.0, 5.0]])


def points(*rows, **fields):
    return tuple(PointData(row, **fields) for row in rows)


def timed(*rows_and_times):
    """Points from alternating positions and time_from_start values."""
    return tuple(PointData(row, time_from_start=t)
                 for row, t in zip(rows_and_times[::2], rows_and_times[1::2]))


def validate(joint_names, point_list):
    return validate_request(RequestData(joint_names, point_list), JOINTS, LIMITS)


@given(st.permutations(JOINTS))
def test_any_joint_order_is_reordered_to_the_configured_one(order):
    # positions are the joint's index in JOINTS, so the configured order reads 0, 1, 2
    value = {name: float(index) for index, name in enumerate(JOINTS)}
    rows = [[value[name] + 10 * k for name in order] for k in range(3)]
    request = validate(order, points(*rows))
    assert np.array_equal(request.positions, [[0, 1, 2], [10, 11, 12], [20, 21, 22]])


def test_boundary_states_come_from_the_first_and_last_points_reordered():
    request = validate(("z", "x", "y"), (
        PointData([0, 0, 0], velocities=[0.3, 0.1, 0.2], accelerations=[0, 0, 1.0]),
        PointData([1, 1, 1]),
        PointData([2, 2, 2], velocities=[0.0, 0.5, 0.0])))
    assert np.array_equal(request.start.velocity, [0.1, 0.2, 0.3])
    assert np.array_equal(request.start.acceleration, [0, 1.0, 0])
    assert np.array_equal(request.end.velocity, [0.5, 0, 0])
    assert np.array_equal(request.end.acceleration, [0, 0, 0])
    assert request.times is None


def test_no_start_state_given_is_none_and_end_defaults_to_rest():
    request = validate(JOINTS, points([0, 0, 0], [1, 1, 1]))
    assert request.start is None
    assert np.all(request.end.derivatives(3, "end") == 0)


def test_a_single_point_carries_the_end_state():
    request = validate(JOINTS, (PointData([1, 1, 1], velocities=[0.1, 0, 0]),))
    assert request.start is None
    assert np.array_equal(request.end.velocity, [0.1, 0, 0])


@pytest.mark.parametrize("times", [[0.0, 1.0, 2.5], [0.5, 1.0, 2.5]])
def test_strictly_increasing_times_are_the_users_timing(times):
    request = validate(JOINTS, tuple(PointData([k, k, k], time_from_start=t)
                                     for k, t in enumerate(times)))
    assert np.array_equal(request.times, times)


def test_all_zero_times_mean_minimum_time():
    assert validate(JOINTS, points([0, 0, 0], [1, 1, 1], time_from_start=0.0)).times is None


def test_via_points_parameter_rows_become_a_request():
    rows = np.arange(6.0).reshape(2, 3)
    request = validate_request(via_point_request(rows, JOINTS), JOINTS, LIMITS)
    assert np.array_equal(request.positions, rows)


NAN, INF = math.nan, math.inf

# (joint_names, points, words the reason must contain)
BAD_REQUESTS = [
    ((), points([0, 0, 0]), ["joint_names", "at least one joint", "configured: x, y, z"]),
    (("x", "y"), points([0, 0]), ["joint_names", "'z'", "missing"]),
    (("x", "y", "w"), points([0, 0, 0]), ["joint_names", "unknown", "'w'"]),
    (("x", "y", "z", "w"), points([0, 0, 0, 0]), ["joint_names", "unknown", "'w'"]),
    (("x", "y", "y"), points([0, 0, 0]), ["joint_names", "'y'", "twice"]),
    (JOINTS, (), ["points", "empty"]),
    (JOINTS, points([0, 0, 0], [1, 1]), ["points[1].positions", "3 values"]),
    (JOINTS, points([0, 0, 0], []), ["points[1].positions", "3 values"]),
    (JOINTS, points([0, NAN, 0]), ["points[0].positions", "finite"]),
    (JOINTS, points([0, 0, 0], [INF, 0, 0]), ["points[1].positions", "finite"]),
    (JOINTS, points([0, 0, 0], ["a", 0, 0]), ["points[1].positions", "numbers"]),
    (JOINTS, (PointData([0, 0, 0], velocities=[0, 0]), PointData([1, 1, 1])),
     ["points[0].velocities", "3 values"]),
    (JOINTS, (PointData([0, 0, 0], accelerations=[0, NAN, 0]), PointData([1, 1, 1])),
     ["points[0].accelerations", "finite"]),
    (JOINTS, (PointData([0, 0, 0]), PointData([1, 1, 1], velocities=[0, 0, 0]),
              PointData([2, 2, 2])), ["points[1].velocities", "interior"]),
    (JOINTS, (PointData([0, 0, 0]), PointData([1, 1, 1], accelerations=[0, 0, 0]),
              PointData([2, 2, 2])), ["points[1].accelerations", "interior"]),
    (JOINTS, (PointData([0, 0, 0], velocities=[2.0, 0, 0]), PointData([1, 1, 1])),
     ["points[0].velocities", "'x'", "max_velocity"]),
    (JOINTS, (PointData([0, 0, 0]), PointData([1, 1, 1], accelerations=[0, 0, -3.0])),
     ["points[1].accelerations", "'z'", "max_acceleration"]),
    (JOINTS, timed([0, 0, 0], 1.0, [1, 1, 1], 1.0), ["points[1].time_from_start", "not after"]),
    (JOINTS, timed([0, 0, 0], 0.0, [1, 1, 1], 2.0, [2, 2, 2], 0.0),
     ["points[2].time_from_start", "not after"]),
    (JOINTS, timed([0, 0, 0], -1.0, [1, 1, 1], 2.0), ["points[0].time_from_start", "≥ 0"]),
    (JOINTS, (PointData([0, 0, 0], time_from_start=NAN), PointData([1, 1, 1])),
     ["points[0].time_from_start", "finite"]),
]


@pytest.mark.parametrize("joint_names, point_list, words", BAD_REQUESTS)
def test_bad_requests_are_rejected_naming_the_field(joint_names, point_list, words):
    with pytest.raises(InputError) as raised:
        validate(joint_names, point_list)
    for word in words:
        assert word in str(raised.value)


def test_feedback_may_list_extra_joints_but_not_lack_one():
    assert list(joint_indices(["a", "z", "x", "y"], JOINTS, "name", allow_extra=True)) == [2, 3, 1]
    with pytest.raises(JointNamesError, match="name: joint 'y' is missing"):
        joint_indices(["x", "z"], JOINTS, "name", allow_extra=True)
