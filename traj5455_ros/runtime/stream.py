"""The fixed-rate stream: which setpoints to publish at clock time t, on one time grid.

Every setpoint is the timeline at a time of the grid k·dt (dt = 1/publish_rate, k an
integer, clock time 0 the runtime's epoch), computed from the timeline itself, never by
adding periods to a previous one: a late tick costs latency, not accuracy (a plain rclpy
timer has a p99 period error of ~16 ms here, ~20 ms while a plan is computed;
docs/node-design.md). Splice times and plan starts lie on the same grid.

A message for clock time ``now`` is stamped with the grid time g at or before ``now``
and carries ``window_size`` + 1 points: point k is the commanded state at g + k·dt with
``time_from_start = k·dt`` — the meaning a trajectory_msgs/JointTrajectory has (a
point is due at stamp + time_from_start), which is what ros2_control's
joint_trajectory_controller executes. Point 0, the state at the stamp, is already due
when the message arrives: a consumer that replaces its trajectory on arrival then
interpolates between the message's own points from its first cycle on, not from the
command it holds, which JTC 4.42 labels one control period early (README, "Why the old
splice stepped"); a consumer that takes one setpoint per message takes point 1, the
first one ahead. Consecutive messages hold the same samples of the same plan where
their windows overlap, and a window of W points ahead still has points ahead when the
next message is up to (W-1)·dt late. While a motion runs one message goes out per tick;
the first message whose points all lie at or after the end of the motion is the final
one (at rest), then the stream is silent until the next motion.

The plan message (~/planned_trajectory, ``plan_message``) starts at the grid time at or
before the moment it is made and holds what the timeline commands from there: on a
splice, the running plan's samples up to the splice time, then the new plan's. A
consumer that replaces its trajectory when the message arrives (joint_trajectory_
controller does) thus goes on with the same motion; stamped at the splice time instead,
the message would leave it to interpolate on its own from arrival to the splice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .timeline import Segment, Timeline


@dataclass(frozen=True)
class Setpoints:
    """One stream or plan message as plain data.

    ``time_from_start`` (K,) s after ``stamp``; ``positions``, ``velocities``,
    ``accelerations`` (K, J) in ``joint_names`` order.
    """

    stamp: float
    joint_names: tuple[str, ...]
    time_from_start: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray


# a clock reading within this many periods below a grid time counts as on it: k·dt
# computed back from a sum of floats must not land a whole period early
_GRID_SLACK = 1e-6


def grid_index(t: float, period: float) -> int:
    """k of the grid time k·period at or before clock time t."""
    return math.floor(t / period + _GRID_SLACK)


def grid_time_at_or_after(t: float, period: float) -> float:
    """The first grid time at or after clock time t."""
    return math.ceil(t / period - _GRID_SLACK) * period


# the stream thread wakes for a tick this many periods after its grid time: a tick up to
# (1 - TICK_PHASE) periods late still stamps its own grid time. Woken at an arbitrary
# phase instead, a tick a fraction of a millisecond late could skip a grid time (a stamp
# gap of two periods, then a repeated stamp).
TICK_PHASE = 0.05


class PollSchedule:
    """When the stream thread wakes while it streams, and which wake-ups tick.

    It wakes ``polls_per_tick`` times per period (to take the feedback), on a sub-grid
    whose first wake-up in each period lies ``TICK_PHASE`` periods after the grid time.
    The first wake-up in a period not yet ticked ticks (the period whose grid time the
    tick's message is stamped with), so a late thread neither skips a tick because a
    feedback wake-up ran into the next period nor stamps two messages alike.
    """

    def __init__(self, period: float, polls_per_tick: int):
        self.period = period
        self.step = period / polls_per_tick
        self._phase = TICK_PHASE * period
        self._ticked: int | None = None      # grid index of the last tick

    def next_wake(self, now: float) -> float:
        """The first wake-up time after clock time ``now``."""
        return (grid_index(now - self._phase, self.step) + 1) * self.step + self._phase

    def tick_due(self, now: float) -> bool:
        """True at the first wake-up in each period."""
        index = grid_index(now, self.period)
        if index == self._ticked:
            return False
        self._ticked = index
        return True


class StreamSchedule:
    """Decides, tick by tick, the message (if any) to publish at clock time ``now``."""

    def __init__(self, joint_names: Sequence[str], period: float, window_size: int):
        self.joint_names = tuple(joint_names)
        self.period = period
        self.window_size = window_size
        self._final_sent_for: int | None = None    # timeline version whose rest went out
        # latest clock time a published point is for: a consumer may execute every point
        # of a window when the next message is late, so nothing sent may be replaced
        self.committed_time = -np.inf

    def pending(self, timeline: Timeline) -> bool:
        """True until the final message of the timeline's motion went out."""
        return timeline.end_time is not None and self._final_sent_for != timeline.version

    def setpoints(self, timeline: Timeline, now: float) -> Setpoints | None:
        end = timeline.end_time
        if end is None or self._final_sent_for == timeline.version:
            return None
        index = grid_index(now, self.period)
        steps = np.arange(self.window_size + 1)
        times = (index + steps) * self.period
        if times[0] >= end:
            self._final_sent_for = timeline.version
        values = timeline.states(times)
        self.committed_time = max(self.committed_time, float(times[-1]))
        return Setpoints(index * self.period, self.joint_names, steps * self.period, *values)


def sample_segments(segments: Sequence[Segment], joint_names: Sequence[str],
                    period: float) -> Setpoints:
    """A whole plan (consecutive segments) sampled every ``period`` from its start.

    Stamped with the plan's start time; times 0, dt, 2·dt, … and the exact end, so the
    final point is the plan's final state (for ~/planned_trajectory).
    """
    start, end = segments[0].start_time, segments[-1].end_time
    duration = end - start
    # a sample within a hair of the end would duplicate it once rounded to nanoseconds
    offsets = np.arange(0.0, duration - 1e-3 * period, period)
    offsets = np.append(offsets, duration)
    plan = Timeline(len(joint_names))
    plan.segments = list(segments)
    return Setpoints(start, tuple(joint_names), offsets, *plan.states(start + offsets))


def plan_message(timeline: Timeline, samples: Setpoints, start_time: float, now: float,
                 period: float) -> Setpoints:
    """The ~/planned_trajectory message of a plan (``samples``, stamped 0) that runs from
    grid time ``start_time`` on the (already spliced) ``timeline``: the timeline's grid
    samples from the grid time at or before ``now`` up to ``start_time``, then the plan's.
    """
    first = grid_index(now, period)
    count = max(round(start_time / period) - first, 0)
    stamp = min(first * period, start_time)
    lead_in = (first + np.arange(count)) * period
    before = timeline.states(lead_in) if count else np.zeros((3, 0, len(samples.joint_names)))
    return Setpoints(stamp, samples.joint_names,
                     np.concatenate([lead_in - stamp, start_time - stamp
                                     + samples.time_from_start]),
                     *(np.concatenate([part, plan]) for part, plan in zip(
                         before, (samples.positions, samples.velocities,
                                  samples.accelerations))))
