"""gantry_command: a stream message's first point as the gantry's command, matched by name."""

import math

import numpy as np
import pytest

from traj5455_ros.simulation.gantry_command import CommandRefused, gantry_command

JOINTS = ("x", "y", "z")


@pytest.mark.parametrize("names, positions, expected", [
    (["x", "y", "z"], [1.0, 2.0, 3.0], [1.0, 2.0, 3.0]),
    (["z", "x", "y"], [3.0, 1.0, 2.0], [1.0, 2.0, 3.0]),
    (("y", "z", "x"), (2.0, 3.0, 1.0), [1.0, 2.0, 3.0]),
])
def test_positions_are_put_in_the_gantry_order(names, positions, expected):
    np.testing.assert_array_equal(gantry_command(names, positions, JOINTS), expected)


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
    with pytest.raises(CommandRefused, match=problem):
        gantry_command(names, positions, JOINTS)
