"""The error contract under many hostile inputs: the long run of the CI property suites.

    python3 benchmarks/fuzz_requests.py [--requests 5000] [--case-files 2000] [--scales 3000]
                                         [--seed 0]

Three generators (test/hostile_inputs.py, shared with test/core/test_errors.py and
test/cli/test_hostile_case_files.py): core API calls with one hostile field, case files
with one hostile part run through ``traj5455 plan`` and ``traj5455 compare`` in process,
and plans at random scales within the planning range (core/inputs.py). Every outcome
must be a result, or one InputError line (exit 2, or 1 for infeasible) naming the
field; any other exception, exit status, warning or an unnamed reason is a violation,
printed with the input that caused it. Prints the outcomes counted and the median time
per draw; exits 1 if anything violated the contract.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
import tempfile
import time
import warnings
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))

from hostile_inputs import (call_api, hostile_case_file, hostile_request,  # noqa: E402
                            names_a_field)

from traj5455_ros.cli import main  # noqa: E402
from traj5455_ros.core import Limits, plan_min_time  # noqa: E402
from traj5455_ros.core.errors import InputError  # noqa: E402
from traj5455_ros.core.inputs import MAX_MAGNITUDE, MIN_LIMIT  # noqa: E402


def _first_word(reason: str) -> str:
    return reason.split(":")[0].split("[")[0][:30]


def fuzz_requests(rng, count: int, outcomes: Counter, violations: list, times: list) -> None:
    for _ in range(count):
        description, function, kwargs = hostile_request(rng)
        started = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                call_api(function, kwargs)
            outcomes["api: ok"] += 1
        except InputError as error:
            if not names_a_field(str(error)):
                violations.append(f"api {function} {description}: unnamed: {error}")
            outcomes[f"api: {_first_word(str(error))}"] += 1
        except Exception as error:      # the contract's breach: report, keep going
            violations.append(f"api {function} {description}: {type(error).__name__}: "
                              f"{error}")
        times.append(time.perf_counter() - started)


def fuzz_case_files(rng, count: int, outcomes: Counter, violations: list,
                    times: list) -> None:
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "case.yaml"
        for index in range(count):
            description, data = hostile_case_file(rng)
            path.write_bytes(data)
            command = ("plan", "compare")[index % 2]
            out, err = io.StringIO(), io.StringIO()
            started = time.perf_counter()
            try:
                with warnings.catch_warnings(), contextlib.redirect_stdout(out), \
                        contextlib.redirect_stderr(err):
                    warnings.simplefilter("error")
                    code = main([command, str(path)])
            except BaseException as error:     # main must not raise at all
                violations.append(f"cli {command} {description}: raised "
                                  f"{type(error).__name__}: {error}")
                continue
            finally:
                times.append(time.perf_counter() - started)
            err_text = err.getvalue()
            reason = err_text.rstrip("\n").split(": error: ", 1)[-1].removeprefix(f"{path}: ")
            if code == 0:
                ok = err_text == ""
            else:
                ok = code in (1, 2) and err_text.count("\n") == 1 and names_a_field(reason)
            if not ok:
                violations.append(f"cli {command} {description}: exit {code}: {err_text!r}")
            outcomes[f"cli: exit {code}" + (f" {_first_word(reason)}" if code else "")] += 1


def fuzz_scales(rng, count: int, outcomes: Counter, violations: list, times: list) -> None:
    for _ in range(count):
        joints, points_count = int(rng.integers(1, 3)), int(rng.integers(2, 5))
        scale = 10.0 ** rng.uniform(-300, np.log10(MAX_MAGNITUDE))
        limits = 10.0 ** rng.uniform(np.log10(MIN_LIMIT), np.log10(MAX_MAGNITUDE), 3)
        points = rng.uniform(-1, 1, (points_count, joints)) * scale
        method = str(rng.choice(["5455", "5555", "545", "434", "spl3j", "445", "bspl5j"]))
        started = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                plan = plan_min_time(points, Limits(*limits), method)
            outcomes[f"scales: {plan.status.value}"] += 1
        except InputError as error:
            if not names_a_field(str(error)):
                violations.append(f"scales {method} {scale:.3g} {limits}: unnamed: {error}")
            outcomes[f"scales: {_first_word(str(error))}"] += 1
        except Exception as error:
            violations.append(f"scales {method} positions x{scale:.3g} limits {limits}: "
                              f"{type(error).__name__}: {error}")
        times.append(time.perf_counter() - started)


def main_benchmark() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--requests", type=int, default=5000)
    parser.add_argument("--case-files", type=int, default=2000)
    parser.add_argument("--scales", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    violations: list[str] = []
    for name, run, count in (("API requests", fuzz_requests, args.requests),
                             ("case files", fuzz_case_files, args.case_files),
                             ("scales", fuzz_scales, args.scales)):
        outcomes, times = Counter(), []
        started = time.perf_counter()
        run(rng, count, outcomes, violations, times)
        print(f"{name}: {count} draws in {time.perf_counter() - started:.1f} s, median "
              f"{np.median(times) * 1e3 if times else 0:.1f} ms per draw")
        for outcome, number in outcomes.most_common():
            print(f"  {number:6d}  {outcome}")
    print(f"contract violations: {len(violations)}")
    for violation in violations[:50]:
        print(f"  {violation}")
    return 1 if violations else 0


if __name__ == "__main__":
    raise SystemExit(main_benchmark())
