"""The planner's parameters: one declaration, checked against config/planner.yaml, the
README's table, and a catalog of bad values."""

import re

import pytest
import yaml

from readme_tables import readme_table
from traj5455_ros.common.parameter_schema import ParameterError, ParameterSpec, markdown_table
from traj5455_ros.core.methods import METHODS
from traj5455_ros.runtime.parameters import (PLANNER_PARAMETERS, REST_ONLY_METHODS, SPECS,
                                             SPLICE_METHODS, PlannerParameters)
from traj5455_ros.share import config_file


def ros_type_matches(kind, value):
    """What rcl's YAML parser and rclpy's typed parameters accept (no int for a double)."""
    scalar = {"string": str, "double": float, "integer": int}[kind.rstrip("[]")]
    if kind.endswith("[]"):
        return isinstance(value, list) and all(
            isinstance(item, scalar) and not isinstance(item, bool) for item in value)
    return isinstance(value, scalar) and not isinstance(value, bool)


@pytest.fixture(scope="module")
def planner_yaml():
    with open(config_file("planner.yaml")) as stream:
        return yaml.safe_load(stream)["traj5455_planner"]["ros__parameters"]


def test_config_lists_every_parameter_with_its_ros_type(planner_yaml):
    assert list(planner_yaml) == [spec.name for spec in PLANNER_PARAMETERS if spec.name
                                  in planner_yaml]
    assert set(planner_yaml) == set(SPECS)
    for name, value in planner_yaml.items():
        assert ros_type_matches(SPECS[name].kind, value), (name, value)


def test_config_holds_the_defaults_and_a_valid_via_point_path(planner_yaml):
    for name, value in planner_yaml.items():
        if name != "via_points":
            assert value == SPECS[name].default, name
    parameters = PlannerParameters.from_values(planner_yaml)
    assert parameters.via_point_rows.shape == (8, 3)


def test_defaults_are_valid_and_ros_typed():
    parameters = PlannerParameters.from_values()
    assert parameters.joint_names == ("x", "y", "z") and parameters.publish_rate == 100.0
    for spec in PLANNER_PARAMETERS:
        if spec.default != []:      # an empty list is declared by type (see conversions)
            assert ros_type_matches(spec.kind, spec.default), spec.name
        assert spec.description


def test_readme_table_matches_the_declaration():
    assert readme_table("planner", "traj5455_ros.runtime.parameters") == \
        markdown_table(PLANNER_PARAMETERS)


def test_markdown_table_has_one_row_per_parameter():
    rows = markdown_table(PLANNER_PARAMETERS).splitlines()[2:]
    assert [re.match(r"\| `(\w+)`", row).group(1) for row in rows] == list(SPECS)


def test_markdown_table_renders_any_specs_in_their_order():
    specs = (ParameterSpec("b", "integer", 3, "Bee", minimum=1, maximum=9, read_only=True),
             ParameterSpec("a", "string[]", [], "Ay", choices=("u", "v")))
    assert markdown_table(specs).splitlines() == [
        "| parameter | type | default | range / choices | description |",
        "|---|---|---|---|---|",
        "| `b` | integer | `3` | in [1, 9]; read-only (set at start-up) | Bee |",
        "| `a` | string[] | `[]` | one of u, v | Ay |"]


def test_every_method_is_accepted_and_the_description_says_which_splice():
    # the methods that impose v, a and j at the start (methods.py, docs/method.md)
    assert SPLICE_METHODS == ("5455", "545", "5555", "bspl5j")
    assert REST_ONLY_METHODS == ("434", "445", "spl3j")
    for method in METHODS:
        assert PlannerParameters.from_values({"method": method}).method == method
    description = SPECS["method"].description
    assert f"{', '.join(SPLICE_METHODS)} impose the start jerk" in description
    assert f"{', '.join(REST_ONLY_METHODS)} (comparison methods) do not" in description


BAD_VALUES = [
    ({"joint_names": []}, "joint_names: must name at least one joint"),
    ({"joint_names": ["x", "x"]}, "joint_names: 'x' is listed twice"),
    ({"joint_names": ["x", ""]}, "joint_names[1]: must not be empty"),
    ({"joint_names": "x"}, "joint_names: must be a list"),
    ({"max_velocity": [1.0, 2.0]}, "max_velocity: need one value or 3"),
    ({"max_acceleration": [0.0]}, "max_acceleration[0]: 0 is outside"),
    ({"max_jerk": [float("nan")]}, "max_jerk[0]: must be finite"),
    ({"method": "4345"}, "method: '4345' is not one of 5455, 545, 5555, 434, 445, spl3j, "
                         "bspl5j"),
    ({"cost": "energy"}, "cost: 'energy' is not one of"),
    ({"publish_rate": 0.5}, "publish_rate: 0.5 is outside [1, 1000]"),
    ({"publish_rate": True}, "publish_rate: must be a number"),
    ({"window_size": 2.5}, "window_size: must be an integer"),
    ({"window_size": 0}, "window_size: 0 is outside"),
    ({"time_weight": 0.0}, "time_weight: 0 is outside"),
    ({"feedback_timeout": -1.0}, "feedback_timeout: -1 is outside"),
    ({"via_points": [0.0, 1.0]}, "via_points: 2 values are not rows of 3"),
    ({"worker": "gpu"}, "worker: 'gpu' is not one of thread, process"),
    ({"speed": 1.0}, "speed: not a parameter of the planner"),
]


@pytest.mark.parametrize("values, message", BAD_VALUES)
def test_bad_values_are_refused_naming_the_parameter(values, message):
    with pytest.raises(ParameterError) as raised:
        PlannerParameters.from_values(values)
    assert message in str(raised.value)


def test_replace_validates_the_whole_set_and_limits_broadcast():
    parameters = PlannerParameters.from_values({"max_velocity": [0.1, 0.2, 0.3]})
    assert parameters.limit_table[0].tolist() == [0.1, 0.2, 0.3]
    assert parameters.limit_table[1].tolist() == [2.4] * 3
    assert parameters.replace({"cost": "time_jerk", "jerk_weight": 0.5}).cost_options == \
        {"time_weight": 1.0, "jerk_weight": 0.5}
    assert parameters.cost_options == {}
    with pytest.raises(ParameterError, match="max_velocity: need one value or 2"):
        parameters.replace({"joint_names": ["x", "y"]})
