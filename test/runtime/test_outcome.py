"""The request lifecycle: allowed transitions, exactly one final outcome, event details."""

import pytest

from traj5455_ros.runtime.outcome import FINAL, Level, LifecycleError, Outcome, OutcomeLog

P, R, C, S, X, A = (Outcome.PLANNED, Outcome.REJECTED, Outcome.COMPLETED, Outcome.SUPERSEDED,
                    Outcome.CANCELLED, Outcome.ABORTED)

ALLOWED = [[R], [S], [X], [P, C], [P, S], [P, X], [P, A]]
REFUSED = [[C], [A], [P, P], [P, R], [R, P], [P, C, S], [S, X], [X, X]]


@pytest.mark.parametrize("path", ALLOWED)
def test_allowed_paths_end_in_exactly_one_final_outcome(path):
    log = OutcomeLog()
    log.receive(1)
    events = [log.record(1, outcome, "", 0.0) for outcome in path]
    assert [e.outcome for e in events] == path
    assert sum(e.outcome in FINAL for e in events) == 1 and events[-1].outcome in FINAL
    assert not log.is_open(1) and log.open_ids() == []


@pytest.mark.parametrize("path", REFUSED)
def test_other_transitions_are_refused(path):
    log = OutcomeLog()
    log.receive(1)
    with pytest.raises(LifecycleError):
        for outcome in path:
            log.record(1, outcome, "", 0.0)


def test_events_carry_the_details_so_far_and_default_levels():
    log = OutcomeLog()
    log.receive(4)
    planned = log.record(4, P, "", 1.0, {"method": "5455", "total_time": "2"})
    final = log.record(4, A, "tracking error", 2.0)
    assert planned.level is Level.OK and final.level is Level.ERROR
    assert final.values == {"request_id": "4", "method": "5455", "total_time": "2"}
    assert final.reason == "tracking error" and final.time == 2.0
    log.receive(5)
    assert log.record(5, P, "no feedback", 3.0, level=Level.WARN).level is Level.WARN
    with pytest.raises(LifecycleError):
        log.receive(5)
