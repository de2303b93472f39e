"""The planner feeding ros2_control's real joint_trajectory_controller (issue 15's table).

Skipped unless rclpy, control_msgs and ros2_control (controller_manager,
joint_trajectory_controller, joint_state_broadcaster, mock hardware) are installed, as
in a Jazzy from source or from packages; the rig is ``jtc_rig.py``. Each test runs one
row: pick_and_place.yaml sent once, or a second time 2.5 s later to splice, with the
planner feeding JTC by plan or by stream. What is checked is what JTC executed: the
mock's /joint_states, its accelerations by finite differences (limit 2.4 m/s²), and
JTC's reference on ~/controller_state (in the reference test only).
"""

import time

import numpy as np
import pytest

pytest.importorskip("rclpy")
pytest.importorskip("control_msgs.msg")
pytest.importorskip("ament_index_python")

from jtc_rig import (MAX_ACCELERATION, MAX_VELOCITY, PLAN, STREAM, UPDATE_RATE,  # noqa: E402
                     Rig, describe, plan_positions, regular_cycles, ros2_control_prefix,
                     series, summary)
from ros_environment import domain_id, wait_for  # noqa: E402
from traj5455_ros.runtime.parameters import SPECS  # noqa: E402

pytestmark = [pytest.mark.ros2_control,
              pytest.mark.skipif(ros2_control_prefix() is None,
                                 reason="ros2_control (controller_manager, "
                                        "joint_trajectory_controller) is not installed")]

DOMAIN = domain_id(__name__)
SPLICE_DELAY = 2.5              # s between the two requests of a splice
MOTION_TIMEOUT = 40.0           # s for a final outcome (pick and place takes ~6 s)
# the goal: executed acceleration within 1.5x the limit, splices included
ACCELERATION_BOUND = 1.5 * MAX_ACCELERATION


@pytest.fixture
def rig_factory(tmp_path):
    rigs = []

    def make(mode, **options):
        rig = Rig(tmp_path, DOMAIN, mode, **options)
        rigs.append(rig)
        rig.wait_until_ready()
        return rig

    yield make
    for rig in rigs:
        rig.close()


def run(rig, requests=1):
    """Send pick and place ``requests`` times, SPLICE_DELAY apart (each once the one before
    is planned: a cold worker's first plan takes a while); wait for the last request's
    final outcome and for the robot to settle."""
    sent = time.monotonic()
    for index in range(requests):
        if index:
            assert wait_for(lambda: "planned" in rig.recording.words(index), MOTION_TIMEOUT)
            time.sleep(max(0.0, sent + SPLICE_DELAY - time.monotonic()))
            sent = time.monotonic()
        rig.send()
    final = {"completed", "aborted", "cancelled", "superseded", "rejected"}
    assert wait_for(lambda: final & set(rig.recording.words(requests)), MOTION_TIMEOUT), \
        rig.recording.outcomes
    assert rig.wait_for_recording_to_catch_up()
    result = summary(rig.recording)
    print(f"\n{describe(result)}")
    return result


def test_plan_single_request_reaches_the_goal_on_the_plan(rig_factory):
    rig = rig_factory(PLAN)
    result = run(rig)
    assert rig.recording.words(1) == ["planned", "completed"]
    assert result["goal_error"] < 1e-9
    plan = rig.recording.commands[-1]
    times, positions, _ = series(rig.recording.joint_states)
    # a sample is the command of the cycle before, for one period later: on time only
    # when that cycle kept its period (regular_cycles)
    on_time = np.append(regular_cycles(times), False)
    inside = on_time & (times >= plan.header.stamp.sec + plan.header.stamp.nanosec * 1e-9)
    deviation = np.max(np.abs(positions[inside] - plan_positions(plan, times[inside])))
    print(f"max deviation from the plan {deviation:.3g} m ({np.sum(inside)} samples)")
    assert deviation < 1e-3
    assert result["max_acceleration"] <= ACCELERATION_BOUND


def test_plan_splice_is_not_seen_by_the_executed_motion(rig_factory):
    rig = rig_factory(PLAN)
    result = run(rig, requests=2)
    assert rig.recording.words(1) == ["planned", "superseded"]
    assert rig.recording.words(2) == ["planned", "completed"]
    assert result["goal_error"] < 1e-9
    assert result["max_acceleration"] <= ACCELERATION_BOUND


# Windows shorter than the default 10 run dry when the stream stalls for their length, as
# it did here while a splice was planned and published (stamp gaps up to 90 ms on the 2-core
# machine): JTC then holds, and the executed motion jerks. Their numbers are the README's
# table (printed with -s); what is asserted of them is that the motion still completes.
@pytest.mark.parametrize("window_size, requests", [(2, 1), (2, 2), (5, 2), (10, 1), (10, 2)])
def test_stream_executes_the_plan_through_jtc(rig_factory, window_size, requests):
    rig = rig_factory(STREAM, window_size=window_size)
    result = run(rig, requests)
    assert rig.recording.words(requests)[-1] == "completed"
    if requests == 2:       # a splice: the first motion taken over, not run to its end
        assert rig.recording.words(1)[-1] == "superseded", rig.recording.outcomes
    assert result["goal_error"] < 1e-6
    if window_size == SPECS["window_size"].default:
        assert result["holds"] == 0
        assert result["max_acceleration"] <= ACCELERATION_BOUND


def test_stream_reference_velocity_changes_per_cycle_within_the_limits(rig_factory):
    """Consecutive windows describe one trajectory to JTC: each carries the state at its
    stamp, so JTC interpolates between the window's own points, not from its stored
    command (which it labels one period early: a step per window before)."""
    rig = rig_factory(STREAM, window_size=10, record_references=True)
    result = run(rig)
    assert result["reference_max_step"] <= 1.5 * MAX_ACCELERATION / UPDATE_RATE


def test_stream_refused_by_jazzy_default_jtc_stops_where_the_robot_is(rig_factory):
    """Jazzy's JTC refuses windows that end moving: the robot stays, the planner aborts on
    its tracking error, and its stop must not command the plan's position (a jump)."""
    rig = rig_factory(STREAM, window_size=2, allow_nonzero_velocity_at_trajectory_end=False)
    result = run(rig)
    assert rig.recording.words(1)[-1] == "aborted"
    assert "Velocity of last trajectory point" in rig.control.output
    assert result["max_velocity"] <= MAX_VELOCITY * (1 + 1e-6)
    assert result["max_position_step"] <= 1.5 * MAX_VELOCITY / UPDATE_RATE
