"""The closed-form roots behind the exact peaks, against numpy.roots on random
polynomials, including the degenerate leading coefficients that quartic pieces give; the
runner-up extremes against the same roots."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from traj5455_ros.core import METHODS, interpolate
from traj5455_ros.core.peaks import (_DEGENERATE, _SAME_POINT, _cubic_roots, _quadratic_roots,
                                     candidate_extremes, peak_values, piece_peaks,
                                     runner_up_peaks)

root = st.floats(-2, 2, allow_nan=False)
leading = st.floats(0.1, 10).flatmap(lambda x: st.sampled_from([x, -x]))


def from_roots(scale, roots):
    """Coefficients low power first of scale · Π (s - root)."""
    return scale * np.poly(roots)[::-1]


def assert_found(found, expected):
    """Every simple root is found. A double root may be missed (rounding can make it a
    complex pair): the polynomial whose extremes are sought has none there, its slope
    keeps its sign; triple roots have a test of their own."""
    expected = np.asarray(expected, dtype=float)
    for value in expected:
        if np.sum(np.abs(expected - value) < 1e-3) == 1:
            assert np.nanmin(np.abs(found - value)) <= 1e-6, (found, expected)


@given(scale=leading, roots=st.tuples(root, root, root), complex_pair=st.booleans())
def test_cubic_roots_contain_every_real_root(scale, roots, complex_pair):
    expected = np.array(roots)
    if complex_pair:   # the second and third as the pair re ± i·(1 + |im|)
        roots = (roots[0], roots[1] + (1 + abs(roots[2])) * 1j, roots[1] - (1 + abs(roots[2])) * 1j)
        expected = expected[:1]
    coefficients = np.real(from_roots(scale, roots))
    with np.errstate(divide="ignore", invalid="ignore"):
        found = _cubic_roots(*(np.array([c]) for c in coefficients))[:, 0]
    assert_found(found, expected)
    # numpy's companion-matrix roots agree (an independent method; it is itself
    # inexact at clustered roots, eps^(1/3) at a triple one)
    if np.min(np.abs(np.subtract.outer(roots, roots))[~np.eye(3, dtype=bool)]) > 1e-3:
        companion = np.roots(coefficients[::-1])
        assert_found(found, companion[np.abs(companion.imag) < 1e-9].real)


@given(scale=leading, roots=st.tuples(root, root), linear=st.booleans())
def test_quadratic_roots_contain_every_real_root_also_of_linear_rows(scale, roots, linear):
    coefficients = from_roots(scale, roots[:1] if linear else roots)
    coefficients = np.append(coefficients, [0.0] * (3 - len(coefficients)))
    found = np.empty((2, 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        _quadratic_roots(*(np.array([c]) for c in coefficients), out=found)
    assert_found(found[:, 0], roots[:1] if linear else roots)


def brute_peaks(normalized):
    """(3, P·J) max |derivative| on [0, 1] by dense sampling plus the closed forms' own
    candidate points, evaluated with numpy.polyval (an independent evaluation)."""
    pieces, _, joints = normalized.shape
    s = np.linspace(0.0, 1.0, 2001)
    out = np.zeros((3, pieces * joints))
    for order in (1, 2, 3):
        for column, (p, j) in enumerate(np.ndindex(pieces, joints)):
            poly = np.polyder(normalized[p, ::-1, j], order)
            out[order - 1, column] = np.abs(np.polyval(poly, s)).max()
    return out


@given(seed=st.integers(0, 2**32 - 1), degenerate=st.sampled_from(["none", "zero", "tiny"]))
def test_candidate_extremes_reach_every_sampled_peak_of_random_pieces(seed, degenerate):
    rng = np.random.default_rng(seed)
    normalized = rng.normal(size=(4, 6, 3))
    if degenerate == "zero":
        normalized[:, 5] = 0.0            # quartic pieces: the velocity's slope is quadratic
    elif degenerate == "tiny":
        normalized[:, 5] *= _DEGENERATE * 1e-3
    points, values = candidate_extremes(normalized)
    assert np.all((points >= 0) & (points <= 1))
    peaks = values.max(axis=0).reshape(3, -1)
    sampled = brute_peaks(normalized)
    assert np.all(peaks >= sampled * (1 - 1e-12))
    # and not above the polynomial's true maximum (sampling misses at most a hair)
    assert np.all(peaks <= sampled * (1 + 1e-5) + 1e-12)


def test_a_triple_root_inside_the_piece_is_a_candidate():
    # velocity (s - 1/2)⁴ / 4 - 1: its slope (s - 1/2)³ has p = q = 0 exactly in
    # Viète's form (0/0 there), and |velocity| peaks at s = 1/2 only
    velocity = np.array([1 / 64 - 1, -1 / 8, 3 / 8, -1 / 2, 1 / 4])   # low power first
    normalized = np.zeros((1, 6, 1))
    normalized[0, 1:, 0] = velocity / np.arange(1, 6)   # ĉ_k = velocity_(k-1) / k
    points, values = candidate_extremes(normalized)
    assert 0.5 in points[2:, 0]
    assert values[:, 0].max() == 1.0


def test_peak_values_are_the_values_of_piece_peaks():
    rng = np.random.default_rng(5)
    for method in METHODS:
        trajectory = interpolate(rng.normal(size=(9, 3)), rng.uniform(0.2, 2, 8), method)
        values, locations = piece_peaks(candidate_extremes(trajectory.normalized),
                                        trajectory.piece_durations)
        assert np.array_equal(peak_values(trajectory.normalized, trajectory.piece_durations),
                              values)
        assert np.array_equal(trajectory.piece_peaks, values)
        assert np.all((locations >= 0) & (locations <= 1))


def extremes(normalized, order):
    """(s, |derivative|) at the ends and the real roots in [0, 1] of the next derivative of
    one piece, by numpy.roots and numpy.polyval (independent of the closed forms)."""
    poly = np.polyder(normalized[::-1], order)
    slope = np.trim_zeros(np.polyder(poly), "f")
    roots = np.roots(slope) if len(slope) > 1 else np.array([])
    inside = roots[(np.abs(roots.imag) < 1e-9) & (roots.real >= 0) & (roots.real <= 1)].real
    s = np.concatenate([[0.0, 1.0], inside])
    return s, np.abs(np.polyval(poly, s))


@given(seed=st.integers(0, 2**32 - 1), quartic=st.booleans())
def test_the_runner_up_is_the_largest_other_extreme(seed, quartic):
    rng = np.random.default_rng(seed)
    normalized = rng.normal(size=(3, 6, 2))
    if quartic:
        normalized[:, 5] = 0.0
    durations = rng.uniform(0.5, 2.0, 3)
    candidates = candidate_extremes(normalized)
    peaks, peak_locations = piece_peaks(candidates, durations)
    values, locations = runner_up_peaks(candidates, durations)
    for (k, p, j) in np.ndindex(values.shape):
        order, h = k + 1, durations[p] ** (k + 1)
        s, size = extremes(normalized[p, :, j], order)
        others = size[np.abs(s - s[np.argmax(size)]) > _SAME_POINT]
        # the closed forms' candidates also hold the real parts of complex roots, so the
        # runner-up may be larger than the largest other extreme, never than the peak
        expected = others.max() / h if len(others) else 0.0
        assert values[k, p, j] >= expected * (1 - 1e-9) - 1e-12
        assert values[k, p, j] <= peaks[k, p, j] * (1 + 1e-12)
        if values[k, p, j] > 0:
            assert abs(locations[k, p, j] - peak_locations[k, p, j]) > _SAME_POINT
            at = np.polyval(np.polyder(normalized[p, ::-1, j], order), locations[k, p, j])
            assert abs(at) / h == pytest.approx(values[k, p, j], rel=1e-9)


def test_a_jerk_inside_the_piece_nearly_as_large_as_at_its_end_is_the_runner_up():
    # jerk 5.12 s² - 3.84 s - 0.279 in normalized time: 1.001 at s = 1, -0.999 at its
    # vertex s = 0.375, like the pieces where SLP's steps moved the peak between the two
    jerk = np.array([-0.279, -3.84, 5.12])          # low power first
    normalized = np.zeros((1, 6, 1))
    normalized[0, 3:, 0] = jerk / np.array([6.0, 24.0, 60.0])
    candidates = candidate_extremes(normalized)
    values, locations = runner_up_peaks(candidates, np.ones(1))
    peaks, at = piece_peaks(candidates, np.ones(1))
    assert at[2, 0, 0] == 1.0 and peaks[2, 0, 0] == pytest.approx(1.001)
    assert locations[2, 0, 0] == pytest.approx(0.375)
    assert values[2, 0, 0] == pytest.approx(0.999)
