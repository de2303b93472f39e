"""Hostile case files and options: exit 2 with one line naming the field, or a plan;
never exit 70, a traceback or a warning (the long run: benchmarks/fuzz_requests.py)."""

import os
import warnings

import numpy as np
import pytest
from hostile_inputs import hostile_case_file, names_a_field

BASE = ("joint_names: [x]\nlimits: {velocity: 1, acceleration: 1, jerk: 1}\n")
REPETITIVE = ("joint_names: [x]\nlimits: {velocity: 1, acceleration: 1, jerk: 1}\n"
              "speed_up: [[0], [1]]\ncycle: [[1], [2], [1]]\nslow_down: [[1], [0]]\n")

# (the finding of issue 14, the case file, words of the one-line reason)
FINDINGS = {
    "method a list": (BASE + "method: [5455]\npositions: [[0], [1]]\n",
                      ["method: choose one of", "got a list of 1"]),
    "method a mapping": (BASE + "method: {a: 1}\npositions: [[0], [1]]\n",
                         ["method: choose one of", "got a mapping"]),
    "method a set": (BASE + "method: !!set {a, b}\npositions: [[0], [1]]\n",
                     ["method: choose one of", "got a set"]),
    "complex key": (BASE + "? [a, b]\n: 1\npositions: [[0], [1]]\n",
                    ["not valid YAML: line 3, column 3: a key must be a name"]),
    "400-digit position": (BASE + f"positions: [[0], [{'9' * 400}]]\n",
                           ["positions[1][0]: must be finite, got an integer of 400 digits"]),
    "400-digit limit": (BASE.replace("velocity: 1", "velocity: " + "9" * 400)
                        + "positions: [[0], [1]]\n", ["limits.velocity: must be finite"]),
    "5000-digit int": (BASE + f"positions: [[0], [{'9' * 5000}]]\n",
                       ["line 3, column 19: an integer of 5000 digits is too long"]),
    "repetitions 10**20": (REPETITIVE + "repetitions: 100000000000000000000\n",
                           ["repetitions: must be an integer ≥ 1 and ≤ 10000"]),
    "nesting 5000 deep": (BASE + "positions: " + "[" * 5000 + "]" * 5000 + "\n",
                          ["not valid YAML: line 3, column 111: nested deeper than 100"]),
    "lone surrogate": (BASE.replace("[x]", '["\\ud83d"]') + "positions: [[0], [1]]\n",
                       ["joint_names[0]: holds U+D83D, half of a UTF-16 surrogate pair"]),
    "positions 1e300": (BASE + "positions: [[0], [1e300]]\n",
                        ["positions: must be at most 1e+100 in magnitude", "got 1e+300"]),
}


@pytest.mark.parametrize("finding", FINDINGS)
def test_each_finding_is_exit_2_naming_the_field(cli, case_file, finding):
    text, words = FINDINGS[finding]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = cli("plan", case_file(text))
    result.assert_one_line_error(2, *words)


def test_a_surrogate_pair_is_the_character_it_spells(cli, case_file):
    # "\ud83d\ude00" is how JSON (and YAML, its superset) escapes U+1F600
    result = cli("plan", case_file(BASE.replace("[x]", '["\\ud83d\\ude00"]')
                                   + "positions: [[0], [1]]\n"), "--json")
    assert result.code == 0, result.err
    assert result.json()["joint_names"] == ["\N{GRINNING FACE}"]


def test_a_plot_file_matplotlib_cannot_write_is_refused_before_planning(cli, case_file):
    pytest.importorskip("matplotlib")
    result = cli("plan", case_file(BASE + "positions: [[0], [1]]\n"), "--plot",
                 "x.notanimage")
    result.assert_one_line_error(2, "--plot: cannot write x.notanimage",
                                 ".notanimage is not an image format", "png")


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_an_endless_file_is_refused_after_16_mib(cli):
    cli("plan", "/dev/zero").assert_one_line_error(2, "/dev/zero: larger than 16 MiB")


@pytest.mark.parametrize("command", ["plan", "compare"])
def test_hostile_case_files_keep_the_contract(cli, tmp_path, command):
    """Sixty generated case files per command: a plan, or one line naming the field."""
    rng = np.random.default_rng(14 + len(command))
    path = tmp_path / "case.yaml"
    for _ in range(60):
        description, data = hostile_case_file(rng)
        path.write_bytes(data)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            result = cli(command, path)
        context = f"{description}: exit {result.code}: {result.err}"
        assert result.code in (0, 1, 2), context
        if result.code:
            result.assert_one_line_error(result.code)
            reason = result.err.rstrip("\n").split(": error: ", 1)[1]
            assert names_a_field(reason.removeprefix(f"{path}: ")), context
        else:
            assert result.err == "", context


PARAMETER_FILES = {
    "400-digit rate": ("--planner-config", "traj5455_planner:\n  ros__parameters:\n"
                       f"    publish_rate: {'9' * 400}\n", "publish_rate: must be finite"),
    "400-digit window": ("--planner-config", "traj5455_planner:\n  ros__parameters:\n"
                         f"    window_size: {'9' * 400}\n", "window_size: 99999"),
    "400-digit bandwidth": ("--gantry-config", "traj5455_gantry:\n  ros__parameters:\n"
                            f"    servo_bandwidth: [{'9' * 400}]\n",
                            "servo_bandwidth[0]: must be finite"),
    "nesting 5000 deep": ("--gantry-config", "a: " + "[" * 5000 + "]" * 5000 + "\n",
                          "--gantry-config: "),
}


@pytest.mark.parametrize("name", PARAMETER_FILES)
def test_hostile_parameter_files_are_exit_2_naming_the_parameter(cli, case_file, tmp_path,
                                                                 name):
    option, text, words = PARAMETER_FILES[name]
    parameters = tmp_path / "parameters.yaml"
    parameters.write_text(text, encoding="utf-8")
    case = case_file(BASE + "positions: [[0], [1]]\n")
    cli("simulate", case, option, parameters).assert_one_line_error(2, words)
