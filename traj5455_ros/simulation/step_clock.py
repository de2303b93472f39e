"""How many fixed-period model steps are due at a clock reading.

A ROS timer is not a real-time clock: its callbacks come late, early and in bursts. A
plant stepped once per callback would run slow whenever the executor is busy. Instead the
steps are counted from an anchor, ``due = floor((now - anchor) / step) - done``, so a late
callback runs the steps it missed and the simulated time never drifts from the clock.
Everything is in integer nanoseconds (the unit of ROS clocks), so the time of step ``k`` is
exactly ``anchor + k * step`` however long the node runs.
"""

from __future__ import annotations

from ..core.errors import InputError

__all__ = ["StepClock", "StepClockError"]


class StepClockError(InputError):
    """A step clock set up with an unusable period or catch-up bound; names the field."""


class StepClock:
    """Counts the steps of period ``step_ns`` due since the first reading.

    A gap longer than ``max_catch_up`` steps (the process was suspended, or the clock
    jumped forward) and any backward jump (simulated time restarted) re-anchor the clock
    at the reading instead of replaying or freezing: the caller learns of it from
    ``resets`` and the step it returns is counted from the new anchor.
    """

    def __init__(self, step_ns: int, max_catch_up: int) -> None:
        if isinstance(step_ns, bool) or not isinstance(step_ns, int) or step_ns <= 0:
            raise StepClockError(f"step_ns: must be a positive integer, got {step_ns!r}")
        if isinstance(max_catch_up, bool) or not isinstance(max_catch_up, int) or max_catch_up < 1:
            raise StepClockError(f"max_catch_up: must be an integer >= 1, got {max_catch_up!r}")
        self._step_ns = step_ns
        self._max_catch_up = max_catch_up
        self._anchor_ns: int | None = None
        self._done = 0
        self._resets = 0

    @property
    def step_ns(self) -> int:
        return self._step_ns

    @property
    def resets(self) -> int:
        """How often a gap or a backward jump re-anchored the clock."""
        return self._resets

    def due(self, now_ns: int) -> int:
        """Steps to run now; after running them, ``time_ns`` gives the newest step's time.

        The first reading anchors the clock and returns 0 (the state at the anchor is the
        initial one).
        """
        if self._anchor_ns is None:
            self._anchor(now_ns)
            return 0
        elapsed = now_ns - self._anchor_ns
        if elapsed < self._done * self._step_ns:
            self._resets += 1
            self._anchor(now_ns)
            return 0
        count = elapsed // self._step_ns - self._done
        if count > self._max_catch_up:
            self._resets += 1
            self._anchor(now_ns)
            return 0
        self._done += count
        return count

    def time_ns(self) -> int:
        """Clock time of the newest step counted so far (the anchor before any step)."""
        if self._anchor_ns is None:
            raise StepClockError("time_ns: the clock has not been read yet (call due first)")
        return self._anchor_ns + self._done * self._step_ns

    def _anchor(self, now_ns: int) -> None:
        self._anchor_ns = now_ns
        self._done = 0
