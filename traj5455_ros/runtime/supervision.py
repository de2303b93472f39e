"""Feedback supervision: is the measured state fresh, and does it follow the plan?

The tracking error is the largest |measured − commanded| position over the joints, the
commanded position taken at the time the measurement is for (JointState.header.stamp),
not when its message is handled: queueing in the middleware and the executor then costs
nothing. It still includes the servo's lag behind the stream (and the stream's one-period
lead), which ``max_tracking_error`` must allow for. A stamp of zero (unset) or in the
future (another clock) cannot be trusted; the arrival time stands in for it, and then
queueing delay counts too. Feedback older than ``feedback_timeout`` counts as absent: no
tracking check (there is nothing to compare) and an idle start does not use it.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..common.joints import joint_indices
from ..core.errors import FeedbackError, InputError
from ..core.inputs import as_float_array


def measurement_time(stamp: float | None, arrival: float) -> float:
    """The clock time a feedback message is for: its stamp, unless that is unset (None)
    or later than its ``arrival``."""
    return arrival if stamp is None or stamp > arrival else stamp


class Supervisor:
    def __init__(self, joint_names: Sequence[str], feedback_timeout: float,
                 max_tracking_error: float):
        self.joint_names = tuple(joint_names)
        self.feedback_timeout = feedback_timeout
        self.max_tracking_error = max_tracking_error
        self._position: np.ndarray | None = None     # (J,) last measured, configured order
        self._time: float | None = None
        self._error: np.ndarray | None = None        # (J,) |measured − commanded| then

    def record(self, names: Sequence[str], positions: Sequence[float], now: float,
               commanded: np.ndarray | None) -> None:
        """A measurement for clock time ``now`` (see ``measurement_time``); ``commanded``
        (J,) the position commanded then, or None when no motion runs. FeedbackError (the
        message is ignored) for bad names or values."""
        try:
            order = joint_indices(names, self.joint_names, "feedback.name", allow_extra=True)
            values = as_float_array(positions, "feedback.position")
        except InputError as error:
            raise FeedbackError(str(error)) from None
        if values.shape != (len(names),):
            raise FeedbackError(f"feedback.position: need {len(names)} values "
                                f"(one per name), got {values.size}")
        self._position, self._time = values[order], now
        self._error = None if commanded is None else np.abs(self._position - commanded)

    def age(self, now: float) -> float | None:
        """Seconds since the last feedback (None: never any)."""
        return None if self._time is None else now - self._time

    def fresh(self, now: float) -> bool:
        age = self.age(now)
        return age is not None and age <= self.feedback_timeout

    def measured(self, now: float) -> np.ndarray | None:
        """(J,) the measured position, or None when absent or older than the timeout."""
        return self._position if self.fresh(now) else None

    def tracking_error(self, now: float) -> float | None:
        """The fresh tracking error, None without a motion or fresh feedback."""
        if self._error is None or not self.fresh(now):
            return None
        return float(self._error.max())

    def excess(self, now: float) -> str | None:
        """Why the motion must stop, if the fresh tracking error exceeds the maximum."""
        error = self.tracking_error(now)
        if error is None or error <= self.max_tracking_error:
            return None
        joint = self.joint_names[int(np.argmax(self._error))]
        return (f"tracking error: joint {joint!r} is {error:g} from the plan "
                f"(max_tracking_error {self.max_tracking_error:g})")

    def clear_tracking(self) -> None:
        """Forget the tracking error (the motion it was measured against is gone)."""
        self._error = None
