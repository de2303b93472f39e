"""Tracking supervision against the time a measurement is for, not when it is handled."""

import pytest

from test_planner import JOINTS, PATH, Simulation
from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.runtime.supervision import measurement_time

DELAY_STEPS = 30        # 0.3 s at 100 Hz: at 0.225 m/s the plan moves 0.0675 > 0.05 meanwhile


@pytest.mark.parametrize("stamp, arrival, expected", [
    (1.0, 1.5, 1.0),        # a stamp is the measurement's time
    (None, 1.5, 1.5),       # unset (zero in the message): its arrival
    (2.0, 1.5, 1.5),        # in the future, another clock: its arrival
])
def test_measurement_time(stamp, arrival, expected):
    assert measurement_time(stamp, arrival) == expected


def run_with_queued_feedback(stamped: bool) -> Simulation:
    """PATH, the feedback a perfect servo measured DELAY_STEPS ticks earlier and that
    reaches the planner only now (queued): stamped with its time, or not at all."""
    simulation = Simulation()
    request_id = simulation.submit(PATH)
    while simulation.planner._timeline.is_moving(simulation.now) \
            or simulation.planner._worker.busy:
        simulation.step += 1
        if len(simulation.messages) > DELAY_STEPS:
            old = simulation.messages[-DELAY_STEPS]
            # a perfect servo: the measured position is the commanded one, for its time
            # the setpoint it executed: the window's first point ahead of its stamp
            simulation.planner.feedback(JOINTS, old.positions[1], simulation.now,
                                        old.stamp + old.time_from_start[1] if stamped
                                        else None)
        simulation.executor.run()
        simulation.messages += simulation.planner.tick(simulation.now)
        simulation.collect()
        assert simulation.now < 60.0
    simulation.request_id = request_id
    return simulation


def test_queueing_delay_is_not_tracking_error_when_the_feedback_is_stamped():
    simulation = run_with_queued_feedback(stamped=True)
    assert simulation.outcomes(simulation.request_id) == [Outcome.PLANNED, Outcome.COMPLETED]
    status = simulation.planner.status(simulation.now)
    assert float(status.values["feedback_age"]) == pytest.approx(
        (DELAY_STEPS - 1) * simulation.period)      # the age counts from the stamp


def test_unstamped_feedback_is_judged_at_its_arrival_so_the_same_delay_aborts():
    simulation = run_with_queued_feedback(stamped=False)
    assert simulation.outcomes(simulation.request_id) == [Outcome.PLANNED, Outcome.ABORTED]
    assert "max_tracking_error 0.05" in simulation.event(simulation.request_id,
                                                         Outcome.ABORTED).reason
