"""ROS parameter files read without ROS: a node's section over the wildcard, flattened."""

import pytest

from traj5455_ros.cases.node_parameter_file import NodeParameterFileError, \
    load_node_parameters

FILE = """\
/**:
  ros__parameters:
    use_sim_time: false
    rate: 1.0
traj5455_gantry:
  ros__parameters:
    rate: 200.0
    joint_names: ['x', 'y']
    servo:
      gain: 2.0
other_node:
  ros__parameters:
    rate: 5.0
"""


def write(tmp_path, text):
    path = tmp_path / "parameters.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_nodes_section_overrides_the_wildcard_and_namespaces_flatten(tmp_path):
    values = load_node_parameters(write(tmp_path, FILE), "traj5455_gantry")
    assert values == {"use_sim_time": False, "rate": 200.0, "joint_names": ["x", "y"],
                      "servo.gain": 2.0}


def test_a_node_the_file_does_not_name_gets_the_wildcard_only(tmp_path):
    assert load_node_parameters(write(tmp_path, FILE), "absent") == \
        {"use_sim_time": False, "rate": 1.0}


def test_a_leading_slash_names_the_same_node(tmp_path):
    text = "/traj5455_gantry:\n  ros__parameters:\n    rate: 3.0\n"
    assert load_node_parameters(write(tmp_path, text), "traj5455_gantry") == {"rate": 3.0}


@pytest.mark.parametrize("text, problem", [
    ("- a\n- b\n", "must map node names"),
    ("node: [1, 2]\n", "node: must hold a ros__parameters mapping"),
    ("node:\n  parameters: {}\n", "node: must hold a ros__parameters mapping"),
    ("node: {ros__parameters: [1]}\n", "node: must hold"),
    ("node: {ros__parameters: {a: 1}\n", "not valid YAML: line 2, column 1: expected ','"),
    ("node: " + "[" * 5000 + "]" * 5000, "not valid YAML: line 1, column 106: nested deeper"),
    ("node: {ros__parameters: {a: " + "9" * 5000 + "}}", "an integer of 5000 digits"),
    ("? [a]\n: 1\n", "not valid YAML: line 1, column 3: found unhashable key"),
], ids=["list", "not-a-mapping", "no-ros-parameters", "parameters-list", "bad-yaml", "deep",
        "long-int", "complex-key"])
def test_unusable_files_name_the_problem(tmp_path, text, problem):
    with pytest.raises(NodeParameterFileError, match=problem) as error:
        load_node_parameters(write(tmp_path, text), "node")
    assert "\n" not in str(error.value)


def test_a_missing_file_says_so(tmp_path):
    with pytest.raises(NodeParameterFileError, match="absent.yaml: no such file"):
        load_node_parameters(tmp_path / "absent.yaml", "node")
