"""The README's parameter tables, each between ``<!-- <node>-parameters:begin -->`` and
``<!-- <node>-parameters:end -->``, for the tests that check them against a declaration."""

from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_table(node: str, module: str) -> str:
    """The table of ``node`` ("planner", "gantry") as the README has it, stripped.

    ``module`` is the declaring module, named in the failure that a missing marker gives.
    """
    begin, end = f"<!-- {node}-parameters:begin -->", f"<!-- {node}-parameters:end -->"
    text = README.read_text(encoding="utf-8")
    assert begin in text and end in text, (
        f"README.md has no {node} parameter table: paste `python3 -m {module}` between "
        f"{begin} and {end}")
    return text.split(begin, 1)[1].split(end, 1)[0].strip()
