"""Case files: a planning problem (via points, limits, boundary states) in YAML or JSON.

A via-point case::

    name: pick_and_place            # optional
    units: m                        # optional, used in printed tables
    method: "5455"                  # optional, default of the tools that read it
    joint_names: ['x', 'y', 'z']
    positions: [[0.0, 0.0, 0.0], [0.0, 0.0, 0.05], ...]     # N x J, N >= 2
    limits: {velocity: 0.225, acceleration: 2.4, jerk: 2.4} # scalar or one per joint
    start: {velocity: 0.0, acceleration: 0.0, jerk: 0.0}    # optional, default rest
    end: {...}                                              # optional, default rest

A repetitive case (the paper's three phases) replaces ``positions``, ``start`` and
``end`` with ``speed_up`` (from rest), ``cycle`` (first point = last point) and
``slow_down`` (to rest), each an N x J list; the last point of each phase is the first
of the next. ``repetitions`` (an integer ≥ 1) says how often the cycle runs.

Scalars are read with YAML 1.2's core schema rules where YAML 1.1 (PyYAML's default) is
a trap: only true/false are booleans, so joint names such as y, n, on or no stay
strings, and 2.4e3 is a number (YAML 1.1 reads it as a string). Names are still best
quoted, since other YAML readers (ROS parameter files among them) read y as a boolean;
a name that does arrive as a boolean or a number is refused with that advice.
Duplicate keys are an error rather than the last one silently winning, and so are keys
that are not names. A \\u escape pair (JSON's way to write a character beyond U+FFFF) is
read as that character. The file is at most 16 MiB and 100 levels deep.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from traj5455_ros.common.joints import joint_names_problem
from traj5455_ros.core import METHODS, BoundaryState, Limits
from traj5455_ros.core.errors import InputError
from traj5455_ros.core.inputs import brief
from traj5455_ros.core.limits import QUANTITIES
from traj5455_ros.core.repetitive import MAX_REPETITIONS

CASE_KEYS = ("name", "units", "method", "joint_names", "positions", "limits", "start", "end")
REPETITIVE_KEYS = ("name", "units", "method", "joint_names", "speed_up", "cycle", "slow_down",
                   "repetitions", "limits")
MIN_POINTS = {"positions": 2, "speed_up": 2, "cycle": 3, "slow_down": 2}
# A case of 100 000 via points of 6 joints is about 8 MiB of YAML; anything larger is
# not a case file (reading /dev/zero must end).
MAX_FILE_BYTES = 16 * 2**20
# A case is four levels deep; the YAML reader recurses once per level.
MAX_DEPTH = 100


class CaseFileError(InputError):
    """A case file that cannot be used; ``field`` is the offending key path ('' for the file)."""

    def __init__(self, source: str, field: str, problem: str):
        self.source, self.field, self.problem = source, field, problem
        super().__init__(f"{source}: {field}: {problem}" if field else f"{source}: {problem}")


@dataclass(frozen=True)
class Case:
    """A via-point planning problem; arrays are floats, positions (N, J)."""

    name: str
    joint_names: tuple[str, ...]
    positions: np.ndarray
    limits: Limits          # each field (J,)
    start: BoundaryState    # each field (J,)
    end: BoundaryState
    method: str | None
    units: str | None


@dataclass(frozen=True)
class RepetitiveCase:
    """Speed-up, a cycle repeated ``repetitions`` times, slow-down; each phase (N_i, J)."""

    name: str
    joint_names: tuple[str, ...]
    speed_up: np.ndarray
    cycle: np.ndarray
    slow_down: np.ndarray
    repetitions: int
    limits: Limits
    method: str | None
    units: str | None


class BoundedLoader(yaml.SafeLoader):
    """SafeLoader refusing nesting deeper than MAX_DEPTH and integers too long to read,
    with a mark, rather than a RecursionError or a ValueError."""

    _depth = 0

    def compose_node(self, parent, index):
        if self._depth >= MAX_DEPTH:
            raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} "
                                              "levels", self.peek_event().start_mark)
        self._depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_yaml_int(self, node):
        try:
            return super().construct_yaml_int(node)
        except ValueError:      # Python reads at most 4300 digits
            raise yaml.constructor.ConstructorError(
                None, None, f"an integer of {len(node.value)} digits is too long to read",
                node.start_mark) from None


BoundedLoader.add_constructor("tag:yaml.org,2002:int", BoundedLoader.construct_yaml_int)


class YamlFileError(InputError):
    """A file that is not readable YAML text; the message says where and what."""


def read_yaml(path, loader: type[BoundedLoader] = BoundedLoader):
    """The document in the YAML (or JSON) file at ``path``, or a one-line YamlFileError."""
    try:
        with open(path, "rb") as stream:
            data = stream.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise YamlFileError("no such file") from None
    except OSError as error:
        raise YamlFileError(f"cannot read it: {error.strerror or error}") from None
    if len(data) > MAX_FILE_BYTES:
        raise YamlFileError(f"larger than {MAX_FILE_BYTES // 2**20} MiB; a case or "
                            "parameter file is text of a few kB")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise YamlFileError(f"cannot read it: not UTF-8 text (byte {error.start}: "
                            f"{error.reason})") from None
    try:
        return yaml.load(text, Loader=loader)
    except yaml.YAMLError as error:
        raise YamlFileError(f"not valid YAML: {_yaml_problem(error, text)}") from None


class _CaseLoader(BoundedLoader):
    """BoundedLoader with YAML 1.2 booleans and exponent floats, refusing duplicate keys
    and keys that are not scalars."""


_CaseLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_CaseLoader.add_implicit_resolver("tag:yaml.org,2002:bool",
                                  re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                                  list("tTfF"))
# YAML 1.1 wants a dot and a signed exponent (2.4e+3); YAML 1.2 also reads 2.4e3 and 1e3.
_CaseLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def _construct_mapping(loader: _CaseLoader, node: yaml.MappingNode) -> dict:
    mapping = {}
    for key_node, value_node in node.value:
        if not isinstance(key_node, yaml.ScalarNode):
            raise yaml.constructor.ConstructorError(
                None, None, "a key must be a name, not a list or a mapping",
                key_node.start_mark)
        key = loader.construct_object(key_node, deep=True)
        if key in mapping:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark)
        mapping[key] = loader.construct_object(value_node, deep=True)
    return mapping


def _construct_text(loader: _CaseLoader, node: yaml.ScalarNode) -> str:
    text = loader.construct_scalar(node)
    if text.isascii():
        return text
    # "\ud83d\ude00" escapes the two UTF-16 halves of one character, as JSON writes it;
    # a lone half stays, for the field's check to refuse by name
    try:
        return text.encode("utf-16", "surrogatepass").decode("utf-16")
    except UnicodeDecodeError:
        return text


_CaseLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_CaseLoader.add_constructor("tag:yaml.org,2002:str", _construct_text)


def load_case_file(path) -> Case | RepetitiveCase:
    """Read and validate a case file; every problem is a CaseFileError naming the field."""
    source = str(path)
    try:
        document = read_yaml(path, _CaseLoader)
    except YamlFileError as error:
        raise CaseFileError(source, "", str(error)) from None
    return parse_case(document, source)


def parse_case(document, source: str = "<case>") -> Case | RepetitiveCase:
    """Validate an already parsed document (a dict, e.g. from JSON) into a case."""
    if not isinstance(document, dict):
        raise CaseFileError(source, "", "must be a mapping of case fields "
                            f"({', '.join(CASE_KEYS)}), got {_describe(document)}")
    repetitive = "cycle" in document
    allowed = REPETITIVE_KEYS if repetitive else CASE_KEYS
    checker = _Checker(source)
    checker.known_keys(document, "", allowed, "a repetitive case" if repetitive else "a case")
    joint_names = checker.joint_names(document)
    common = dict(name=checker.optional_string(document, "name", Path(source).stem),
                  joint_names=joint_names,
                  limits=checker.limits(document, len(joint_names)),
                  method=checker.method(document),
                  units=checker.optional_string(document, "units", None))
    if not repetitive:
        return Case(positions=checker.points(document, "positions", len(joint_names)),
                    start=checker.boundary(document, "start", len(joint_names)),
                    end=checker.boundary(document, "end", len(joint_names)), **common)
    phases = {field: checker.points(document, field, len(joint_names))
              for field in ("speed_up", "cycle", "slow_down")}
    checker.joined(phases)
    return RepetitiveCase(repetitions=checker.repetitions(document), **phases, **common)


def _yaml_problem(error: yaml.YAMLError, text: str) -> str:
    if isinstance(error, yaml.reader.ReaderError):      # a control character: no mark
        line = text.count("\n", 0, error.position)
        column = error.position - (text.rfind("\n", 0, error.position) + 1)
        return (f"line {line + 1}, column {column + 1}: character U+{error.character:04X} "
                "is not allowed in YAML")
    mark = getattr(error, "problem_mark", None)
    problem = getattr(error, "problem", None) or str(error)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
    return " ".join(f"{where}{problem}".split())


def _describe(value) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the string {brief(value)}"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, (int, float)):
        text = brief(value)
        return text if text.startswith("an integer of") else f"the number {text}"
    return f"a {type(value).__name__}"


_LARGEST_FLOAT = float(np.finfo(float).max)


class _Checker:
    """Field validators of one document; each raises CaseFileError naming the field."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, field: str, problem: str):
        raise CaseFileError(self.source, field, problem)

    def known_keys(self, mapping: dict, field: str, allowed, what: str) -> None:
        unknown = [key for key in mapping if key not in allowed]
        if unknown:
            self.fail(f"{field}{unknown[0]}" if field else str(unknown[0]),
                      f"unknown key in {what}; allowed: {', '.join(allowed)}")

    def required(self, mapping: dict, key: str, field: str | None = None):
        if key not in mapping:
            self.fail(field or key, "missing (required)")
        return mapping[key]

    def number(self, value, field: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(field, f"must be a number, got {_describe(value)}")
        if not (abs(value) <= _LARGEST_FLOAT):     # NaN, inf, or an int beyond every float
            self.fail(field, f"must be finite, got {_describe(value)}")
        return float(value)

    def text(self, value, field: str) -> str:
        if not isinstance(value, str):
            self.fail(field, f"must be a string, got {_describe(value)}")
        try:
            value.encode("utf-8")
        except UnicodeEncodeError as error:
            self.fail(field, f"holds U+{ord(value[error.start]):04X}, half of a UTF-16 "
                      "surrogate pair without its other half: not a character")
        return value

    def optional_string(self, document: dict, field: str, default):
        value = document.get(field, default)
        return None if value is None else self.text(value, field)

    def method(self, document: dict):
        value = document.get("method")
        if value is None:
            return None
        # an unquoted 5455 or 434 arrives as an integer: the method's name all the same
        if isinstance(value, int) and not isinstance(value, bool):
            value = str(value)
        if not isinstance(value, str) or value not in METHODS:
            self.fail("method", f"choose one of {', '.join(METHODS)}; got "
                      f"{_describe(value)}")
        return value

    def joint_names(self, document: dict) -> tuple[str, ...]:
        names = self.required(document, "joint_names")
        if not isinstance(names, list):
            self.fail("joint_names", f"must be a list of names, got {_describe(names)}")
        for index, name in enumerate(names):
            if not isinstance(name, str):
                self.fail(f"joint_names[{index}]",
                          f"must be a string, got {_describe(name)}: quote the name "
                          "(e.g. 'y'), since YAML reads some unquoted words and numbers "
                          "as booleans or numbers")
            self.text(name, f"joint_names[{index}]")
        problem = joint_names_problem(names)
        if problem:
            self.fail(f"joint_names{problem[0]}", problem[1])
        return tuple(names)

    def points(self, document: dict, field: str, num_joints: int) -> np.ndarray:
        rows = self.required(document, field)
        if not isinstance(rows, list):
            self.fail(field, f"must be a list of via points (each a list of {num_joints} "
                      f"numbers), got {_describe(rows)}")
        if len(rows) < MIN_POINTS[field]:
            self.fail(field, f"need at least {MIN_POINTS[field]} via points, got {len(rows)}")
        for index, row in enumerate(rows):
            if not isinstance(row, list):
                self.fail(f"{field}[{index}]", f"must be a list of {num_joints} numbers "
                          f"(one per joint), got {_describe(row)}")
            if len(row) != num_joints:
                self.fail(f"{field}[{index}]", f"has {len(row)} values; joint_names has "
                          f"{num_joints}")
        return np.array([[self.number(value, f"{field}[{index}][{joint}]")
                          for joint, value in enumerate(row)]
                         for index, row in enumerate(rows)])

    def per_joint(self, value, field: str, num_joints: int) -> np.ndarray:
        if isinstance(value, list):
            if len(value) != num_joints:
                self.fail(field, f"need one value or {num_joints} (one per joint), "
                          f"got {len(value)}")
            return np.array([self.number(v, f"{field}[{i}]") for i, v in enumerate(value)])
        return np.full(num_joints, self.number(value, field))

    def limits(self, document: dict, num_joints: int) -> Limits:
        table = self.required(document, "limits")
        if not isinstance(table, dict):
            self.fail("limits", "must be a mapping with velocity, acceleration and jerk, "
                      f"got {_describe(table)}")
        self.known_keys(table, "limits.", QUANTITIES, "limits")
        values = {}
        for name in QUANTITIES:
            field = f"limits.{name}"
            values[name] = self.per_joint(self.required(table, name, field), field,
                                          num_joints)
            if np.any(values[name] <= 0):
                self.fail(field, f"must be positive, got {values[name].min():g}")
        return Limits(**values)

    def boundary(self, document: dict, field: str, num_joints: int) -> BoundaryState:
        table = document.get(field, {})
        if not isinstance(table, dict):
            self.fail(field, "must be a mapping with any of velocity, acceleration, jerk, "
                      f"got {_describe(table)}")
        self.known_keys(table, f"{field}.", QUANTITIES, field)
        return BoundaryState(**{name: self.per_joint(table.get(name, 0.0), f"{field}.{name}",
                                                     num_joints) for name in QUANTITIES})

    def joined(self, phases: dict) -> None:
        links = (("speed_up", -1, "cycle", 0), ("cycle", -1, "cycle", 0),
                 ("slow_down", 0, "cycle", -1))
        for field, index, other, other_index in links:
            if not np.array_equal(phases[field][index], phases[other][other_index]):
                self.fail(f"{field}[{index}]",
                          f"must equal {other}[{other_index}] "
                          f"{phases[other][other_index].tolist()} (the phases join there), "
                          f"got {phases[field][index].tolist()}")

    def repetitions(self, document: dict) -> int:
        value = self.required(document, "repetitions")
        if isinstance(value, bool) or not isinstance(value, int) \
                or not 1 <= value <= MAX_REPETITIONS:
            self.fail("repetitions", f"must be an integer ≥ 1 and ≤ {MAX_REPETITIONS}, got "
                      f"{_describe(value)}")
        return value
