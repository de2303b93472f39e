"""Generators of hostile planner requests and case files, and the error contract they test.

A hostile input is a valid one with one field (or the file's bytes) replaced by a value
drawn from a catalogue of what breaks parsers and numerics: huge and tiny numbers, Python
ints beyond every float, text and complex numbers, containers where scalars belong, deep
nesting, YAML tags and complex keys, lone UTF-16 surrogates, invalid UTF-8. The contract:
the input plans, or it is refused with one line that names the field (PlanningError in
the API, exit 2 in the CLI; exit 1 for a well-formed infeasible case), never another
exception, a traceback, a warning or exit 70. Used by test/core/test_errors.py and
test/cli/test_hostile_case_files.py (a few hundred draws) and by
benchmarks/fuzz_requests.py (as many as asked).
"""

from __future__ import annotations

import json
import re

import numpy as np

from traj5455_ros.core import BoundaryState, Limits

# values that once escaped the contract, or are built to: (description, value)
HOSTILE_NUMBERS = (
    ("int 1e309", 10**309), ("int -1e400", -10**400), ("int 1e20", 10**20),
    ("1e300", 1e300), ("-1e300", -1e300), ("1e-300", 1e-300), ("5e-324", 5e-324),
    ("nan", float("nan")), ("inf", float("inf")), ("zero", 0.0), ("negative", -1.0),
    ("text number", "1.5"), ("text", "fast"), ("complex", 1 + 1j), ("none", None),
    ("bool", True), ("empty list", []), ("nested list", [[1.0]]), ("dict", {"a": 1}),
    ("set", {1, 2}), ("object", object()), ("complex array", np.array([1j])),
)

API_FIELDS = ("positions", "limits.velocity", "limits.acceleration", "limits.jerk",
              "start.velocity", "start.acceleration", "start.jerk", "end.velocity",
              "end.acceleration", "end.jerk", "initial_durations", "durations", "method",
              "cost", "time_weight", "jerk_weight", "repetitions", "t", "derivative")


def _random_points(rng: np.random.Generator, count: int, joints: int) -> list:
    return np.round(rng.uniform(-1, 1, (count, joints)), 3).tolist()


def hostile_request(rng: np.random.Generator) -> tuple[str, str, dict]:
    """(description, function name, keyword arguments) of one call of the core API with
    one hostile field; function is plan_min_time, interpolate, plan_repetitive or
    evaluate (Trajectory.evaluate of a valid interpolation)."""
    joints = int(rng.integers(1, 4))
    points = _random_points(rng, int(rng.integers(2, 6)), joints)
    field = API_FIELDS[rng.integers(len(API_FIELDS))]
    name, value = HOSTILE_NUMBERS[rng.integers(len(HOSTILE_NUMBERS))]
    if rng.random() < 0.3 and not isinstance(value, (str, dict, set, type(None))):
        # the hostile value inside an otherwise good array: one entry of many
        if field == "positions":
            value = [row[:] for row in points]
            value[int(rng.integers(len(points)))][int(rng.integers(joints))] = \
                HOSTILE_NUMBERS[rng.integers(3)][1]
            name = f"one huge int among {len(points)}x{joints}"
    limits = {"velocity": 1.0, "acceleration": 2.0, "jerk": 4.0}
    states = {"start": {}, "end": {}}
    kwargs: dict = {}
    if "." in field and field.split(".")[0] in ("limits", "start", "end"):
        group, quantity = field.split(".")
        (limits if group == "limits" else states[group])[quantity] = value
    if field == "positions":
        points = value
    function = {"durations": "interpolate", "repetitions": "plan_repetitive",
                "t": "evaluate", "derivative": "evaluate"}.get(field, "plan_min_time")
    if function == "plan_min_time":
        kwargs = dict(positions=points, limits=Limits(**limits),
                      method=str(rng.choice(["5455", "5555", "545", "spl3j"])),
                      start=BoundaryState(**states["start"]), end=BoundaryState(**states["end"]))
        if field == "method":
            kwargs["method"] = value
        elif field == "cost":
            kwargs["cost"] = value
        elif field in ("time_weight", "jerk_weight"):
            kwargs.update(cost="time_jerk", **{field: value})
        elif field == "initial_durations":
            kwargs["initial_durations"] = [value] * (len(points) - 1) \
                if not isinstance(value, list) else value
        elif field.startswith(("start", "end")):
            kwargs["method"] = "5555"
    elif function == "interpolate":
        kwargs = dict(positions=points, durations=[value] * (len(points) - 1))
    elif function == "plan_repetitive":
        kwargs = dict(speed_up=[[0.0], [0.1]], cycle=[[0.1], [0.3], [0.1]],
                      slow_down=[[0.1], [0.0]], repetitions=value,
                      limits=Limits(1.0, 2.0, 4.0), method="5555")
    else:
        kwargs = dict(positions=points, durations=[1.0] * (len(points) - 1),
                      t=value if field == "t" else 0.5,
                      derivative=value if field == "derivative" else 1)
    return f"{field} = {name}", function, kwargs


VALID_CASE = {
    "name": "hostile", "units": "m", "method": "5555", "joint_names": ["x", "y"],
    "positions": [[0.0, 0.0], [0.1, 0.05], [0.3, 0.2]],
    "limits": {"velocity": 0.5, "acceleration": 2.0, "jerk": 4.0},
    "start": {"velocity": 0.0}, "end": {"acceleration": 0.0},
}
VALID_REPETITIVE = {
    "joint_names": ["x"], "repetitions": 3, "speed_up": [[0.0], [0.1]],
    "cycle": [[0.1], [0.3], [0.1]], "slow_down": [[0.1], [0.0]],
    "limits": {"velocity": 0.5, "acceleration": 2.0, "jerk": 4.0},
}
# YAML spellings of hostile values (each a flow-style value)
HOSTILE_YAML = (
    "[5455]", "{a: 1}", "!!set {a, b}", "9" * 400, "-" + "9" * 400, "9" * 5000,
    "100000000000000000000", "1e300", "-1e300", "1e-300", "1e999", ".nan", "-.inf",
    "0", "-1", "true", "null", "''", '"\\ud83d"', '"\\ud83d\\ude00"', '"\\ude00x"',
    "!!binary aGVsbG8=", "2001-12-14", "!!timestamp 2001-12-14t21:59:43.10-05:00",
    "[" * 5000 + "]" * 5000, "{a: " * 3000 + "1" + "}" * 3000, "&a [*a]", "*undefined",
    "!!python/object:os.system ls", "!!omap [a: 1]", "0x7fffffffffffffffffff", "1:2:3:4",
    "[1, [2, [3]]]", '"' + "x" * 10000 + '"', "[" + ", ".join(["1e300"] * 50) + "]",
)
# whole files: (description, bytes)
HOSTILE_FILES = (
    ("empty", b""), ("nul bytes", b"\x00" * 64), ("invalid utf-8", b"name: \xff\xfe\n"),
    ("a list", b"[1, 2, 3]\n"), ("a scalar", b"5455\n"),
    ("complex key", b"? [a, b]\n: 1\njoint_names: [x]\n"),
    ("mapping key", b"? {a: 1}\n: 1\n"), ("duplicate key", b"name: a\nname: b\n"),
    ("billion laughs", b"a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
     + b"".join(b"%c: &%c [" % (98 + i, 98 + i) + b", ".join([b"*%c" % (97 + i)] * 9) + b"]\n"
                for i in range(8))),
    ("tab indentation", b"limits:\n\tvelocity: 1\n"),
    ("utf-16 with bom", "joint_names: [x]".encode("utf-16")),
)


def _yaml_document(document: dict, hostile: dict[str, str]) -> str:
    """``document`` as YAML, each key of ``hostile`` given the raw YAML text instead."""
    lines = []
    for key, value in document.items():
        text = hostile.get(key, json.dumps(value))
        lines.append(f"{key}: {text}")
    return "\n".join(lines) + "\n"


def hostile_case_file(rng: np.random.Generator) -> tuple[str, bytes]:
    """(description, contents) of one case file with one hostile part."""
    roll = rng.random()
    if roll < 0.1:
        name, data = HOSTILE_FILES[rng.integers(len(HOSTILE_FILES))]
        return name, data
    base = dict(VALID_REPETITIVE if roll < 0.3 else VALID_CASE)
    text = HOSTILE_YAML[rng.integers(len(HOSTILE_YAML))]
    path = list(base)[rng.integers(len(base))]
    if roll < 0.6 or not isinstance(base[path], (list, dict)):
        return f"{path}: {text[:40]}", _yaml_document(base, {path: text}).encode("utf-8")
    # deeper: one entry of a list or a mapping
    inner = base[path]
    if isinstance(inner, dict):
        key = list(inner)[rng.integers(len(inner))] if inner else "velocity"
        entries = [f"{k}: {text if k == key else json.dumps(v)}" for k, v in inner.items()]
        where = f"{path}.{key}"
        raw = "{" + ", ".join(entries or [f"{key}: {text}"]) + "}"
    else:
        index = int(rng.integers(len(inner)))
        entries = [text if i == index else json.dumps(v) for i, v in enumerate(inner)]
        if isinstance(inner[index], list) and rng.random() < 0.5:
            row = list(inner[index])
            column = int(rng.integers(len(row)))
            entries[index] = "[" + ", ".join(text if j == column else json.dumps(v)
                                             for j, v in enumerate(row)) + "]"
            index = f"{index}][{column}"
        where = f"{path}[{index}]"
        raw = "[" + ", ".join(entries) + "]"
    return f"{where}: {text[:40]}", _yaml_document(base, {path: raw}).encode("utf-8")


CASE_FIELDS = ("name", "units", "method", "joint_names", "positions", "limits", "start",
               "end", "speed_up", "cycle", "slow_down", "repetitions")
# what may come first in a one-line reason: a field (with indices and sub-keys), or, for
# the file as a whole, what is wrong with it
_NAMES = CASE_FIELDS + ("durations", "initial_durations", "t", "derivative", "cost",
                        "cost_options", "time_weight", "jerk_weight")
_FIELD = r"(?:" + "|".join(_NAMES) + r")(?:\[-?\d+\])*(?:\.\w+)?(?:\[-?\d+\])*"
_FILE_PROBLEMS = (r"not valid YAML: line \d+, column \d+", r"larger than", "cannot read it",
                  "must be a mapping", "no such file", r"unknown key", r"missing")
NAMED_REASON = re.compile(
    rf"^(?:.*?: )?(?:{_FIELD}(?:, {_FIELD})*(?: \([^)]*\))?: |{'|'.join(_FILE_PROBLEMS)})")


def names_a_field(reason: str) -> bool:
    """Whether a one-line reason starts with the field it is about (after the source)."""
    return "\n" not in reason and NAMED_REASON.match(reason) is not None


def call_api(function: str, kwargs: dict):
    """Run one hostile_request's call."""
    from traj5455_ros import core
    if function == "evaluate":
        trajectory = core.interpolate(kwargs["positions"], kwargs["durations"])
        return trajectory.evaluate(kwargs["t"], kwargs["derivative"])
    return getattr(core, function)(**kwargs)
