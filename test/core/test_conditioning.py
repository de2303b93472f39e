"""Wide duration ranges and long sequences: finite, exact interpolation, continuity."""

import numpy as np
import pytest

from traj5455_ros.core import interpolate


@pytest.mark.parametrize("method", ["5455", "545", "5555", "bspl5j", "spl3j"])
def test_durations_from_a_millisecond_to_a_quarter_hour(method):
    rng = np.random.default_rng(3)
    durations = 10.0 ** rng.uniform(-3, 3, 199)
    durations[:2] = [1e-3, 1e3]       # the extremes side by side
    positions = rng.normal(size=(200, 3))
    trajectory = interpolate(positions, durations, method)
    assert np.all(np.isfinite(trajectory.normalized))
    assert np.allclose(trajectory.evaluate(trajectory.breakpoints), positions, atol=1e-9)
    assert np.all(np.isfinite(trajectory.peaks().as_array()))


@pytest.mark.parametrize("method", ["5455", "5555"])
def test_ten_thousand_via_points(method):
    rng = np.random.default_rng(4)
    positions = np.cumsum(rng.normal(size=(10_000, 2)), axis=0)
    trajectory = interpolate(positions, rng.uniform(0.5, 2.0, 9_999), method)
    assert np.allclose(trajectory.evaluate(trajectory.breakpoints), positions,
                       rtol=0, atol=1e-8 * np.abs(positions).max())
    assert np.all(np.isfinite(trajectory.peaks().as_array()))
    # velocity continuity at every via point, seen from both sides
    eps = 1e-9
    inner = trajectory.breakpoints[1:-1]
    left = trajectory.evaluate(inner - eps, 1)
    right = trajectory.evaluate(inner + eps, 1)
    scale = np.abs(left).max()
    assert np.abs(left - right).max() < 1e-6 * scale
