"""Bad input to the core API: one InputError (a PlanningError but for evaluating a
trajectory) naming the field and the problem, without a warning; and the property suite
of hostile requests (test/hostile_inputs.py; the long run: benchmarks/fuzz_requests.py)."""

import warnings

import numpy as np
import pytest
from hostile_inputs import call_api, hostile_request, names_a_field
from hypothesis import given, settings
from hypothesis import strategies as st

from traj5455_ros.core import (BoundaryState, Limits, PlanningError, interpolate, plan_min_time,
                               plan_repetitive)
from traj5455_ros.core.errors import EvaluationError, InputError
from traj5455_ros.core.inputs import MAX_MAGNITUDE, MIN_LIMIT

GOOD = dict(positions=np.zeros((5, 2)), durations=np.ones(4))

CASES = [
    # (what is wrong, changes to the good call, words the message must contain)
    ("one point", dict(positions=[[0.0, 1.0]], durations=[]), ["positions", "at least 2"]),
    ("ragged rows", dict(positions=[[0, 1], [2]], durations=[1]), ["positions", "rectangular"]),
    ("text", dict(positions=[["a", "b"], [1, 2]], durations=[1]), ["positions", "numbers"]),
    ("3-D array", dict(positions=np.zeros((3, 2, 2)), durations=[1, 1]), ["positions", "shape"]),
    ("NaN position", dict(positions=[[0.0], [np.nan], [1.0]], durations=[1, 1]),
     ["positions", "finite"]),
    ("inf duration", dict(durations=[1, np.inf, 1, 1]), ["durations", "finite"]),
    ("zero duration", dict(durations=[1, 0, 1, 1]), ["durations", "positive"]),
    ("negative duration", dict(durations=[1, -1, 1, 1]), ["durations", "positive"]),
    ("wrong count", dict(durations=[1, 1, 1]), ["durations", "4 segment durations"]),
    # once a trajectory whose evaluate(0.0) was NaN
    ("tiny duration", dict(durations=[1e-70, 1, 1, 1]),
     ["durations: must be from 1e-30 to 1e+40"]),
    ("huge position", dict(positions=np.full((5, 2), 1e308)),
     ["positions: must be at most 1e+100"]),
    ("huge start velocity", dict(start=BoundaryState(velocity=1e308)),
     ["start.velocity: must be at most 1e+100"]),
    ("unknown method", dict(method="quintic"), ["method", "5455"]),
    ("boundary length", dict(start=BoundaryState(velocity=[1.0, 2.0, 3.0])),
     ["start.velocity", "2 (one per joint)"]),
    ("boundary NaN", dict(end=BoundaryState(acceleration=np.nan)), ["end.acceleration", "finite"]),
    ("not a state", dict(start=(0, 0, 0)), ["start", "BoundaryState"]),
    ("545 end jerk", dict(method="545", end=BoundaryState(jerk=1.0)), ["end.jerk", "545"]),
    ("434 start jerk", dict(method="434", start=BoundaryState(jerk=1.0)), ["start.jerk", "434"]),
]


@pytest.mark.parametrize("problem, changes, words", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_named(problem, changes, words):
    with pytest.raises(PlanningError) as error:
        interpolate(**{**GOOD, **changes})
    for word in words:
        assert word in str(error.value)


@pytest.mark.parametrize("derivative, t", [(6, 0.5), (-1, 0.5), (0, -0.1), (0, 4.5)])
def test_evaluate_refuses_out_of_range(derivative, t):
    trajectory = interpolate(**GOOD)
    with pytest.raises(EvaluationError):
        trajectory.evaluate(t, derivative)


# --- every numeric field of the public API, and the property suite of hostile requests

HUGE = 10**309      # a Python int beyond the largest float: float(HUGE) is OverflowError
POINTS = [[0.0, 0.0], [0.1, 0.2], [0.3, 0.1]]
LIMITS = Limits(0.5, 2.0, 4.0)

HUGE_INT_CALLS = {
    "positions": lambda: plan_min_time([[0.0, 0.0], [HUGE, 0.0]], LIMITS),
    "limits.velocity": lambda: plan_min_time(POINTS, Limits(HUGE, 2.0, 4.0)),
    "limits.jerk": lambda: plan_min_time(POINTS, Limits(0.5, 2.0, [1.0, HUGE])),
    "start.velocity": lambda: plan_min_time(POINTS, LIMITS, start=BoundaryState(HUGE)),
    "end.jerk": lambda: plan_min_time(POINTS, LIMITS, "5555", end=BoundaryState(jerk=HUGE)),
    "initial_durations": lambda: plan_min_time(POINTS, LIMITS, initial_durations=[1, HUGE]),
    "cost_options.time_weight": lambda: plan_min_time(POINTS, LIMITS, cost="time_jerk",
                                                      time_weight=HUGE),
    "durations": lambda: interpolate(POINTS, [1.0, HUGE]),
    "repetitions": lambda: plan_repetitive([[0], [1]], [[1], [2], [1]], [[1], [0]], HUGE,
                                           LIMITS, "5555"),
    "speed_up": lambda: plan_repetitive([[0], [HUGE]], [[1], [2], [1]], [[1], [0]], 2,
                                        LIMITS, "5555"),
    "t": lambda: interpolate(POINTS, [1.0, 1.0]).evaluate([0.5, HUGE]),
}


@pytest.mark.parametrize("field", HUGE_INT_CALLS)
def test_an_int_beyond_every_float_is_an_input_error_naming_the_field(field):
    # a PlanningError, except for evaluating a trajectory (EvaluationError)
    with pytest.raises(EvaluationError if field == "t" else PlanningError) as error:
        HUGE_INT_CALLS[field]()
    assert str(error.value).startswith(f"{field}: ")
    assert "\n" not in str(error.value)


OUT_OF_RANGE = [
    # (positions, limits, initial durations, words): each refused before planning
    ([[0.0], [1e300]], Limits(1.0, 1.0, 1.0), None,
     ["positions: must be at most 1e+100", "1e+300"]),
    ([[0.0], [1.0]], Limits(1.0, 1e-300, 1.0), None, ["limits: must be at least 1e-100"]),
    ([[0.0], [1.0]], Limits(1e300, 1.0, 1.0), None, ["limits.velocity: must be at most 1e+100"]),
    ([[0.0], [1e90]], Limits(1e-90, 1.0, 1.0), None,
     ["limits.velocity: joint 0 needs at least 1e+180 s", "at most 1e+40 s"]),
    ([[0.0, 0.0], [1.0, 1e60]], Limits(1e30, 1.0, [1.0, 1e-90]), None,
     ["limits.jerk: joint 1 needs at least 1e+50 s"]),
    ([[0.0], [1.0]], Limits(1.0, 1.0, 1.0), [1e50],
     ["initial_durations: must be from 1e-30 to 1e+40 s"]),
]


@pytest.mark.parametrize("positions, limits, initial, words", OUT_OF_RANGE)
def test_numbers_beyond_floating_point_planning_are_refused_without_warnings(
        positions, limits, initial, words):
    # positions of 1e300 once printed overflow warnings, then "infeasible: velocity"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(PlanningError) as error:
            plan_min_time(positions, limits, initial_durations=initial)
    for word in words:
        assert word in str(error.value)


@settings(max_examples=60, deadline=None)
@given(position_exponent=st.floats(-300, np.log10(MAX_MAGNITUDE)),
       limit_exponents=st.lists(st.floats(np.log10(MIN_LIMIT), np.log10(MAX_MAGNITUDE)),
                                min_size=3, max_size=3),
       method=st.sampled_from(["5455", "5555", "545", "434", "spl3j"]),
       seed=st.integers(0, 2**32 - 1))
def test_any_scale_plans_or_is_refused_without_floating_point_warnings(
        position_exponent, limit_exponents, method, seed):
    """Inside the planning range a plan within the limits or a named refusal; never a
    floating-point warning (the long run: benchmarks/fuzz_requests.py --scales)."""
    points = np.random.default_rng(seed).uniform(-1, 1, (3, 2)) * 10.0**position_exponent
    limits = Limits(*(10.0**e for e in limit_exponents))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            plan = plan_min_time(points, limits, method)
        except PlanningError as error:
            # only the time scale can be out of range here, and the limit is named
            assert str(error).startswith("limits.") and "needs at least" in str(error), error
            return
    assert np.isfinite(plan.duration)


def test_hostile_requests_plan_or_raise_one_input_error_naming_the_field():
    """A few hundred draws of hostile_inputs (the long run: benchmarks/fuzz_requests.py)."""
    rng = np.random.default_rng(20261216)
    for _ in range(150):
        description, function, kwargs = hostile_request(rng)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                call_api(function, kwargs)
            except InputError as error:
                assert names_a_field(str(error)), f"{description}: {error}"


def test_a_valid_start_state_plans_without_a_warning():
    # with scipy 1.11, SLSQP warned "Values in x were outside bounds" on this request
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            plan_min_time([[-0.099], [0.593], [-0.539], [-0.896]], Limits(1.0, 2.0, 4.0), "5555",
                          start=BoundaryState(velocity=-1.0))
        except PlanningError as error:      # infeasible is an answer; a warning is not
            assert names_a_field(str(error)), error


@pytest.mark.parametrize("positions, method, options", [
    # a 1e20 position: SLSQP's steps reach a piece so short that its peak overflows
    ([[0.78, -0.331], [0.233, 0.872], [-0.877, 0.091], [10**20, 0.404], [0.636, -0.508]],
     "545", {}),
    # a jerk weight of 1e300: at the time cost's scale the steps reached durations where
    # the jerk cost's gradient overflows
    ([[0.515, 0.383, 0.826], [0.646, -0.642, 0.496], [-0.827, -0.148, -0.206],
      [-0.596, 0.876, -0.81]], "5455",
     {"cost": "time_jerk", "jerk_weight": 1e300}),
])
def test_extreme_requests_found_by_fuzzing_plan_without_a_warning(positions, method, options):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            plan_min_time(positions, Limits(1.0, 2.0, 4.0), method, **options)
        except InputError as error:     # refused is an answer; a warning is not
            assert names_a_field(str(error)), error
