"""What a controller fed by the planner executes, without ROS, in simulated time.

``ReplacingConsumer`` models ros2_control's joint_trajectory_controller with
``interpolate_from_desired_state: true`` on mock hardware (the executed position is the
command): every control cycle it samples its trajectory; a message that has arrived
replaces the trajectory at the next cycle; between points it interpolates quintics in
position, velocity and acceleration (scipy's ``BPoly.from_derivatives``, an independent
interpolant); before the new trajectory's first point it interpolates from the state it
holds at arrival — the command of the previous cycle, stamped with the current one, as
JTC's ``set_point_before_trajectory_msg(time, last_commanded_state_)`` does. That
one-cycle offset is what made JTC step 1.1 mm (45.8 m/s², 19x the limit) when a splice's
plan message arrived 0.30 s before its own first point (issue 15).
The executed acceleration is, as there, the finite difference of the finite-difference
velocity of the executed positions.
"""

import numpy as np
import pytest
from scipy.interpolate import BPoly

from test_planner import DETOUR, JOINTS, ONWARD, PATH, Simulation, assert_each_request_ends_once
from traj5455_ros.runtime.outcome import Outcome
from traj5455_ros.runtime.parameters import PlannerParameters
from traj5455_ros.runtime.planner import Planner
from traj5455_ros.runtime.request import PointData, RequestData
from traj5455_ros.runtime.stream import Setpoints
from traj5455_ros.runtime.worker import PlanningWorker
from traj5455_ros.simulation.closed_loop import InlineExecutor

CONTROL_PERIOD = 0.005          # the controller_manager at 200 Hz
DELIVERY = 0.001                # s from publication to arrival
TOLERATED = 1.5                 # executed acceleration / limit the issue asks for


def quintics(times, states):
    """Per joint, the piecewise quintic through (K,) ``times`` with (K, 3, J) ``states``
    (position, velocity, acceleration at each time)."""
    return [BPoly.from_derivatives(times, states[:, :, joint])
            for joint in range(states.shape[2])]


def evaluate(polys, t):
    """(3, J) position, velocity, acceleration of per-joint ``polys`` at t."""
    return np.array([[poly(t, nu) for poly in polys] for nu in range(3)])


class ReplacingConsumer:
    def __init__(self, position):
        rest = np.zeros_like(position, dtype=float)
        self.command = np.stack([np.asarray(position, dtype=float), rest, rest])
        self.arrived: Setpoints | None = None
        self.times = self.trajectory = self.lead_in = None

    def receive(self, message: Setpoints) -> None:
        self.arrived = message

    def cycle(self, t: float) -> np.ndarray:
        """The position commanded in the cycle at t, (J,)."""
        if self.arrived is not None:
            message, self.arrived = self.arrived, None
            self.times = message.stamp + message.time_from_start
            states = np.stack([message.positions, message.velocities,
                               message.accelerations], axis=1)
            self.trajectory = quintics(self.times, states) if len(self.times) > 1 else None
            self.lead_in = quintics([t, self.times[0]], np.stack([self.command, states[0]])) \
                if t < self.times[0] else None
            self.last = states[-1]
        if self.times is not None:
            if t < self.times[0]:
                self.command = evaluate(self.lead_in, t)
            elif t >= self.times[-1]:
                self.command = self.last
            else:
                self.command = evaluate(self.trajectory, t)
        return self.command[0].copy()


def execute(messages, arrivals, start, end, position):
    """Executed positions (C, J) of the consumer fed ``messages`` at ``arrivals``."""
    consumer = ReplacingConsumer(position)
    order = np.argsort(arrivals, kind="stable")
    queue = [(arrivals[i] + DELIVERY, messages[i]) for i in order]
    executed = []
    for t in np.arange(start, end, CONTROL_PERIOD):
        while queue and queue[0][0] <= t:
            consumer.receive(queue.pop(0)[1])
        executed.append(consumer.cycle(t))
    return np.array(executed)


def executed_acceleration(positions):
    velocity = np.diff(positions, axis=0) / CONTROL_PERIOD
    return np.abs(np.diff(velocity, axis=0) / CONTROL_PERIOD).max(axis=0)


def stamped_at_its_start(plan, start_time):
    """The plan message as it was before: only the new plan, stamped at its start."""
    times = plan.stamp + plan.time_from_start
    keep = times >= start_time - 1e-9
    return Setpoints(start_time, plan.joint_names, times[keep] - start_time,
                     plan.positions[keep], plan.velocities[keep], plan.accelerations[keep])


@pytest.mark.parametrize("second", [ONWARD, DETOUR])
def test_a_splice_in_plan_mode_does_not_step_the_executed_motion(second):
    simulation = Simulation()
    first = simulation.submit(PATH)
    simulation.run(1.5)
    spliced = simulation.submit(second)
    simulation.run_until_idle()
    assert simulation.outcomes(first) == [Outcome.PLANNED, Outcome.SUPERSEDED]
    start_time = float(simulation.event(spliced, Outcome.PLANNED).values["start_time"])
    plan, arrival = simulation.plans[1], simulation.plan_arrivals[1]
    lead = start_time - arrival
    assert lead > 5 * CONTROL_PERIOD          # the message comes well before the splice
    # the replacement holds the running plan from before its arrival up to the splice
    times = plan.stamp + plan.time_from_start
    assert plan.stamp <= arrival and times[0] <= arrival
    before = times < start_time - 1e-9
    assert before.sum() == round((start_time - plan.stamp) / simulation.period)
    first_plan = simulation.plans[0]
    on_first = np.searchsorted(first_plan.stamp + first_plan.time_from_start,
                               times[before] - 1e-9)
    assert np.allclose(plan.positions[before], first_plan.positions[on_first], atol=1e-12)

    limit = simulation.parameters.limit_table[1]
    end = simulation.now + 0.2
    executed = execute(simulation.plans, simulation.plan_arrivals, 0.0, end, PATH[0])
    assert np.allclose(executed[-1], second[-1], atol=1e-9)
    assert np.all(executed_acceleration(executed) <= TOLERATED * limit)
    # the same consumer steps when the replacement starts at the splice, as it did
    old = [simulation.plans[0], stamped_at_its_start(plan, start_time)]
    stepped = execute(old, simulation.plan_arrivals, 0.0, end, PATH[0])
    assert executed_acceleration(stepped).max() > 5 * limit.max()
    assert_each_request_ends_once(simulation)


def jittered_stream(window_size, seed=0):
    """A 100 Hz stream whose ticks come late as on a loaded 2-core machine while a plan
    is computed (p99 lateness ~20 ms: exponential, 4.3 ms mean, plus rare 40 ms stalls);
    returns (messages, publication times, parameters)."""
    parameters = PlannerParameters.from_values({"worker": "thread",
                                                "window_size": window_size})
    planner = Planner(parameters, PlanningWorker(InlineExecutor))
    rng = np.random.default_rng(seed)
    period = parameters.period
    planner.submit(RequestData(JOINTS, [PointData(p) for p in PATH]), 0.0)
    messages, published, last = [], [], 0.0
    for k in range(1, 700):
        late = rng.exponential(0.0043) + (0.04 if rng.random() < 0.003 else 0.0)
        now = max(k * period + late, last + 1e-4)
        last = now
        for message in planner.tick(now):
            messages.append(message)
            published.append(now)
    planner.close()
    return messages, np.array(published), parameters


def test_the_default_window_outlasts_the_tick_lateness_measured_during_planning():
    period = PlannerParameters.from_values().period
    for window_size, dry_expected in ((PlannerParameters.from_values().window_size, False),
                                      (2, True)):
        messages, published, _ = jittered_stream(window_size)
        lateness = np.diff(published) - period
        assert np.percentile(lateness, 99) > 0.015       # the jitter is as measured
        # at every control cycle the newest message that has arrived still has a point
        # at or after it
        dry = 0
        for t in np.arange(published[0] + DELIVERY, published[-1], CONTROL_PERIOD):
            newest = messages[np.searchsorted(published + DELIVERY, t, side="right") - 1]
            dry += newest.stamp + newest.time_from_start[-1] < t
        assert (dry > 0) == dry_expected, (window_size, dry)


def test_consecutive_windows_hold_the_same_samples_of_one_plan():
    messages, _, parameters = jittered_stream(10, seed=1)
    period = parameters.period
    samples = {}
    for message in messages:
        for offset, position, velocity in zip(message.time_from_start, message.positions,
                                              message.velocities):
            index = round((message.stamp + offset) / period)
            known = samples.setdefault(index, (position, velocity))
            assert np.array_equal(known[0], position) and np.array_equal(known[1], velocity)
    # one trajectory: on the grid, velocity changes by no more than the acceleration
    # limit allows per step
    indices = sorted(samples)
    assert indices == list(range(indices[0], indices[-1] + 1))
    velocity = np.array([samples[i][1] for i in indices])
    assert np.all(np.abs(np.diff(velocity, axis=0)) <= parameters.limit_table[1] * period
                  * (1 + 1e-9))
