"""Execution metrics of a run record built by hand, against closed-form values."""

import numpy as np
import pytest

from traj5455_ros.runtime.outcome import Level, Outcome, OutcomeEvent
from traj5455_ros.simulation.closed_loop import ClosedLoopRun
from traj5455_ros.simulation.execution_metrics import execution_metrics

STEP, PERIOD = 0.001, 0.01
START, END, WINDOW = 0.5, 2.5, 0.5


def record(outcome=Outcome.COMPLETED, length=END + WINDOW, ee=None) -> ClosedLoopRun:
    """Two joints. The motion: x = t - START on [START, END]; the gantry 0.01 behind it on
    joint 0, exact on joint 1; end-effector acceleration (3, 4) during the motion (norm
    5), a decaying 2·e^{-10τ}·cos 40τ after it on joint 1 (largest just after arrival)."""
    times = np.arange(0.0, length + STEP / 2, STEP)
    plan_times = START + np.arange(0.0, END - START + PERIOD / 2, PERIOD)
    plan = np.column_stack([plan_times - START, plan_times - START])
    ramp = np.clip(times - START, 0.0, END - START)
    positions = np.column_stack([np.clip(times - START - 0.01, 0.0, END - START), ramp])
    if ee is None:
        ee = np.zeros((len(times), 2))
        moving = (times >= START) & (times <= END)
        ee[moving] = [3.0, 4.0]
        after = times > END
        tau = times[after] - END
        ee[after, 1] = 2.0 * np.exp(-10.0 * tau) * np.cos(40.0 * tau)
    events = (OutcomeEvent(1, Outcome.PLANNED, Level.OK, "", 0.0),
              OutcomeEvent(1, outcome, Level.OK, "why not", END))
    return ClosedLoopRun(
        joint_names=("a", "b"), times=times, positions=positions,
        velocities=np.zeros_like(positions), end_effector_acceleration=ee,
        commands=positions, plan_times=plan_times, plan_positions=plan,
        plan_velocities=np.ones_like(plan), plan_accelerations=np.zeros_like(plan),
        events=events, start_time=START, end_time=END, method="5455", gantry_step=STEP,
        publish_period=PERIOD)


def test_figures_of_a_known_record():
    target = np.array([END - START, END - START + 0.003])
    metrics = execution_metrics(record(), target, WINDOW)
    assert metrics.method == "5455"
    assert metrics.duration == pytest.approx(END - START)
    assert metrics.rms_acceleration == pytest.approx(5.0)
    assert metrics.peak_acceleration == pytest.approx(5.0)
    # sampled from τ = STEP after arrival; later swings have decayed
    assert metrics.residual_vibration == pytest.approx(2.0 * np.exp(-10.0 * STEP)
                                                       * np.cos(40.0 * STEP))
    # joint 0 runs 0.01 behind the plan until the end, where it catches up
    assert metrics.tracking_error == pytest.approx(0.01)
    assert metrics.final_error == pytest.approx(0.003)
    assert set(metrics.as_dict()) == {"method", "execution_time", "rms_acceleration",
                                      "peak_acceleration", "residual_vibration",
                                      "tracking_error", "final_error"}


def test_the_residual_window_is_after_arrival_only():
    ee = np.zeros((round((END + WINDOW) / STEP) + 1, 2))
    times = np.arange(len(ee)) * STEP
    ee[np.isclose(times, END), 0] = 9.0                 # at arrival: part of the motion
    ee[np.isclose(times, END + WINDOW + STEP), 0] = 7.0  # beyond the window: not recorded
    ee[np.isclose(times, END + 0.2), 0] = 1.5
    metrics = execution_metrics(record(ee=ee), np.zeros(2), WINDOW)
    assert metrics.peak_acceleration == 9.0 and metrics.residual_vibration == 1.5


@pytest.mark.parametrize("outcome", [Outcome.REJECTED, Outcome.ABORTED, Outcome.CANCELLED])
def test_a_run_that_did_not_complete_has_no_score(outcome):
    with pytest.raises(ValueError, match=f"ended {outcome.value} \\(why not\\)"):
        execution_metrics(record(outcome), np.zeros(2))


def test_a_record_shorter_than_the_window_is_refused():
    with pytest.raises(ValueError, match="window: the run was recorded 0.2 s after arrival"):
        execution_metrics(record(length=END + 0.2), np.zeros(2), WINDOW)
