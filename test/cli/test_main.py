"""The traj5455 entry: subcommand registration, --version, no traceback on a bug, and
subcommands that do not reach into each other."""

import ast
import importlib
from pathlib import Path

import pytest

import traj5455_ros
from traj5455_ros import cli as package
from traj5455_ros.cli import SUBCOMMANDS, TRACEBACK_VARIABLE


def test_every_registered_subcommand_has_add_parser_and_run_and_is_listed(cli):
    run = cli("--help")
    assert run.code == 0
    for name in SUBCOMMANDS:
        module = importlib.import_module(f"traj5455_ros.cli.{name}")
        assert callable(module.add_parser) and callable(module.run)
        assert name in run.out


def test_version(cli):
    run = cli("--version")
    assert run.code == 0 and traj5455_ros.__version__ in run.out


def boom(args):
    raise RuntimeError("unexpected\nstate")


def test_a_bug_is_one_line_with_exit_70_unless_the_traceback_is_asked_for(
        cli, monkeypatch, tmp_path):
    monkeypatch.setattr(importlib.import_module("traj5455_ros.cli.demo"), "run", boom)
    monkeypatch.delenv(TRACEBACK_VARIABLE, raising=False)
    run = cli("demo", "--out", tmp_path)
    assert run.code == package.EXIT_INTERNAL
    assert run.err == ("traj5455 demo: error: internal error: RuntimeError: unexpected state "
                       f"(please report it; set {TRACEBACK_VARIABLE}=1 to see the traceback)\n")
    monkeypatch.setenv(TRACEBACK_VARIABLE, "1")
    with pytest.raises(RuntimeError):
        cli("demo", "--out", tmp_path)


def test_no_subcommand_imports_another():
    """Subcommands share library functions and the CLI's own helpers (arguments, output,
    tables, plotting, errors), never each other's internals (demo once imported three)."""
    folder = Path(package.__file__).parent
    for name in SUBCOMMANDS:
        tree = ast.parse((folder / f"{name}.py").read_text(encoding="utf-8"))
        imported = {node.module for node in ast.walk(tree)
                    if isinstance(node, ast.ImportFrom) and node.module}
        siblings = {module for module in imported
                    if module.rsplit(".", 1)[-1] in set(SUBCOMMANDS) - {name}}
        assert not siblings, f"{name} imports {siblings}"


TOO_FAST = {"joint_names": ["x"], "positions": [[0.0], [0.1]],
            "limits": {"velocity": 1.0, "acceleration": 1.0, "jerk": 1.0},
            "start": {"velocity": 5.0}}
TOO_FAR = {"joint_names": ["x"], "positions": [[0.0], [1e300]],
           "limits": {"velocity": 1.0, "acceleration": 1.0, "jerk": 1.0}}


@pytest.mark.parametrize("command, document, code, words", [
    ("plan", TOO_FAST, 1, "infeasible: start.velocity: joint 0 is 5"),
    ("plan", TOO_FAR, 2, "positions: must be at most 1e+100"),
    ("compare", TOO_FAST, 1, "no method could plan the case: spl3j: start.velocity"),
    ("simulate", TOO_FAR, 1, "no method completed the case: 5455: rejected: points:")])
def test_an_error_of_planning_a_case_names_its_file_first(cli, case_file, command, document,
                                                         code, words):
    path = case_file(document, "mine.yaml")
    run = cli(command, path, *(["--methods", "5455"] if command == "simulate" else []))
    run.assert_one_line_error(code, f"error: {path}: {words}")
