"""``traj5455 compare``: every method planned, the paper's table, JSON and figure."""

import contextlib
import io
import json

import numpy as np
import pytest

from traj5455_ros.cases.case_file import load_case_file
from traj5455_ros.cli import main
from traj5455_ros.cli.arguments import DEFAULT_METHODS
from traj5455_ros.cli.tables import COMPARISON_ROWS as ROWS
from traj5455_ros.core import trajectory_metrics
from traj5455_ros.core.timing import plan_min_time
from traj5455_ros.share import config_file

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PICK = config_file("pick_and_place.yaml")
SMALL = {
    "joint_names": ["a", "z"],
    "positions": [[0.0, 0.0], [0.3, 0.1], [0.5, -0.2], [0.4, 0.0]],
    "limits": {"velocity": 0.5, "acceleration": 2.0, "jerk": 5.0},
}
# The paper counts 10, 8 and 2 jerk discontinuities for SPL3J, 434 and 445 on its eight
# via points, none for 5455 and BSPL5J; 545 keeps the step to rest at the end.
PAPER_STEPS = {"spl3j": 10, "434": 8, "445": 2, "5455": 0, "bspl5j": 0, "545": 1, "5555": 0}


@pytest.fixture(scope="module")
def pick_document():
    """compare --json of the shipped pick & place, planned once for the module."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["compare", str(PICK), "--json"]) == 0
    return json.loads(out.getvalue())


def test_json_has_every_method_with_metrics_of_its_minimum_time_plan(pick_document):
    assert pick_document["case"] == "pick_and_place" and pick_document["units"] == "m"
    results = pick_document["results"]
    assert [r["method"] for r in results] == list(DEFAULT_METHODS)
    case = load_case_file(PICK)
    for result in results:
        plan = plan_min_time(case.positions, case.limits, result["method"])
        expected = trajectory_metrics(plan.trajectory)
        assert result["execution_time"] == pytest.approx(plan.duration, rel=1e-12)
        assert result["execution_time"] == pytest.approx(sum(result["durations"]), rel=1e-12)
        assert result["rms_acceleration"] == pytest.approx(expected.rms_acceleration, rel=1e-9)
        assert result["acceleration_integral"] == pytest.approx(
            expected.acceleration_integral, rel=1e-9)
        assert result["jerk_discontinuities"] == PAPER_STEPS[result["method"]]
        assert result["peak_jerk"] <= 2.4 * (1 + 1e-9)
        rests = result["end_jerk"] <= 1e-9 * result["peak_jerk"]
        assert rests == (result["method"] in ("5455", "bspl5j", "5555"))


def test_table_has_the_papers_rows_and_a_column_per_method(cli, pick_document):
    run = cli("compare", PICK)
    assert run.code == 0 and run.err == ""
    lines = run.out.splitlines()
    header = next(line for line in lines if line.startswith("pick_and_place"))
    assert header.split()[-len(DEFAULT_METHODS):] == list(DEFAULT_METHODS)
    by_method = {r["method"]: r for r in pick_document["results"]}
    time_row = next(line for line in lines if line.startswith("execution time [s]"))
    assert time_row.split()[-len(DEFAULT_METHODS):] == [
        f"{by_method[m]['execution_time']:.3f}" for m in DEFAULT_METHODS]
    steps_row = next(line for line in lines if line.startswith("jerk discontinuities"))
    assert steps_row.split()[-len(DEFAULT_METHODS):] == [str(PAPER_STEPS[m])
                                                         for m in DEFAULT_METHODS]
    for label in ("execution time [s]", "RMS acc. [m/s²]", "∫acc² [m²/s³]",
                  "peak jerk [m/s³]", "end jerk [m/s³]"):
        assert any(line.startswith(label) for line in lines), label


def test_methods_option_chooses_and_orders_the_columns(cli, case_file):
    document = cli("compare", case_file(SMALL), "--json", "--methods", "5455", "434",
                   "5455").json()
    assert [r["method"] for r in document["results"]] == ["5455", "434"]


def test_a_method_that_cannot_plan_the_case_is_shown_as_na_with_the_reason(cli, case_file):
    path = case_file(SMALL | {"start": {"jerk": [0.5, 0.0]}})
    run = cli("compare", path, "--methods", "434", "5455")
    assert run.code == 0
    time_row = next(line for line in run.out.splitlines() if line.startswith("execution"))
    assert time_row.split()[-2] == "n/a"
    assert "434: n/a: start.jerk" in run.out
    document = cli("compare", path, "--methods", "434", "5455", "--json").json()
    assert "start.jerk" in document["results"][0]["error"]
    assert document["results"][0]["infeasible"] is False
    assert document["results"][1]["execution_time"] > 0


def test_no_method_planning_is_one_line_with_every_reason(cli, case_file):
    run = cli("compare", case_file(SMALL | {"start": {"jerk": 0.5}}), "--methods", "434",
              "445")
    run.assert_one_line_error(2, "434: start.jerk", "445: start.jerk")
    infeasible = cli("compare", case_file(SMALL | {"start": {"velocity": 0.9}}, "fast.yaml"))
    assert infeasible.code == 1 and "start.velocity" in infeasible.err


def test_plot_draws_one_axis_by_name_or_index(cli, case_file, tmp_path):
    pytest.importorskip("matplotlib")
    path = case_file(SMALL)
    for axis in (None, "a", "1"):
        png = tmp_path / f"compare_{axis}.png"
        options = ["--plot", png] + (["--axis", axis] if axis else [])
        run = cli("compare", path, "--methods", "5455", "spl3j", *options)
        assert run.code == 0, run.err
        assert png.read_bytes()[:8] == PNG_SIGNATURE


BAD_INPUT = {
    "repetitive case": (lambda write: ["compare", config_file("repetitive.yaml")], "cycle"),
    "unknown method": (lambda write: ["compare", write(SMALL), "--methods", "9"], "--methods"),
    "no methods": (lambda write: ["compare", write(SMALL), "--methods"], "--methods"),
    "unknown axis": (lambda write: ["compare", write(SMALL), "--plot", "p.png", "--axis", "q"],
                     "--axis"),
    "axis index out of range": (lambda write: ["compare", write(SMALL), "--plot", "p.png",
                                               "--axis", "2"], "--axis"),
    "axis without plot": (lambda write: ["compare", write(SMALL), "--axis", "a"], "--axis"),
    "ragged rows": (lambda write: ["compare", write(SMALL | {"positions": [[0, 0], [1]]})],
                    "positions[1]"),
    "plot in a missing directory": (lambda write: ["compare", write(SMALL), "--plot",
                                                   "/nonexistent/dir/p.png"], "--plot"),
}


@pytest.mark.parametrize("argv, field", BAD_INPUT.values(), ids=BAD_INPUT.keys())
def test_bad_input_exits_2_with_one_line_naming_the_field(cli, case_file, argv, field):
    pytest.importorskip("matplotlib")
    cli(*argv(case_file)).assert_one_line_error(2, field)


def test_table_and_json_agree_on_every_row(cli, pick_document):
    # every printed figure is the JSON value in the table's format
    run = cli("compare", PICK)
    lines = run.out.splitlines()
    keys = ("execution_time", "rms_acceleration", "acceleration_integral", "peak_jerk",
            "jerk_discontinuities", "end_jerk")
    for (label, _, fmt), key in zip(ROWS, keys):
        prefix = label.split(" [")[0]
        row = next(line for line in lines if line.startswith(prefix))
        cells = row.split()[-len(DEFAULT_METHODS):]
        assert cells == [fmt.format(r[key]) for r in pick_document["results"]], label
    assert np.isfinite([r["rms_jerk"] for r in pick_document["results"]]).all()
