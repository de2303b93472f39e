"""A case file as the planner's request: what the planner's own validation reads back."""

import numpy as np
import pytest

from traj5455_ros.cases.case_file import parse_case
from traj5455_ros.cases.case_request import CaseRequestError, case_limit_values, case_request
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.runtime.request import validate_request

CASE = {"name": "small", "joint_names": ["a", "b"],
        "positions": [[0.0, 0.0], [0.1, 0.2], [0.3, 0.1]],
        "limits": {"velocity": [0.5, 0.4], "acceleration": 2.0, "jerk": 5.0}}


def planner_view(document):
    """The request of the case as the planner validates it, with the case's limits."""
    case = parse_case(document)
    parameters = PlannerParameters.from_values(case_limit_values(case))
    return validate_request(case_request(case), parameters.joint_names,
                            parameters.limit_table), parameters


def test_a_rest_to_rest_case_is_its_via_points_and_nothing_else():
    request, parameters = planner_view(CASE)
    np.testing.assert_array_equal(request.positions, CASE["positions"])
    assert request.times is None and request.start is None        # minimum time, from rest
    assert not np.any(request.end.derivatives(2, "end"))
    np.testing.assert_array_equal(parameters.limit_table,
                                  [[0.5, 0.4], [2.0, 2.0], [5.0, 5.0]])


def test_start_and_end_states_ride_on_the_first_and_last_points():
    request, _ = planner_view(CASE | {"start": {"velocity": [0.1, 0.0]},
                                      "end": {"acceleration": 0.5}})
    np.testing.assert_array_equal(request.start.velocity, [0.1, 0.0])
    np.testing.assert_array_equal(request.start.acceleration, [0.0, 0.0])
    np.testing.assert_array_equal(request.end.acceleration, [0.5, 0.5])


@pytest.mark.parametrize("field", ["start", "end"])
def test_a_jerk_the_request_cannot_carry_is_refused(field):
    with pytest.raises(CaseRequestError, match=f"{field}.jerk: .* must be 0"):
        case_request(parse_case(CASE | {field: {"jerk": 0.1}}))
