"""``traj5455 plan``: JSON, summary, CSV and PNG outputs checked against the planner;
the bad-input catalog of the command line."""

import shutil
import subprocess
import sys

import numpy as np
import pytest

from traj5455_ros.cases.case_file import load_case_file
from traj5455_ros.core import Limits, plan_min_time, plan_repetitive
from traj5455_ros.share import config_file

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PICK = config_file("pick_and_place.yaml")
SMALL = {
    "joint_names": ["a", "b"],
    "positions": [[0.0, 0.0], [0.3, 0.1], [0.5, -0.2], [0.4, 0.0]],
    "limits": {"velocity": [0.5, 0.4], "acceleration": 2.0, "jerk": 5.0},
}


def test_json_matches_the_planner_and_respects_the_limits(cli):
    run = cli("plan", PICK, "--json")
    assert run.code == 0 and run.err == ""
    document = run.json()
    assert {"method", "total_time", "durations", "peaks", "compute_seconds"} <= set(document)
    case = load_case_file(PICK)
    plan = plan_min_time(case.positions, case.limits, "5455")
    assert document["method"] == "5455" and document["cost"] == "time"
    assert document["joint_names"] == ["x", "y", "z"]
    assert np.allclose(document["durations"], plan.durations, rtol=1e-12, atol=0)
    assert document["total_time"] == pytest.approx(sum(document["durations"]), rel=1e-12)
    assert document["compute_seconds"] > 0
    limits = case.limits.per_joint(3)
    for order, name in enumerate(("velocity", "acceleration", "jerk")):
        assert np.allclose(document["peaks"][name], getattr(plan.trajectory.peaks(), name))
        assert np.all(np.array(document["peaks"][name]) <= limits[order] * (1 + 1e-9))
    # minimum time: some limit is reached
    assert document["peak_ratio"] == pytest.approx(1.0, abs=1e-6)


def test_method_comes_from_the_option_then_the_case_then_5455(cli, case_file):
    path = case_file(SMALL | {"method": "434"})
    assert cli("plan", path, "--json").json()["method"] == "434"
    assert cli("plan", path, "--json", "--method", "bspl5j").json()["method"] == "bspl5j"
    assert cli("plan", case_file(SMALL, "plain.yaml"), "--json").json()["method"] == "5455"


def test_time_jerk_cost_is_slower_than_minimum_time(cli, case_file):
    path = case_file(SMALL)
    fastest = cli("plan", path, "--json").json()
    smooth = cli("plan", path, "--json", "--cost", "time_jerk").json()
    assert smooth["cost"] == "time_jerk"
    assert smooth["total_time"] > fastest["total_time"] * (1 + 1e-6)


def test_summary_shows_total_time_durations_and_each_joints_peaks(cli):
    document = cli("plan", PICK, "--json").json()
    run = cli("plan", PICK)
    assert run.code == 0
    lines = run.out.splitlines()
    assert f"total time: {document['total_time']:.4f} s" in run.out
    durations = next(line for line in lines if line.startswith("segment durations"))
    assert durations.split(":")[1].split() == [f"{d:.4f}" for d in document["durations"]]
    for name in ("x", "y", "z"):
        row = next(line for line in lines if line.split()[0] == name)
        assert row.count("%") == 3        # velocity, acceleration, jerk against the limits
    assert "jerk [m/s³]" in run.out


def test_repetitive_case_is_planned_in_three_phases(cli):
    path = config_file("repetitive.yaml")
    document = cli("plan", path, "--json").json()
    case = load_case_file(path)
    task = plan_repetitive(case.speed_up, case.cycle, case.slow_down, case.repetitions,
                           case.limits, case.method)
    assert document["method"] == "5455"
    assert document["total_time"] == pytest.approx(task.duration, rel=1e-12)
    phases = document["phases"]
    assert [p["name"] for p in phases] == ["speed_up", "cycle", "slow_down"]
    assert [p["repetitions"] for p in phases] == [1, 10, 1]
    assert [p["via_points"] for p in phases] == [3, 6, 3]
    assert document["total_time"] == pytest.approx(
        sum(p["total_time"] * p["repetitions"] for p in phases), rel=1e-12)
    speed_up, cycle, slow_down = (p["durations"] for p in phases)
    assert np.allclose(document["durations"], speed_up + cycle * 10 + slow_down, rtol=1e-12)
    assert document["peak_ratio"] <= 1 + 1e-9
    summary = cli("plan", path).out
    assert f"cycle: 6 via points, {phases[1]['total_time']:.4f} s x 10 = " in summary
    assert "segment durations" not in summary


def test_csv_samples_the_trajectory_at_the_rate(cli, case_file, tmp_path):
    path, csv = case_file(SMALL), tmp_path / "samples.csv"
    document = cli("plan", path, "--json", "--csv", csv, "--rate", "200").json()
    header = csv.read_text().splitlines()[0].split(",")
    assert header == ["t"] + [f"{q}.{j}" for q in ("position", "velocity", "acceleration", "jerk")
                              for j in ("a", "b")]
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    total = document["total_time"]
    expected_times = np.arange(int(np.floor(total * 200)) + 1) / 200
    if total - expected_times[-1] > 1e-9:
        expected_times = np.append(expected_times, total)
    assert np.allclose(table[:, 0], expected_times, rtol=0, atol=1e-9)
    plan = plan_min_time(SMALL["positions"], Limits(**SMALL["limits"]))
    for order in range(4):
        got = table[:, 1 + 2 * order: 3 + 2 * order]
        expected = plan.trajectory.evaluate(table[:, 0], order)
        assert np.allclose(got, expected, rtol=1e-8, atol=1e-9 * max(1, np.abs(expected).max()))
    assert np.allclose(table[0, 1:3], SMALL["positions"][0], atol=1e-9)
    assert np.allclose(table[-1, 1:3], SMALL["positions"][-1], atol=1e-9)


def test_csv_defaults_to_one_kilohertz(cli, case_file, tmp_path):
    csv = tmp_path / "k.csv"
    run = cli("plan", case_file(SMALL), "--csv", csv)
    assert run.code == 0 and f"at 1000 Hz to {csv}" in run.out
    times = np.loadtxt(csv, delimiter=",", skiprows=1, usecols=0)
    assert np.allclose(np.diff(times)[:-1], 1e-3)


def test_plot_writes_a_png(cli, tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "plan.png"
    run = cli("plan", PICK, "--plot", png)
    assert run.code == 0 and f"wrote {png}" in run.out
    assert png.read_bytes()[:8] == PNG_SIGNATURE


def hide_matplotlib(monkeypatch):
    for module in ("matplotlib", "matplotlib.figure", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, module, None)     # import now raises ImportError


def test_plot_without_matplotlib_says_how_to_install_it(cli, tmp_path, monkeypatch):
    hide_matplotlib(monkeypatch)
    run = cli("plan", PICK, "--plot", tmp_path / "p.png")
    run.assert_one_line_error(2, "--plot", "pip install traj5455_ros[plot]")
    assert not (tmp_path / "p.png").exists()


def test_infeasible_start_state_exits_1_with_the_reason(cli, case_file):
    path = case_file(SMALL | {"start": {"velocity": [0.9, 0.0]}})
    run = cli("plan", path)
    run.assert_one_line_error(1, "infeasible", "start.velocity")


def test_help_documents_every_option(cli):
    run = cli("plan", "--help")
    assert run.code == 0
    for option in ("--method", "--cost", "--json", "--csv", "--rate", "--plot", "CASE.yaml",
                   "time_jerk", "time_energy", "exit status", "case file format"):
        assert option in run.out


# (argv, given the tmp_path-writing fixture; text that must name the field)
def argv_with_document(document, *options):
    return lambda write: ["plan", write(document), *options]


BAD_INPUT = {
    "no command": (lambda write: [], "COMMAND"),
    "unknown command": (lambda write: ["fly"], "invalid choice: 'fly'"),
    "missing case": (lambda write: ["plan"], "CASE.yaml"),
    "absent file": (lambda write: ["plan", "absent.yaml"], "absent.yaml: no such file"),
    "invalid yaml": (argv_with_document("positions: [[0, 0]"), "not valid YAML"),
    "missing key": (argv_with_document({k: v for k, v in SMALL.items() if k != "limits"}),
                    "limits: missing"),
    "ragged rows": (argv_with_document(SMALL | {"positions": [[0, 0], [1]]}), "positions[1]"),
    "non-number": (argv_with_document(SMALL | {"positions": [[0, 0], [1, "x"]]}),
                   "positions[1][1]"),
    "zero limit": (argv_with_document(SMALL | {"limits": {"velocity": 0, "acceleration": 1,
                                                          "jerk": 1}}), "limits.velocity"),
    "too few points": (argv_with_document(SMALL | {"positions": [[0, 0]]}), "positions"),
    "unknown key": (argv_with_document(SMALL | {"velocity": 1}), "velocity: unknown key"),
    "boolean joint name": (argv_with_document("joint_names: [x, true]\n"
                                              "positions: [[0, 0], [1, 1]]\n"
                                              "limits: {velocity: 1, acceleration: 1, "
                                              "jerk: 1}\n"), "joint_names[1]"),
    "jerk the method cannot impose": (
        argv_with_document(SMALL | {"start": {"jerk": 0.1}}, "--method", "434"), "start.jerk"),
    "unknown method": (argv_with_document(SMALL, "--method", "7777"), "--method"),
    "unknown cost": (argv_with_document(SMALL, "--cost", "fast"), "--cost"),
    "negative rate": (argv_with_document(SMALL, "--csv", "s.csv", "--rate", "-5"), "--rate"),
    "rate not a number": (argv_with_document(SMALL, "--csv", "s.csv", "--rate", "fast"),
                          "--rate"),
    "infinite rate": (argv_with_document(SMALL, "--csv", "s.csv", "--rate", "inf"), "--rate"),
    "absurd rate": (argv_with_document(SMALL, "--csv", "s.csv", "--rate", "1e9"), "--rate"),
    "csv in a missing directory": (
        argv_with_document(SMALL, "--csv", "/nonexistent/dir/s.csv"), "--csv"),
    "plot in a missing directory": (
        argv_with_document(SMALL, "--plot", "/nonexistent/dir/p.png"), "--plot"),
    "repetitive case with a method that cannot impose jerk": (
        lambda write: ["plan", config_file("repetitive.yaml"), "--method", "434"], "method"),
    "cost on a repetitive case": (
        lambda write: ["plan", config_file("repetitive.yaml"), "--cost", "time_jerk"],
        "--cost"),
}


@pytest.mark.parametrize("argv, field", BAD_INPUT.values(), ids=BAD_INPUT.keys())
def test_bad_input_exits_2_with_one_line_naming_the_field(cli, case_file, argv, field):
    if field == "--plot":
        pytest.importorskip("matplotlib")
    cli(*argv(case_file)).assert_one_line_error(2, field)


def test_installed_entry_point_runs_in_a_subprocess():
    executable = shutil.which("traj5455")
    if executable is None:
        pytest.skip("the traj5455 entry point is not installed (pip install -e .)")
    done = subprocess.run([executable, "plan", str(PICK), "--json"], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert '"method": "5455"' in done.stdout
    bad = subprocess.run([sys.executable, "-m", "traj5455_ros.cli", "plan", "absent.yaml"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "no such file" in bad.stderr and "Traceback" not in bad.stderr
