"""In-process runs of the traj5455 command line, and case files to feed it."""

import json
from dataclasses import dataclass

import pytest

from traj5455_ros.cli import main


@dataclass
class Run:
    code: int
    out: str
    err: str

    def json(self):
        return json.loads(self.out)

    def assert_one_line_error(self, code: int, *words: str) -> None:
        """Exit ``code``, nothing on stdout, one line on stderr with ``words``, no traceback."""
        assert self.code == code, self.err
        assert self.out == ""
        assert self.err.count("\n") == 1, self.err
        for word in words:
            assert word in self.err
        assert "Traceback" not in self.err


@pytest.fixture
def cli(capsys):
    """cli("plan", "case.yaml", ...) -> Run with the exit status and the captured output."""
    def run(*argv) -> Run:
        code = main([str(arg) for arg in argv])
        captured = capsys.readouterr()
        return Run(code, captured.out, captured.err)
    return run


@pytest.fixture
def case_file(tmp_path):
    """case_file(document: dict | str, name=...) -> path of a written case file."""
    def write(document, name="case.yaml"):
        path = tmp_path / name
        path.write_text(document if isinstance(document, str) else json.dumps(document),
                        encoding="utf-8")
        return path
    return write
