"""Paths shared by tests: random millimetre walks from the origin (a hypothesis strategy), and
via points sampled evenly along straight lines, as MoveIt sends a Cartesian path."""

import numpy as np
from hypothesis import strategies as st


@st.composite
def millimetre_walks(draw, joints: int, points: tuple[int, int], max_step_mm: int):
    """(N, joints) via points from the origin, N in ``points``, each step a whole number of
    millimetres up to ``max_step_mm`` per joint: sub-millimetre displacements are the
    optimizer's own test matter. A walk that would not move ends 5 cm away instead."""
    count = draw(st.integers(*points))
    steps = draw(st.lists(st.lists(st.integers(-max_step_mm, max_step_mm), min_size=joints,
                                   max_size=joints), min_size=count - 1, max_size=count - 1))
    positions = np.vstack([np.zeros(joints), np.cumsum(steps, axis=0) / 1000])
    if np.ptp(positions, axis=0).max() < 1e-3:
        positions[-1] += 0.05
    return positions


def straight_line_path(num_points: int, corners) -> np.ndarray:
    """``num_points`` via points evenly spaced along straight lines through ``corners``."""
    corners = np.asarray(corners)
    where = np.linspace(0, len(corners) - 1, num_points)
    return np.stack([np.interp(where, np.arange(len(corners)), column)
                     for column in corners.T], axis=1)
