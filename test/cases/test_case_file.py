"""Case files: the shipped cases, the YAML reading rules, and the bad-input catalog."""

import json

import numpy as np
import pytest

from traj5455_ros.cases.case_file import (CASE_KEYS, REPETITIVE_KEYS, Case, CaseFileError,
                                            RepetitiveCase, load_case_file, parse_case)
from traj5455_ros.core import METHODS
from traj5455_ros.share import config_file

PAPER_LIMITS = (0.225, 2.4, 2.4)    # m/s, m/s², m/s³ on every axis (the paper's Table 1)

VALID = {
    "name": "tiny",
    "joint_names": ["x", "y"],
    "positions": [[0.0, 0.0], [0.1, 0.2], [0.3, 0.1]],
    "limits": {"velocity": 0.2, "acceleration": [1.0, 2.0], "jerk": 3.0},
}
REPETITIVE = {
    "joint_names": ["a"],
    "speed_up": [[0.0], [0.5]],
    "cycle": [[0.5], [1.0], [0.5]],
    "slow_down": [[0.5], [0.0]],
    "repetitions": 3,
    "limits": {"velocity": 1, "acceleration": 1, "jerk": 1},
}
DELETE = object()


def changed(base: dict, **changes) -> dict:
    document = json.loads(json.dumps(base))
    for key, value in changes.items():
        if value is DELETE:
            del document[key]
        else:
            document[key] = value
    return document


def write(tmp_path, text: str, name: str = "case.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("name, num_points", [("pick_and_place.yaml", 8), ("circle.yaml", 7)])
def test_shipped_comparison_cases_have_the_papers_shape_and_limits(name, num_points):
    case = load_case_file(config_file(name))
    assert isinstance(case, Case)
    assert case.joint_names == ("x", "y", "z") and case.units == "m"
    assert case.positions.shape == (num_points, 3)
    for quantity, limit in zip(("velocity", "acceleration", "jerk"), PAPER_LIMITS):
        assert np.all(getattr(case.limits, quantity) == limit)
    assert case.method is None


def test_shipped_circle_is_a_circle_in_a_plane_tilted_from_xy():
    points = load_case_file(config_file("circle.yaml")).positions
    centre = points[:-1].mean(axis=0)
    radii = np.linalg.norm(points - centre, axis=1)
    assert np.ptp(radii) < 1e-3 * radii.mean()         # four-decimal rounding in the file
    _, singular, vt = np.linalg.svd(points - centre)
    assert singular[2] < 1e-3 * singular[0]             # coplanar
    normal = vt[2]
    assert 0.2 < abs(normal[2]) < 0.95                  # neither XY nor vertical
    assert np.all(np.ptp(points, axis=0) > 0.1)         # every axis moves
    assert np.array_equal(points[0], points[-1])


def test_shipped_pick_and_place_lifts_travels_at_height_and_lowers():
    points = load_case_file(config_file("pick_and_place.yaml")).positions
    z = points[:, 2]
    assert z[0] == z[-1] == 0.0
    assert np.all(np.diff(z[:4]) > 0) and np.all(np.diff(z[4:]) < 0)
    assert np.all(points[1:-1, 2] >= 0.1)
    assert np.array_equal(points[0, :2], points[1, :2])     # straight up off the part
    assert np.array_equal(points[-2, :2], points[-1, :2])   # straight down onto the place


def test_shipped_repetitive_case_joins_its_phases():
    case = load_case_file(config_file("repetitive.yaml"))
    assert isinstance(case, RepetitiveCase)
    assert case.repetitions == 10 and case.method == "5455"
    assert np.array_equal(case.speed_up[-1], case.cycle[0])
    assert np.array_equal(case.cycle[0], case.cycle[-1])
    assert np.array_equal(case.slow_down[0], case.cycle[-1])


def test_valid_document_with_per_joint_values_and_boundary_states():
    document = changed(VALID, start={"velocity": [0.1, -0.1], "jerk": 0.5}, end={},
                       method="434", units="rad")
    case = parse_case(document, "doc")
    assert case.name == "tiny" and case.units == "rad" and case.method == "434"
    assert case.positions.dtype == float and case.positions.shape == (3, 2)
    assert np.array_equal(case.limits.acceleration, [1.0, 2.0])
    assert np.array_equal(case.limits.velocity, [0.2, 0.2])
    assert np.array_equal(case.start.velocity, [0.1, -0.1])
    assert np.array_equal(case.start.acceleration, [0.0, 0.0])
    assert np.array_equal(case.start.jerk, [0.5, 0.5])
    assert np.array_equal(case.end.jerk, [0.0, 0.0])


def test_json_is_read_as_yaml_and_the_name_defaults_to_the_file_stem(tmp_path):
    path = write(tmp_path, json.dumps(changed(VALID, name=DELETE)), "from_json.json")
    case = load_case_file(path)
    assert case.name == "from_json"
    assert np.array_equal(case.positions, VALID["positions"])


def test_yaml_1_2_scalars_names_stay_strings_and_exponents_are_numbers(tmp_path):
    text = """
joint_names: [y, n, on, no]
positions: [[0, 0, 0, 0], [1e-1, 2.5E2, -3e+0, .5e1]]
limits: {velocity: 1e0, acceleration: 2.4e3, jerk: 1_000}
method: 5455
"""
    case = load_case_file(write(tmp_path, text))
    assert case.joint_names == ("y", "n", "on", "no")
    assert np.array_equal(case.positions[1], [0.1, 250.0, -3.0, 5.0])
    assert np.array_equal(case.limits.acceleration, [2400.0] * 4)
    assert np.array_equal(case.limits.jerk, [1000.0] * 4)
    assert case.method == "5455"


def test_repetitive_document():
    case = parse_case(REPETITIVE, "doc")
    assert isinstance(case, RepetitiveCase)
    assert case.cycle.shape == (3, 1) and case.repetitions == 3 and case.method is None


# (document, field named in the message, words of the problem)
BAD_DOCUMENTS = {
    "not a mapping": ([1, 2], "", "must be a mapping"),
    "empty": (None, "", "must be a mapping"),
    "unknown key": (changed(VALID, speed=1), "speed", "allowed: " + ", ".join(CASE_KEYS)),
    "unknown repetitive key": (changed(REPETITIVE, positions=[]), "positions",
                               "allowed: " + ", ".join(REPETITIVE_KEYS)),
    "missing joint_names": (changed(VALID, joint_names=DELETE), "joint_names", "missing"),
    "empty joint_names": (changed(VALID, joint_names=[]), "joint_names", "at least one joint"),
    "joint_names not a list": (changed(VALID, joint_names="x"), "joint_names", "list of names"),
    "boolean joint name": (changed(VALID, joint_names=["x", True]), "joint_names[1]",
                           "quote"),
    "numeric joint name": (changed(VALID, joint_names=[1, "y"]), "joint_names[0]", "quote"),
    "blank joint name": (changed(VALID, joint_names=["x", " "]), "joint_names[1]",
                         "must not be empty"),
    "repeated joint name": (changed(VALID, joint_names=["x", "x"]), "joint_names",
                            "'x' is listed twice"),
    "missing positions": (changed(VALID, positions=DELETE), "positions", "missing"),
    "positions not a list": (changed(VALID, positions="0 0"), "positions", "list of via"),
    "too few points": (changed(VALID, positions=[[0, 0]]), "positions", "at least 2"),
    "ragged rows": (changed(VALID, positions=[[0, 0], [1, 2, 3]]), "positions[1]",
                    "has 3 values; joint_names has 2"),
    "row not a list": (changed(VALID, positions=[[0, 0], 5]), "positions[1]",
                       "list of 2 numbers"),
    "non-number": (changed(VALID, positions=[[0, "a"], [1, 2]]), "positions[0][1]",
                   "must be a number, got the string 'a'"),
    "boolean number": (changed(VALID, positions=[[0, True], [1, 2]]), "positions[0][1]",
                       "must be a number"),
    "null number": (changed(VALID, positions=[[0, None], [1, 2]]), "positions[0][1]",
                    "got nothing"),
    "infinite number": (changed(VALID, positions=[[0, float("inf")], [1, 2]]),
                        "positions[0][1]", "finite"),
    "missing limits": (changed(VALID, limits=DELETE), "limits", "missing"),
    "limits not a mapping": (changed(VALID, limits=[1, 2, 3]), "limits", "mapping"),
    "missing limit": (changed(VALID, limits={"velocity": 1, "acceleration": 1}),
                      "limits.jerk", "missing"),
    "unknown limit": (changed(VALID, limits={"velocity": 1, "acceleration": 1, "jerk": 1,
                                             "snap": 1}), "limits.snap", "allowed"),
    "zero limit": (changed(VALID, limits={"velocity": 1, "acceleration": 0, "jerk": 1}),
                   "limits.acceleration", "must be positive"),
    "negative per-joint limit": (changed(VALID, limits={"velocity": [1, -1],
                                                        "acceleration": 1, "jerk": 1}),
                                 "limits.velocity", "must be positive"),
    "wrong limit length": (changed(VALID, limits={"velocity": [1, 1, 1], "acceleration": 1,
                                                  "jerk": 1}), "limits.velocity",
                           "one value or 2"),
    "limit not a number": (changed(VALID, limits={"velocity": "fast", "acceleration": 1,
                                                  "jerk": 1}), "limits.velocity",
                           "must be a number"),
    "start not a mapping": (changed(VALID, start=[0, 0]), "start", "mapping"),
    "unknown start key": (changed(VALID, start={"speed": 1}), "start.speed", "allowed"),
    "wrong end length": (changed(VALID, end={"jerk": [1, 2, 3]}), "end.jerk",
                         "one value or 2"),
    "unknown method": (changed(VALID, method="7777"), "method", "choose one of "
                       + ", ".join(METHODS)),
    "name not a string": (changed(VALID, name=["a"]), "name", "must be a string"),
    "units not a string": (changed(VALID, units=1), "units", "must be a string"),
    "cycle not closed": (changed(REPETITIVE, cycle=[[0.5], [1.0], [0.6]]), "cycle[-1]",
                         "must equal cycle[0]"),
    "speed_up not joined": (changed(REPETITIVE, speed_up=[[0.0], [0.4]]), "speed_up[-1]",
                            "must equal cycle[0]"),
    "slow_down not joined": (changed(REPETITIVE, slow_down=[[0.4], [0.0]]), "slow_down[0]",
                             "must equal cycle[-1]"),
    "cycle too short": (changed(REPETITIVE, cycle=[[0.5], [0.5]]), "cycle", "at least 3"),
    "missing repetitions": (changed(REPETITIVE, repetitions=DELETE), "repetitions",
                            "missing"),
    "zero repetitions": (changed(REPETITIVE, repetitions=0), "repetitions", "integer ≥ 1"),
    "too many repetitions": (changed(REPETITIVE, repetitions=10**20), "repetitions",
                             "≤ 10000, got the number 100000000000000000000"),
    "fractional repetitions": (changed(REPETITIVE, repetitions=2.5), "repetitions",
                               "integer ≥ 1"),
    "boolean repetitions": (changed(REPETITIVE, repetitions=True), "repetitions",
                            "integer ≥ 1"),
}


@pytest.mark.parametrize("document, field, problem", BAD_DOCUMENTS.values(),
                         ids=BAD_DOCUMENTS.keys())
def test_bad_documents_name_the_field_and_the_problem(document, field, problem):
    with pytest.raises(CaseFileError) as caught:
        parse_case(document, "bad.yaml")
    assert caught.value.field == field
    assert problem in caught.value.problem
    assert str(caught.value).startswith(f"bad.yaml: {field}: " if field else "bad.yaml: ")
    assert "\n" not in str(caught.value)


BAD_FILES = {
    "syntax error": ("joint_names: [x, y\npositions: [[0, 0]]\n", "not valid YAML: line"),
    "duplicate key": ("joint_names: [x]\njoint_names: [y]\n",
                      "duplicate key 'joint_names'"),
    "tab indentation": ("limits:\n\tvelocity: 1\n", "not valid YAML"),
    "yaml true as a name": ("joint_names: [x, true]\npositions: [[0, 0], [1, 1]]\n"
                            "limits: {velocity: 1, acceleration: 1, jerk: 1}\n",
                            "joint_names[1]: must be a string, got the boolean true"),
}


@pytest.mark.parametrize("text, message", BAD_FILES.values(), ids=BAD_FILES.keys())
def test_bad_files_say_where_and_what(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(CaseFileError, match=None) as caught:
        load_case_file(path)
    assert message in str(caught.value)
    assert str(caught.value).startswith(str(path))
    assert "\n" not in str(caught.value)


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(CaseFileError, match="no such file"):
        load_case_file(tmp_path / "absent.yaml")
    with pytest.raises(CaseFileError, match="cannot read it"):
        load_case_file(tmp_path)                     # a directory
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(CaseFileError, match="cannot read it"):
        load_case_file(binary)
