"""The planner's parameters: one declaration, checked against config/planner.yaml, the
README's table, and a catalog of bad values."""

import re
from pathlib import Path

import pytest
import yaml

from traj5455_ros.runtime.parameters import (PLANNER_PARAMETERS, SPECS, ParameterError,
                                             PlannerParameters, markdown_table)
from traj5455_ros.share import config_file

ROOT = Path(__file__).resolve().parents[2]
README_BEGIN, README_END = "<!-- planner-parameters:begin -->", "<!-- planner-parameters:end -->"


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
    text = (ROOT / "README.md").read_text()
    if README_BEGIN not in text:
        pytest.skip("README.md has no planner parameter table yet (paste "
                    "`python3 -m traj5455_ros.runtime.parameters` between "
                    f"{README_BEGIN} and {README_END})")
    table = text.split(README_BEGIN, 1)[1].split(README_END, 1)[0].strip()
    assert table == markdown_table()


def test_markdown_table_has_one_row_per_parameter():
    rows = markdown_table().splitlines()[2:]
    assert [re.match(r"\| `(\w+)`", row).group(1) for row in rows] == list(SPECS)


BAD_VALUES = [
    ({"joint_names": []}, "joint_names: must name at least one joint"),
    ({"joint_names": ["x", "x"]}, "joint_names: 'x' is listed twice"),
    ({"joint_names": ["x", ""]}, "joint_names[1]: must not be empty"),
    ({"joint_names": "x"}, "joint_names: must be a list"),
    ({"max_velocity": [1.0, 2.0]}, "max_velocity: need one value or 3"),
    ({"max_acceleration": [0.0]}, "max_acceleration[0]: 0 is outside"),
    ({"max_jerk": [float("nan")]}, "max_jerk[0]: must be finite"),
    ({"method": "434"}, "method: '434' is not one of 5455, 545, 5555, bspl5j"),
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
