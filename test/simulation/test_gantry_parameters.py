"""The gantry node's parameter table: one source for the node, config/gantry.yaml, the model."""

import math
from dataclasses import fields

import numpy as np
import pytest

from readme_tables import readme_table
from traj5455_ros.cases.node_parameter_file import load_node_parameters
from traj5455_ros.common.parameter_schema import ParameterError, markdown_table
from traj5455_ros.share import config_file
from traj5455_ros.simulation.gantry_model import GantryParameters
from traj5455_ros.simulation.gantry_parameters import GANTRY_PARAMETERS, SPECS, \
    GantryNodeParameters


def test_table_and_record_name_the_same_parameters():
    assert [spec.name for spec in GANTRY_PARAMETERS] == \
        [field.name for field in fields(GantryNodeParameters)]


def test_defaults_are_the_models_defaults():
    physics = GantryNodeParameters.from_values().physics()
    assert physics == GantryParameters(mode_axes=(0, 1, 2))
    assert GantryParameters().mode_axes is None        # None and (0, 1, 2): every axis


def test_shipped_config_lists_every_parameter_with_its_default():
    values = load_node_parameters(config_file("gantry.yaml"), "traj5455_gantry")
    assert sorted(values) == sorted(SPECS)
    assert GantryNodeParameters.from_values(values) == GantryNodeParameters.from_values()


def test_step_is_whole_nanoseconds():
    parameters = GantryNodeParameters.from_values({"state_rate": 300.0})
    assert parameters.step_ns == 3_333_333
    assert parameters.make_model().step_size == 3_333_333e-9


def test_per_joint_values_and_rigid_joints_reach_the_model():
    parameters = GantryNodeParameters.from_values({
        "joint_names": ["a", "b"], "initial_positions": [0.1, -0.2],
        "servo_bandwidth": [30.0, 40.0], "mode_frequency": [5.0], "rigid_joints": ["a"],
        "position_min": [-1.0, -2.0], "position_max": [1.0]})
    physics = parameters.physics()
    assert physics.servo_bandwidth == (30.0, 40.0) and physics.mode_frequency == 5.0
    assert physics.mode_axes == (1,)
    assert physics.position_min == (-1.0, -2.0) and physics.position_max == 1.0
    model = parameters.make_model()
    np.testing.assert_array_equal(model.measured_state.position, [0.1, -0.2])
    state = model.step([5.0, 0.0])          # beyond position_max: clamped
    assert state.clamped.tolist() == [True, False]
    # the rigid axis: its end effector moves with it
    for _ in range(20):
        state = model.step(None)
    assert state.end_effector_acceleration[0] == pytest.approx(state.acceleration[0])


def test_all_joints_rigid_is_no_mode_at_all():
    parameters = GantryNodeParameters.from_values({"rigid_joints": ["x", "y", "z"]})
    assert parameters.physics().mode_axes == ()


@pytest.mark.parametrize("values, problem", [
    ({"joint_names": []}, "joint_names: must name at least one joint"),
    ({"joint_names": ["x", ""], "initial_positions": [0.0, 0.0]}, r"joint_names\[1\]"),
    ({"joint_names": ["x", "x"], "initial_positions": [0.0, 0.0]}, "listed twice"),
    ({"initial_positions": [0.0, 0.0]}, "initial_positions: need 3 values"),
    ({"masses": [1.0, 2.0]}, "masses: need one value for all joints or one per joint"),
    ({"position_min": [0.0, 0.0]}, "position_min: need"),
    ({"servo_bandwidth": []}, "servo_bandwidth: need"),
    ({"rigid_joints": ["q"]}, r"rigid_joints\[0\]: 'q' is not in joint_names"),
    ({"state_rate": 0.5}, r"state_rate: 0.5 is outside \[1, 10000\]"),
    ({"servo_damping": [0.0]}, r"servo_damping\[0\]: 0 is outside"),
    ({"mode_damping": [-0.1]}, r"mode_damping\[0\]"),
    ({"noise_std": math.nan}, "noise_std: must be finite"),
    ({"seed": -1}, "seed: -1 is outside"),
    ({"seed": 1.5}, "seed: must be an integer"),
    ({"frame_id": 3}, "frame_id: must be a string"),
    ({"initial_positions": [0.0, 0.0, 2.0], "position_max": [1.0]},
     "initial_positions: axis 2 at 2 is outside"),
    ({"position_min": [1.0], "position_max": [0.0]}, "position_min: must not exceed"),
    ({"stepsize": 1.0}, "stepsize: not a parameter of the gantry simulator"),
], ids=lambda v: next(iter(v)) if isinstance(v, dict) else None)
def test_bad_values_name_the_parameter(values, problem):
    with pytest.raises(ParameterError, match=problem):
        GantryNodeParameters.from_values(values)


def test_markdown_table_has_a_row_per_parameter():
    rows = markdown_table(GANTRY_PARAMETERS).splitlines()[2:]
    assert [row.split("`")[1] for row in rows] == [spec.name for spec in GANTRY_PARAMETERS]


def test_readme_table_matches_the_declaration():
    assert readme_table("gantry", "traj5455_ros.simulation.gantry_parameters") == \
        markdown_table(GANTRY_PARAMETERS)
