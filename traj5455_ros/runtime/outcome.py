"""The request lifecycle: every accepted request ends in exactly one final outcome.

    received ──► planned ──► completed | superseded | cancelled | aborted
        │           │  ▲
        │           ▼  │ (a repetitive task: one ``cycle`` per completed cycle)
        │          cycle ──► completed | superseded | cancelled | aborted
        └──────► rejected | superseded | cancelled

``planned`` or ``rejected`` is published when a request's planning ends; a request that
never got planned (a newer one arrived while it waited, or a cancel) ends superseded or
cancelled directly. ``OutcomeLog`` enforces these transitions and builds the events.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum, IntEnum

from ..core.errors import Traj5455Error


class Outcome(str, Enum):
    PLANNED = "planned"
    CYCLE = "cycle"
    REJECTED = "rejected"
    COMPLETED = "completed"
    SUPERSEDED = "superseded"
    CANCELLED = "cancelled"
    ABORTED = "aborted"


class Level(IntEnum):
    """diagnostic_msgs/DiagnosticStatus levels."""

    OK = 0
    WARN = 1
    ERROR = 2


FINAL = frozenset({Outcome.REJECTED, Outcome.COMPLETED, Outcome.SUPERSEDED,
                   Outcome.CANCELLED, Outcome.ABORTED})

_NEXT = {
    None: {Outcome.PLANNED, Outcome.REJECTED, Outcome.SUPERSEDED, Outcome.CANCELLED},
    Outcome.PLANNED: {Outcome.CYCLE, Outcome.COMPLETED, Outcome.SUPERSEDED,
                      Outcome.CANCELLED, Outcome.ABORTED},
    Outcome.CYCLE: {Outcome.CYCLE, Outcome.COMPLETED, Outcome.SUPERSEDED, Outcome.CANCELLED,
                    Outcome.ABORTED},
}

# superseded is the normal way of replanning, a cancel is asked for: neither is an error
DEFAULT_LEVEL = {Outcome.PLANNED: Level.OK, Outcome.CYCLE: Level.OK, Outcome.COMPLETED: Level.OK,
                 Outcome.SUPERSEDED: Level.OK, Outcome.CANCELLED: Level.WARN,
                 Outcome.REJECTED: Level.ERROR, Outcome.ABORTED: Level.ERROR}


class LifecycleError(Traj5455Error, RuntimeError):
    """A transition the lifecycle does not allow: a bug in the caller, not bad input."""


@dataclass(frozen=True)
class OutcomeEvent:
    """What happened to a request. ``values``: key/value details (all strings)."""

    request_id: int
    outcome: Outcome
    level: Level
    reason: str
    time: float
    values: dict[str, str] = field(default_factory=dict)


class OutcomeLog:
    """Lifecycles of the requests not yet final, and the details their events carry."""

    def __init__(self):
        self._state: dict[int, Outcome | None] = {}
        self._details: dict[int, dict[str, str]] = {}

    def receive(self, request_id: int) -> None:
        if request_id in self._state:
            raise LifecycleError(f"request {request_id} was already received")
        self._state[request_id] = None
        self._details[request_id] = {"request_id": str(request_id)}

    def state(self, request_id: int) -> Outcome | None:
        """The last outcome of an open request (None: received, not yet planned)."""
        return self._state[request_id]

    def is_open(self, request_id: int) -> bool:
        return request_id in self._state

    def open_ids(self) -> list[int]:
        return sorted(self._state)

    def record(self, request_id: int, outcome: Outcome, reason: str, time: float,
               values: dict[str, str] | None = None,
               level: Level | None = None) -> OutcomeEvent:
        """Move the request to ``outcome``; its event carries all details so far."""
        if request_id not in self._state:
            raise LifecycleError(f"request {request_id}: {outcome.value} after its final "
                                 f"outcome (or never received)")
        current = self._state[request_id]
        if outcome not in _NEXT[current]:
            raise LifecycleError(f"request {request_id}: {outcome.value} cannot follow "
                                 f"{current.value if current else 'received'}")
        details = self._details[request_id]
        details.update(values or {})
        event = OutcomeEvent(request_id, outcome,
                             DEFAULT_LEVEL[outcome] if level is None else level,
                             reason, time, dict(details))
        if outcome in FINAL:
            del self._state[request_id]
            del self._details[request_id]
        else:
            self._state[request_id] = outcome
        return event
