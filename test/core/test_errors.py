"""Bad input to interpolate(): one PlanningError naming the field and the problem."""

import numpy as np
import pytest

from traj5455_ros.core import BoundaryState, PlanningError, interpolate
from traj5455_ros.core.errors import EvaluationError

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
