"""Printed and written output: aligned tables, JSON documents, sampled CSV files."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import TextIO

import numpy as np

from traj5455_ros.core import Trajectory
from traj5455_ros.core.limits import QUANTITIES

from .errors import CliError

QUANTITY_NAMES = ("position",) + QUANTITIES
_POWERS = ("", "", "²", "³")
# More rows than this is a typo in --rate, not a wish: ten million lines of text.
MAX_CSV_ROWS = 10_000_000


def quantity_unit(units: str | None, order: int) -> str:
    """'m', 'm/s', 'm/s²', 'm/s³' for order 0..3 (``units`` None: 'units')."""
    base = units or "units"
    return base if order == 0 else f"{base}/s{_POWERS[order]}"


def format_table(header: list[str], rows: list[list[str]]) -> str:
    """Columns padded to their widest cell: the first left-aligned, the others right."""
    table = [header] + rows
    widths = [max(len(row[column]) for row in table) for column in range(len(header))]
    lines = []
    for row in table:
        cells = [row[0].ljust(widths[0])] + [cell.rjust(width)
                                            for cell, width in zip(row[1:], widths[1:])]
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines)


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


def write_json(document: dict, stream: TextIO) -> None:
    """One JSON object on one line; NaN or inf is a bug, so it raises rather than print."""
    stream.write(json.dumps(document, default=_plain, allow_nan=False) + "\n")


def print_report(args, table: str, document: dict) -> None:
    """``table``, or with --json ``document``; then the figure --plot wrote, if any (on
    stderr under --json, so that stdout holds the JSON object alone)."""
    if args.json:
        write_json(document, sys.stdout)
    else:
        print(table)
    if args.plot:
        print(f"wrote {args.plot}", file=sys.stderr if args.json else sys.stdout)


def sample_times(duration: float, rate: float) -> np.ndarray:
    """Times k / rate from 0, and the end time itself so the final state is written."""
    count = math.floor(duration * rate + 1e-9) + 1
    if count > MAX_CSV_ROWS:
        raise CliError(f"--rate: {rate:g} Hz over {duration:g} s would write {count} rows "
                       f"(at most {MAX_CSV_ROWS})")
    times = np.arange(count) / rate
    if duration - times[-1] > 1e-9 * max(1.0, duration):
        times = np.append(times, duration)
    return times


def write_samples_csv(path: str, trajectory: Trajectory, joint_names, rate: float) -> int:
    """t, then position, velocity, acceleration and jerk of each joint; returns the rows."""
    times = sample_times(trajectory.duration, rate)
    columns = [times] + [trajectory.evaluate(times, order)[:, joint]
                         for order in range(4) for joint in range(trajectory.num_joints)]
    header = ",".join(["t"] + [f"{quantity}.{name}" for quantity in QUANTITY_NAMES
                               for name in joint_names])
    try:
        np.savetxt(Path(path), np.column_stack(columns), fmt="%.10g", delimiter=",",
                   header=header, comments="")
    except OSError as error:
        raise CliError(f"--csv: cannot write {path}: {error.strerror or error}") from None
    return len(times)
