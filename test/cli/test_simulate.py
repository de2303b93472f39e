"""``traj5455 simulate``: each method run in closed loop, its table, JSON and figure."""

import contextlib
import io
import json

import numpy as np
import pytest

from traj5455_ros.cases.case_file import load_case_file
from traj5455_ros.cases.node_parameter_file import load_node_parameters
from traj5455_ros.cli import main
from traj5455_ros.core import plan_repetitive
from traj5455_ros.cli.tables import SIMULATION_ROWS as ROWS
from traj5455_ros.share import config_file
from traj5455_ros.simulation.case_simulation import case_setup, simulate_case
from traj5455_ros.simulation.execution_metrics import execution_metrics

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
CIRCLE = config_file("circle.yaml")
METHODS = ("5455", "spl3j")
SMALL = {"joint_names": ["a", "z"], "positions": [[0.0, 0.0], [0.05, 0.02], [0.08, 0.0]],
         "limits": {"velocity": 0.2, "acceleration": 1.0, "jerk": 5.0}}
KEYS = ("execution_time", "rms_acceleration", "peak_acceleration", "residual_vibration",
        "tracking_error", "final_error")


@pytest.fixture(scope="module")
def circle_document():
    """simulate --json of the shipped circle with two methods, run once for the module."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["simulate", str(CIRCLE), "--json", "--methods", *METHODS]) == 0
    return json.loads(out.getvalue())


def test_json_holds_the_closed_loop_figures_of_each_method(circle_document):
    document = circle_document
    assert document["case"] == "circle" and document["units"] == "m"
    assert document["joint_names"] == ["x", "y", "z"]
    # the shipped node parameter files: planner.yaml's rate, gantry.yaml's rate
    assert document["publish_rate"] == load_node_parameters(
        config_file("planner.yaml"), "traj5455_planner")["publish_rate"]
    assert document["state_rate"] == load_node_parameters(
        config_file("gantry.yaml"), "traj5455_gantry")["state_rate"]
    assert [r["method"] for r in document["results"]] == list(METHODS)
    case = load_case_file(CIRCLE)
    for result in document["results"]:
        assert result["outcome"] == "completed"
        expected = execution_metrics(simulate_case(case, result["method"], case_setup(case)),
                                     case.positions[-1])
        for key in KEYS:
            assert result[key] == pytest.approx(expected.as_dict()[key], rel=1e-9, abs=1e-15)
    by_method = {r["method"]: r for r in document["results"]}
    assert by_method["5455"]["residual_vibration"] < by_method["spl3j"]["residual_vibration"]


def test_table_and_json_agree_on_every_row(cli, circle_document):
    run = cli("simulate", CIRCLE, "--methods", *METHODS)
    assert run.code == 0 and run.err == ""
    lines = run.out.splitlines()
    assert lines[0].startswith("closed loop: stream 100 Hz, gantry 200 Hz; servo 8 Hz")
    header = next(line for line in lines if line.startswith("circle"))
    assert header.split()[-len(METHODS):] == list(METHODS)
    for (label, _, _, fmt), key in zip(ROWS, KEYS):
        prefix = label.split(" [")[0]
        row = next(line for line in lines if line.startswith(prefix))
        assert row.split()[-len(METHODS):] == [fmt.format(r[key])
                                               for r in circle_document["results"]], label


def test_node_parameter_files_set_the_rates(cli, case_file, tmp_path):
    planner = tmp_path / "planner.yaml"
    planner.write_text("traj5455_planner:\n  ros__parameters:\n    publish_rate: 50.0\n")
    gantry = tmp_path / "gantry.yaml"
    gantry.write_text("/**:\n  ros__parameters:\n    state_rate: 400.0\n"
                      "    mode_frequency: [4.0]\n")
    run = cli("simulate", case_file(SMALL), "--methods", "5455", "--json",
              "--planner-config", planner, "--gantry-config", gantry)
    assert run.code == 0, run.err
    document = run.json()
    assert (document["publish_rate"], document["state_rate"]) == (50.0, 400.0)
    text = cli("simulate", case_file(SMALL), "--methods", "5455",
               "--planner-config", planner, "--gantry-config", gantry).out
    assert "stream 50 Hz, gantry 400 Hz" in text and "mode 4 Hz" in text


def test_plot_draws_the_end_effector_acceleration_per_method(cli, case_file, tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "simulate.png"
    run = cli("simulate", case_file(SMALL), "--methods", *METHODS, "--plot", png,
              "--axis", "a")
    assert run.code == 0, run.err
    assert png.read_bytes()[:8] == PNG_SIGNATURE
    assert f"wrote {png}" in run.out


def test_no_method_completing_is_exit_1_with_every_reason(cli, case_file):
    run = cli("simulate", case_file(SMALL | {"end": {"velocity": 1.0}}), "--methods",
              *METHODS)
    run.assert_one_line_error(1, "5455: rejected:", "spl3j: rejected:", "beyond max_velocity")


def _task(repetitions):
    """The shipped repetitive case as a document, with ``repetitions``."""
    case = load_case_file(config_file("repetitive.yaml"))
    return {"name": "task", "joint_names": list(case.joint_names), "repetitions": repetitions,
            "speed_up": case.speed_up.tolist(), "cycle": case.cycle.tolist(),
            "slow_down": case.slow_down.tolist(),
            "limits": {"velocity": 0.225, "acceleration": 2.4, "jerk": 2.4}}


def _bad_gantry(write):
    path = write("traj5455_gantry:\n  ros__parameters:\n    masses: [1.0, 2.0, 3.0]\n", "g.yaml")
    return ["simulate", write(SMALL), "--gantry-config", path]


BAD_INPUT = {
    "unknown method": (lambda write: ["simulate", write(SMALL), "--methods", "9"],
                       "--methods"),
    "axis without plot": (lambda write: ["simulate", write(SMALL), "--axis", "a"], "--axis"),
    "unknown axis": (lambda write: ["simulate", write(SMALL), "--plot", "p.png", "--axis",
                                    "q"], "--axis"),
    "missing gantry config": (lambda write: ["simulate", write(SMALL), "--gantry-config",
                                             "/nonexistent/gantry.yaml"],
                              "--gantry-config: /nonexistent/gantry.yaml: no such file"),
    "planner config not a mapping": (
        lambda write: ["simulate", write(SMALL), "--planner-config", write("[1, 2]\n", "p.yaml")],
        "--planner-config"),
    "gantry parameter that does not fit the case": (_bad_gantry, "masses: need"),
    "a case not at rest": (lambda write: ["simulate", write(SMALL | {"start": {
        "velocity": 0.1}})], "start: the simulated gantry starts at rest"),
    # refused once planned, not after simulating 600 s first (~100 s of computing each)
    "a task longer than a simulated run": (
        lambda write: ["simulate", write(_task(10_000)), "--methods", "5455"],
        "repetitions: the planned motion ends"),
}


@pytest.mark.parametrize("argv, field", BAD_INPUT.values(), ids=BAD_INPUT.keys())
def test_bad_input_exits_2_with_one_line_naming_the_field(cli, case_file, argv, field):
    pytest.importorskip("matplotlib")
    cli(*argv(case_file)).assert_one_line_error(2, field)


def test_json_values_are_finite(circle_document):
    for result in circle_document["results"]:
        assert np.isfinite([result[key] for key in KEYS]).all()


def test_a_repetitive_case_runs_as_the_planners_task(cli, tmp_path):
    path = tmp_path / "task.yaml"
    path.write_text(json.dumps(_task(2)))
    run = cli("simulate", path, "--json", "--methods", "5555", "434")
    assert run.code == 0, run.err
    five, comparison = run.json()["results"]
    task = load_case_file(path)
    planned = plan_repetitive(task.speed_up, task.cycle, task.slow_down, 2, task.limits,
                              "5555")
    assert five["outcome"] == "completed"
    assert five["execution_time"] == pytest.approx(planned.duration, abs=0.02)
    assert five["final_error"] < 1e-9
    assert comparison["outcome"] == "rejected" and "jerk at both ends" in comparison["error"]
