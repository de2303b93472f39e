"""gantry_command: a stream message's first point ahead of its stamp as the gantry's
command, matched by name."""

import math

import numpy as np
import pytest

from traj5455_ros.simulation.gantry_command import CommandRefused, command_point, gantry_command

JOINTS = ("x", "y", "z")


@pytest.mark.parametrize("names, positions, expected", [
    (["x", "y", "z"], [1.0, 2.0, 3.0], [1.0, 2.0, 3.0]),
    (["z", "x", "y"], [3.0, 1.0, 2.0], [1.0, 2.0, 3.0]),
    (("y", "z", "x"), (2.0, 3.0, 1.0), [1.0, 2.0, 3.0]),
])
def test_positions_are_put_in_the_gantry_order(names, positions, expected):
    np.testing.assert_array_equal(gantry_command(names, [positions], [0.01], JOINTS), expected)


@pytest.mark.parametrize("times, index", [
    ([0.0, 0.01, 0.02], 1),         # the stream's window: the state at the stamp, then ahead
    ([0.01, 0.02], 0),
    ([0.0], 0),                     # nothing ahead: the last point
    ([0.0, 0.0], 1),
    ([], None),
])
def test_the_command_is_the_first_point_ahead_of_the_stamp(times, index):
    assert command_point(times) == index
    if index is not None:
        points = [[float(k)] * 3 for k in range(len(times))]
        np.testing.assert_array_equal(gantry_command(JOINTS, points, times, JOINTS),
                                      points[index])


@pytest.mark.parametrize("names, positions, problem", [
    (["x", "y", "q"], [0.0, 0.0, 0.0], "unknown joint 'q'"),
    (["x", "y"], [0.0, 0.0], "joint 'z' is missing"),
    (["x", "y", "z", "w"], [0.0, 0.0, 0.0, 0.0], "unknown joint 'w'"),
    (["x", "x", "z"], [0.0, 0.0, 0.0], "listed twice"),
    ([], [], "at least one joint"),
    (["x", "y", "z"], None, "points: empty"),
    (["x", "y", "z"], [0.0, 0.0], "need 3 values"),
    (["x", "y", "z"], [0.0, math.nan, 0.0], "joint 'y' is nan"),
    (["x", "y", "z"], [0.0, 0.0, -math.inf], "joint 'z' is -inf"),
], ids=["unknown", "missing", "extra", "repeated", "no-joints", "no-points", "short", "nan",
        "inf"])
def test_unusable_messages_are_refused_with_the_reason(names, positions, problem):
    points, times = ([], []) if positions is None else ([positions], [0.01])
    with pytest.raises(CommandRefused, match=problem):
        gantry_command(names, points, times, JOINTS)
