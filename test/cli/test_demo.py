"""``traj5455 demo``: end to end in an empty directory, with and without matplotlib."""

import sys

import pytest

from traj5455_ros.cli.arguments import DEFAULT_METHODS

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FIGURES = ("pick_and_place_compare.png", "pick_and_place_simulate.png", "circle_compare.png",
           "circle_simulate.png", "repetitive.png")


def table_header(out: str, case: str) -> list[str]:
    return next(line for line in out.splitlines() if line.startswith(f"{case} (")).split()


def test_demo_prints_both_tables_and_the_repetitive_task_and_writes_figures(
        cli, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)          # the shipped cases are found without the source tree
    run = cli("demo")
    assert run.code == 0, run.err
    assert run.err == ""
    for step in ("[1/3] pick_and_place.yaml", "[2/3] circle.yaml", "[3/3] repetitive.yaml"):
        assert step in run.out
    for case, points in (("pick_and_place", 8), ("circle", 7)):
        header = table_header(run.out, case)
        assert header[1:4] == ["(" + str(points), "via", "points)"]
        assert header[-len(DEFAULT_METHODS):] == list(DEFAULT_METHODS)
    # a comparison table and a closed-loop table per case
    assert run.out.count("execution time [s]") == 4
    assert run.out.count("residual vib.") == 2
    assert "n/a" not in run.out
    for phase in ("speed_up", "cycle", "slow_down", "total"):
        assert any(line.startswith(phase) for line in run.out.splitlines()), phase
    checks = [line for line in run.out.splitlines() if line.startswith("check:")]
    assert len(checks) == 2 and all(line.endswith(": ok") for line in checks)
    for name in FIGURES:
        path = tmp_path / "traj5455_demo" / name
        assert path.read_bytes()[:8] == PNG_SIGNATURE, name
        assert f"wrote {path.relative_to(tmp_path)}" in run.out


def test_demo_without_matplotlib_skips_the_figures_with_a_note(cli, tmp_path, monkeypatch):
    for module in ("matplotlib", "matplotlib.figure", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, module, None)
    out = tmp_path / "figures"
    run = cli("demo", "--out", out)
    assert run.code == 0, run.err
    assert "figures skipped" in run.out and "pip install traj5455_ros[plot]" in run.out
    assert run.out.count("execution time [s]") == 4
    assert list(out.iterdir()) == []


def test_demo_out_that_is_a_file_is_one_line_naming_out(cli, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    cli("demo", "--out", blocker / "sub").assert_one_line_error(2, "--out")
