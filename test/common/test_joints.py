"""One joint-name rule: the planner's and the gantry's joint_names parameters, a case
file's joint_names and a request's (or feedback's, or a command's) joint list refuse the
same lists with the same problem, each naming its own field."""

import pytest

from traj5455_ros.cases.case_file import CaseFileError, parse_case
from traj5455_ros.common.joints import joint_indices
from traj5455_ros.common.parameter_schema import ParameterError
from traj5455_ros.core.errors import JointNamesError
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.simulation.gantry_parameters import GantryNodeParameters

BAD = [([], "joint_names: must name at least one joint"),
       (["x", " "], "joint_names[1]: must not be empty"),
       (["x", "y", "x"], "joint_names: 'x' is listed twice")]


def case(names):
    return {"joint_names": names, "positions": [[0.0] * len(names)] * 2,
            "limits": {"velocity": 1, "acceleration": 1, "jerk": 1}}


@pytest.mark.parametrize("names, message", BAD)
def test_every_user_of_joint_names_refuses_the_same_lists_alike(names, message):
    with pytest.raises(ParameterError, match=message.replace("[", r"\[")):
        PlannerParameters.from_values({"joint_names": names})
    with pytest.raises(ParameterError, match=message.replace("[", r"\[")):
        GantryNodeParameters.from_values({"joint_names": names,
                                          "initial_positions": [0.0] * len(names)})
    with pytest.raises(CaseFileError) as caught:
        parse_case(case(names), "bad.yaml")
    assert f"bad.yaml: {message}" == str(caught.value)
    with pytest.raises(JointNamesError) as caught:
        joint_indices(names, ("x", "y"), "joint_names")
    assert str(caught.value) == f"{message} (configured: x, y)"


def test_a_usable_list_is_matched_by_name_in_any_order():
    assert list(joint_indices(["z", "x", "y"], ("x", "y", "z"), "joint_names")) == [1, 2, 0]
    assert PlannerParameters.from_values({"joint_names": ["b", "a"]}).joint_names == ("b", "a")
