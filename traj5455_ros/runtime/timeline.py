"""The motion in clock time: planned trajectories one after another, spliced as requests come.

A ``Segment`` places a trajectory at a clock time; the ``Timeline`` is the sequence the
stream samples. Splicing at time ``t`` cuts the segment running at ``t`` there and drops
the later ones: the new segments take over from ``t``. Before its first segment and
after its last, and in a gap between segments, the timeline rests at the position where
the previous motion ended (plans end at rest, so that is continuous).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..core.trajectory import Trajectory

MOTION = "motion"   # a request's planned trajectory
STOP = "stop"       # a stop: after a moving end state, on cancel, on abort


@dataclass(frozen=True)
class Segment:
    """``trajectory`` run from clock time ``start_time``; ``cut_time``: spliced away there.

    ``request_id`` is the request the segment executes (None for a cancel or abort stop).
    """

    trajectory: Trajectory
    start_time: float
    request_id: int | None
    kind: str = MOTION
    cut_time: float | None = None

    @property
    def end_time(self) -> float:
        natural = self.start_time + self.trajectory.duration
        return natural if self.cut_time is None else min(self.cut_time, natural)

    def state(self, t: float, count: int = 4) -> np.ndarray:
        """(count, J) position, velocity, ... at clock time t in the segment (4: up to the
        jerk)."""
        return self.trajectory.derivatives(min(max(t - self.start_time, 0.0),
                                               self.trajectory.duration), count)


class Timeline:
    """Segments in clock order; ``rest_position`` (J,) is where the robot is held when
    nothing runs (None until the first motion: then nothing is commanded)."""

    def __init__(self, num_joints: int):
        self.num_joints = num_joints
        self.segments: list[Segment] = []
        self.rest_position: np.ndarray | None = None
        self.version = 0        # bumped on every splice, so the stream knows it changed
        # when the last segment ends (None: nothing planned yet); kept after the segments
        # are dropped, so the stream can still send its final message late
        self.end_time: float | None = None

    def snapshot(self) -> "Timeline":
        """A copy that later splices of this timeline leave alone."""
        copy = Timeline(self.num_joints)
        copy.segments, copy.rest_position = list(self.segments), self.rest_position
        copy.version, copy.end_time = self.version, self.end_time
        return copy

    def segment_at(self, t: float) -> Segment | None:
        for segment in self.segments:
            if segment.start_time <= t < segment.end_time:
                return segment
        return None

    def is_moving(self, t: float) -> bool:
        """True while a segment runs at t or is still to come."""
        return bool(self.segments) and t < self.segments[-1].end_time

    def state(self, t: float) -> np.ndarray | None:
        """(4, J) commanded state at clock time t, rest between and after segments;
        None when nothing was ever commanded."""
        segment = self.segment_at(t)
        if segment is not None:
            return segment.state(t)
        earlier = [s for s in self.segments if s.end_time <= t]
        if earlier:
            position = earlier[-1].state(earlier[-1].end_time)[0]
        elif self.segments and self.rest_position is None:
            position = self.segments[0].state(self.segments[0].start_time)[0]
        elif self.rest_position is not None:
            position = self.rest_position
        else:
            return None
        state = np.zeros((4, self.num_joints))
        state[0] = position
        return state

    def states(self, times: np.ndarray) -> np.ndarray:
        """(3, K, J) position, velocity, acceleration at clock times (K,): ``state`` for
        many times, evaluated segment by segment. ValueError if nothing was commanded."""
        times = np.asarray(times, dtype=float)
        values = np.zeros((3, len(times), self.num_joints))
        covered = np.zeros(len(times), dtype=bool)
        for segment in self.segments:
            inside = (times >= segment.start_time) & (times < segment.end_time) & ~covered
            if inside.any():
                local = np.clip(times[inside] - segment.start_time, 0.0,
                                segment.trajectory.duration)
                values[:, inside] = segment.trajectory.derivatives(local, 3)
                covered |= inside
        for index in np.flatnonzero(~covered):
            state = self.state(float(times[index]))
            if state is None:
                raise ValueError("timeline: nothing was ever commanded")
            values[:, index] = state[:3]
        return values

    def splice(self, t: float, segments: list[Segment]) -> set[int]:
        """Run ``segments`` from clock time t: cut what runs at t, drop what comes later.

        Returns the requests whose segments were cut or dropped.
        """
        kept, affected = [], set()
        for segment in self.segments:
            if segment.end_time <= t:
                kept.append(segment)
                continue
            if segment.request_id is not None:
                affected.add(segment.request_id)
            if segment.start_time < t:
                kept.append(replace(segment, cut_time=t))
        self.segments = kept + list(segments)
        self.end_time = self.segments[-1].end_time if self.segments else t
        self.version += 1
        return affected

    def advance(self, now: float) -> list[Segment]:
        """Drop the segments that ended by ``now`` and return them, oldest first."""
        ended = [s for s in self.segments if s.end_time <= now]
        if ended:
            self.rest_position = ended[-1].state(ended[-1].end_time)[0]
            self.segments = [s for s in self.segments if s.end_time > now]
        return ended

    def request_ids(self) -> set[int]:
        """Requests with segments still to run."""
        return {s.request_id for s in self.segments if s.request_id is not None}
