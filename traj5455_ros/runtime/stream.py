"""The fixed-rate stream: which setpoints to publish at clock time t.

Every setpoint is computed from the timeline at the clock time it is for, never by
adding periods to a previous one, so a late tick costs latency, not accuracy (a plain
rclpy timer has a p99 period error of ~16 ms here; docs/node-design.md).

A message stamped ``now`` carries ``window_size`` points; point k is the commanded
state at ``now + (k+1)·dt`` with ``time_from_start = (k+1)·dt`` — the meaning a
trajectory_msgs/JointTrajectory has (a point is due at stamp + time_from_start), which
is what ros2_control's joint_trajectory_controller executes. While a motion runs one
message goes out per tick; the first message whose points all lie at or after the end
of the motion is the final one (at rest), then the stream is silent until the next
motion.
"""

from __future__ import annotations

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


class StreamSchedule:
    """Decides, tick by tick, the message (if any) to publish at clock time ``now``."""

    def __init__(self, joint_names: Sequence[str], period: float, window_size: int):
        self.joint_names = tuple(joint_names)
        self.period = period
        self.window_size = window_size
        self._final_sent_for: int | None = None    # timeline version whose rest went out
        self.committed_time = -np.inf   # latest clock time a published first point is for

    def setpoints(self, timeline: Timeline, now: float) -> Setpoints | None:
        end = timeline.end_time
        if end is None or self._final_sent_for == timeline.version:
            return None
        offsets = self.period * np.arange(1, self.window_size + 1)
        times = now + offsets
        if times[0] >= end:
            self._final_sent_for = timeline.version
        values = timeline.states(times)
        self.committed_time = max(self.committed_time, float(times[0]))
        return Setpoints(now, self.joint_names, offsets, *values)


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
