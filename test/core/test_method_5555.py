"""5555 has no undamped mode: end effects decay geometrically; 5455's never do."""

import numpy as np
import pytest

from traj5455_ros.core import BoundaryState, interpolate


def via_velocities(method, positions, start=BoundaryState()):
    trajectory = interpolate(positions, np.ones(len(positions) - 1), method, start)
    return trajectory.evaluate(trajectory.breakpoints, 1)[:, 0]


def decay_ratio(method):
    """Per-via-point ratio of the response to a unit start velocity on still points."""
    velocity = np.abs(via_velocities(method, np.zeros(40), BoundaryState(velocity=1.0)))
    return velocity[11:20] / velocity[10:19]


def test_5555_decays_at_the_euler_frobenius_rate():
    # The interior of 5555 is the C4 quintic spline; its recurrence's roots are those of
    # the quintic Euler-Frobenius polynomial λ⁴ + 26λ³ + 66λ² + 26λ + 1.
    roots = np.roots([1, 26, 66, 26, 1])
    slowest_inside = np.max(np.abs(roots[np.abs(roots) < 1]))
    assert np.all(np.abs(np.abs(roots) - 1) > 0.5)      # none near the unit circle
    assert np.allclose(decay_ratio("5555"), slowest_inside, rtol=1e-3)


def test_5455_carries_an_undamped_alternating_mode():
    # λ³ + 11λ² + 11λ + 1 has the root −1: the method document's measured weakness.
    assert np.isclose(np.roots([1, 11, 11, 1]), -1).any()
    assert np.allclose(decay_ratio("5455"), 1.0, rtol=1e-3)


@pytest.mark.parametrize("method, converges", [("5555", True), ("5455", False)])
def test_straight_line_speed(method, converges):
    velocities = via_velocities(method, np.arange(40.0))
    middle = velocities[15:25]
    assert np.allclose(middle, 1.0, atol=1e-3) == converges
    if not converges:   # it alternates, running backwards between some via points
        assert middle.min() < 0 < middle.max()
