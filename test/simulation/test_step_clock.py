"""StepClock: steps counted from an anchor, so late readings never make time drift."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from traj5455_ros.simulation.step_clock import StepClock, StepClockError

STEP = 5_000_000    # ns: 200 Hz


@pytest.mark.parametrize("readings, due, resets", [
    ([0], [0], 0),                                          # the first reading anchors
    ([0, STEP - 1, STEP], [0, 0, 1], 0),                    # a step is due at its end
    ([0, 3 * STEP + 7, 4 * STEP], [0, 3, 1], 0),            # a late reading catches up
    ([0, STEP, STEP], [0, 1, 0], 0),                        # the same reading twice
    ([0, 2 * STEP, STEP], [0, 2, 0], 1),                    # backwards: re-anchored
    ([0, 11 * STEP], [0, 0], 1),                            # a gap beyond max_catch_up
    ([0, 10 * STEP], [0, 10], 0),                           # ... and one just within it
], ids=["anchor", "step-end", "catch-up", "repeat", "backwards", "gap", "max-gap"])
def test_due_steps_for_a_sequence_of_readings(readings, due, resets):
    clock = StepClock(STEP, max_catch_up=10)
    assert [clock.due(now) for now in readings] == due
    assert clock.resets == resets


def test_after_a_reset_steps_count_from_the_new_anchor():
    clock = StepClock(STEP, max_catch_up=10)
    clock.due(1_000)
    clock.due(1_000 + 50 * STEP)          # a gap: re-anchored there
    assert clock.time_ns() == 1_000 + 50 * STEP
    assert clock.due(1_000 + 52 * STEP) == 2
    assert clock.time_ns() == 1_000 + 52 * STEP


@given(start=st.integers(0, 10**15),
       gaps=st.lists(st.integers(0, 8 * STEP), min_size=1, max_size=60))
def test_jittery_readings_run_exactly_the_steps_of_the_elapsed_time(start, gaps):
    """However irregular the readings, the total is floor(elapsed / step): no drift."""
    clock = StepClock(STEP, max_catch_up=10)
    clock.due(start)
    now, total = start, 0
    for gap in gaps:
        now += gap
        total += clock.due(now)
        assert clock.time_ns() == start + total * STEP <= now < clock.time_ns() + STEP
    assert total == (now - start) // STEP and clock.resets == 0


@pytest.mark.parametrize("step_ns, max_catch_up, field", [
    (0, 1, "step_ns"), (-5, 1, "step_ns"), (0.005, 1, "step_ns"), (True, 1, "step_ns"),
    (STEP, 0, "max_catch_up"), (STEP, 1.5, "max_catch_up"),
])
def test_bad_setup_names_the_field(step_ns, max_catch_up, field):
    with pytest.raises(StepClockError, match=f"^{field}:"):
        StepClock(step_ns, max_catch_up)


def test_time_before_the_first_reading_is_an_error():
    with pytest.raises(StepClockError, match="time_ns"):
        StepClock(STEP, 1).time_ns()
