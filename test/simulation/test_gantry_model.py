"""Tests of the simulated gantry plant against closed-form and independently integrated references."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from traj5455_ros.simulation.gantry_model import (
    GantryCommandError,
    GantryModel,
    GantryParameterError,
    GantryParameters,
    GantryState,
)

# -- references --------------------------------------------------------------------------------


def second_order_step(tau: np.ndarray, wn: float, zeta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit step response s, s', s'' of wn^2 / (s^2 + 2 zeta wn s + wn^2); zero for tau < 0.

    s'' is the right limit, so s''(0) = wn^2 (the ZOH input jumps at tau = 0).
    """
    tau = np.asarray(tau, dtype=float)
    t = np.maximum(tau, 0.0)
    if zeta < 1.0:
        sigma, wd = zeta * wn, wn * math.sqrt(1.0 - zeta**2)
        e = np.exp(-sigma * t)
        s = 1.0 - e * (np.cos(wd * t) + sigma / wd * np.sin(wd * t))
        ds = wn**2 / wd * e * np.sin(wd * t)
        dds = wn**2 / wd * e * (wd * np.cos(wd * t) - sigma * np.sin(wd * t))
    elif zeta == 1.0:
        e = np.exp(-wn * t)
        s = 1.0 - e * (1.0 + wn * t)
        ds = wn**2 * t * e
        dds = wn**2 * e * (1.0 - wn * t)
    else:
        root = math.sqrt(zeta**2 - 1.0)
        p1, p2 = -wn * (zeta - root), -wn * (zeta + root)
        e1, e2 = np.exp(p1 * t), np.exp(p2 * t)
        s = 1.0 + (p2 * e1 - p1 * e2) / (p1 - p2)
        ds = wn**2 * (e1 - e2) / (p1 - p2)
        dds = wn**2 * (p1 * e1 - p2 * e2) / (p1 - p2)
    before = tau < 0.0
    return (np.where(before, 0.0, s), np.where(before, 0.0, ds), np.where(before, 0.0, dds))


def run(model: GantryModel, commands) -> list[GantryState]:
    """States at t_0 (before any step) and after each command."""
    return [model.measured_state] + [model.step(c) for c in commands]


def stack(states: list[GantryState], name: str) -> np.ndarray:
    return np.array([getattr(s, name) for s in states])


def zero_crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    k = np.flatnonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))
    return t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])


def interpolated_peaks(y: np.ndarray) -> np.ndarray:
    """Heights of the local maxima of y, refined by a parabola through three samples."""
    k = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    left, mid, right = y[k - 1], y[k], y[k + 1]
    offset = 0.5 * (left - right) / (left - 2.0 * mid + right)
    return mid - 0.25 * (left - right) * offset


# -- servo -------------------------------------------------------------------------------------


@pytest.mark.parametrize("h", [1e-4, 5e-4, 2e-3, 5e-3, 2e-2])
@pytest.mark.parametrize("zeta", [0.3, 0.9, 1.0, 2.0])
def test_servo_step_response_matches_analytic_with_one_sample_delay(h: float, zeta: float) -> None:
    wn = 2.0 * math.pi * 5.0
    x0 = np.array([0.2, -0.1, 0.05])
    target = np.array([1.2, -0.6, 0.05 + 1e-3])
    model = GantryModel(GantryParameters(servo_bandwidth=wn, servo_damping=zeta), x0, step=h)
    n = max(int(round(0.6 / h)), 60)
    states = run(model, [target] * n)

    t = np.arange(n + 1) * h
    # The command given at t_0 starts acting at t_1: the response is the step response shifted by h.
    s, ds, dds = second_order_step(t - h, wn, zeta)
    delta = target - x0
    np.testing.assert_allclose([st_.time for st_ in states], t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(stack(states, "position"), x0 + np.outer(s, delta), rtol=0, atol=1e-9 * np.abs(delta).max())
    np.testing.assert_allclose(stack(states, "velocity"), np.outer(ds, delta), rtol=0, atol=1e-9 * wn * np.abs(delta).max())
    np.testing.assert_allclose(stack(states, "acceleration"), np.outer(dds, delta), rtol=0, atol=1e-9 * wn**2 * np.abs(delta).max())
    # The delay itself: nothing has moved at t_1, but the drive is already accelerating.
    np.testing.assert_allclose(states[1].position, x0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(states[1].acceleration, wn**2 * delta, rtol=1e-12)


def test_servo_per_axis_parameters_are_independent() -> None:
    wn = np.array([20.0, 40.0, 80.0])
    zeta = np.array([0.5, 1.0, 1.5])
    h = 1e-3
    model = GantryModel(GantryParameters(servo_bandwidth=tuple(wn), servo_damping=zeta), [0, 0, 0], h)
    states = run(model, [[1.0, 1.0, 1.0]] * 400)
    t = np.arange(401) * h
    for j in range(3):
        s, _, _ = second_order_step(t - h, wn[j], zeta[j])
        np.testing.assert_allclose(stack(states, "position")[:, j], s, rtol=0, atol=1e-9)


def _reference_trajectory(params: GantryParameters, x0: np.ndarray, h: float, commands: np.ndarray):
    """Independent integration in absolute end-effector coordinates y (not the model's q = y - x):

    x'' = wn^2 (u - x) - 2 zeta wn x',   y'' = -2 zm wm (y' - x') - wm^2 (y - x).
    Returns rows of [x, v, a, a_ee] at every sample instant, accelerations as right limits.
    """
    wn, zn = params.servo_bandwidth, params.servo_damping
    wm, zm = 2 * math.pi * params.mode_frequency, params.mode_damping
    coupled = np.isin(np.arange(x0.size), params.mode_axes if params.mode_axes is not None else range(x0.size))

    def accelerations(state, u):
        x, v, y, w = state.reshape(4, -1)
        a = wn**2 * (u - x) - 2 * zn * wn * v
        a_ee = np.where(coupled, -2 * zm * wm * (w - v) - wm**2 * (y - x), a)
        return a, a_ee

    def rhs(_t, state, u):
        _, v, _, w = state.reshape(4, -1)
        a, a_ee = accelerations(state, u)
        return np.concatenate([v, a, w, a_ee])

    state = np.concatenate([x0, np.zeros_like(x0), x0, np.zeros_like(x0)])
    acting = x0.copy()
    rows = []
    for k in range(len(commands) + 1):
        a, a_ee = accelerations(state, acting)
        x, v = state.reshape(4, -1)[:2]
        rows.append(np.concatenate([x, v, a, a_ee]))
        if k == len(commands):
            break
        sol = solve_ivp(rhs, (0.0, h), state, args=(acting,), method="DOP853", rtol=1e-12, atol=1e-14)
        state = sol.y[:, -1]
        acting = commands[k]  # one-sample delay: the command of step k acts from t_{k+1}
    return np.array(rows)


@pytest.mark.parametrize("mode_axes", [None, (2,), ()])
def test_full_model_matches_independent_integration(mode_axes) -> None:
    params = GantryParameters(
        servo_bandwidth=2 * math.pi * 6, servo_damping=0.7, mode_frequency=9.0, mode_damping=0.05, mode_axes=mode_axes
    )
    h = 5e-3
    x0 = np.array([0.1, 0.0, -0.2])
    rng = np.random.default_rng(7)
    commands = x0 + np.repeat(rng.uniform(-0.3, 0.3, size=(12, 3)), 6, axis=0)
    states = run(GantryModel(params, x0, h), commands)
    got = np.hstack([stack(states, n) for n in ("position", "velocity", "acceleration", "end_effector_acceleration")])
    want = _reference_trajectory(params, x0, h, commands)
    scale = np.abs(want).max(axis=0) + 1e-12
    np.testing.assert_allclose(got / scale, want / scale, rtol=0, atol=1e-8)
    if mode_axes == (2,):
        a, ee = stack(states, "acceleration"), stack(states, "end_effector_acceleration")
        np.testing.assert_allclose(ee[:, :2], a[:, :2], rtol=1e-12, atol=1e-9)
        assert np.abs(ee[:, 2] - a[:, 2]).max() > 1.0  # the flexible axis really rings


def test_effort_is_mass_times_acceleration() -> None:
    masses = (12.0, 8.0, 3.5)
    model = GantryModel(GantryParameters(masses=masses, acceleration_noise_std=0.5, seed=3), [0, 0, 0], 0.005)
    for _ in range(20):
        s = model.step([0.3, -0.2, 0.1])
        np.testing.assert_allclose(s.effort, np.array(masses) * s.acceleration, rtol=1e-14)
        np.testing.assert_allclose(model.true_state.effort, np.array(masses) * model.true_state.acceleration, rtol=1e-14)


# -- flexible mode -----------------------------------------------------------------------------


@pytest.mark.parametrize(("frequency", "damping"), [(6.0, 0.02), (3.0, 0.05), (12.0, 0.01), (20.0, 0.1)])
def test_flexible_mode_free_decay_frequency_and_damping(frequency: float, damping: float) -> None:
    h = 1e-3
    params = GantryParameters(
        servo_bandwidth=2 * math.pi * 8, servo_damping=0.9, mode_frequency=frequency, mode_damping=damping, mode_axes=(2,)
    )
    model = GantryModel(params, [0.0, 0.0, 0.0], h)
    settle = int(0.6 / h)  # the servo transient (decay rate ~45 1/s) is gone by then; the mode rings on
    cycles = 10
    n = settle + int(cycles / frequency / h) + 5
    states = run(model, [[0.0, 0.0, 0.05]] * n)
    t = np.arange(n + 1)[settle:] * h
    ee = stack(states, "end_effector_acceleration")[settle:, 2]
    assert np.abs(stack(states, "acceleration")[settle:, 2]).max() < 1e-6 * np.abs(ee).max()

    crossings = zero_crossings(t, ee)
    damped_period = 2.0 * np.mean(np.diff(crossings))
    peaks = interpolated_peaks(ee)[: cycles - 1]
    log_decrement = math.log(peaks[0] / peaks[-1]) / (len(peaks) - 1)
    zeta = log_decrement / math.sqrt(4 * math.pi**2 + log_decrement**2)
    natural_frequency = 1.0 / (damped_period * math.sqrt(1.0 - zeta**2))

    assert natural_frequency == pytest.approx(frequency, rel=2e-3)
    assert zeta == pytest.approx(damping, rel=2e-2)


def test_end_effector_is_rigid_without_mode() -> None:
    model = GantryModel(GantryParameters(mode_axes=()), [0, 0, 0], 0.002)
    states = run(model, [[0.1, 0.2, 0.3]] * 200)
    np.testing.assert_allclose(stack(states, "end_effector_acceleration"), stack(states, "acceleration"), rtol=1e-12, atol=1e-9)


# -- limits, hold, non-finite commands -----------------------------------------------------------


def test_commands_beyond_limits_are_clamped_flagged_and_counted() -> None:
    params = GantryParameters(position_min=(-1.0, -1.0, 0.0), position_max=(1.0, 1.0, 0.5))
    model = GantryModel(params, [0.0, 0.0, 0.0], 0.005)

    s = model.step([2.0, -3.0, 0.25])
    np.testing.assert_array_equal(s.clamped, [True, True, False])
    np.testing.assert_array_equal(model.clamp_counts, [1, 1, 0])

    s = model.step([1e300, 0.5, -np.finfo(float).max])
    np.testing.assert_array_equal(s.clamped, [True, False, True])
    np.testing.assert_array_equal(model.clamp_counts, [2, 1, 1])

    s = model.step([1.0, -1.0, 0.5])  # exactly on the limits is not clamping
    np.testing.assert_array_equal(s.clamped, [False, False, False])
    for _ in range(600):
        s = model.step(None)  # holding an already-clamped command is not clamping again
        assert not s.clamped.any()
    np.testing.assert_array_equal(model.clamp_counts, [2, 1, 1])
    np.testing.assert_allclose(s.position, [1.0, -1.0, 0.5], atol=1e-9)

    for _ in range(600):
        s = model.step([5.0, 5.0, 5.0])
    np.testing.assert_allclose(s.position, [1.0, 1.0, 0.5], atol=1e-9)
    np.testing.assert_array_equal(model.clamp_counts, [602, 601, 601])


def test_scalar_limits_apply_to_every_axis() -> None:
    model = GantryModel(GantryParameters(position_min=-0.5, position_max=0.5), [0, 0, 0], 0.01)
    s = model.step([0.7, -0.7, 0.1])
    np.testing.assert_array_equal(s.clamped, [True, True, False])


def test_none_holds_the_initial_position() -> None:
    x0 = [0.3, -0.4, 1.1]
    model = GantryModel(GantryParameters(), x0, 0.005)
    for _ in range(1000):
        s = model.step(None)
    # Rounding only (Ad x0 + Bd x0 is x0 to within an ulp), and it does not grow.
    np.testing.assert_allclose(s.position, x0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(s.velocity, 0.0, atol=1e-12)
    np.testing.assert_allclose(s.end_effector_acceleration, 0.0, atol=1e-9)
    assert s.time == pytest.approx(5.0)


def test_none_keeps_converging_to_the_last_command() -> None:
    model = GantryModel(GantryParameters(), [0, 0, 0], 0.005)
    target = np.array([0.4, -0.25, 0.1])
    model.step(target)
    ringing = []
    for _ in range(2000):  # 10 s: the servo has settled, the lightly damped mode has decayed a lot
        s = model.step(None)
        ringing.append(np.abs(s.end_effector_acceleration).max())
    np.testing.assert_allclose(s.position, target, atol=1e-9)
    np.testing.assert_allclose(s.velocity, 0.0, atol=1e-8)
    assert max(ringing[-200:]) < 2e-3 * max(ringing)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_command_holds_whole_previous_command_and_is_reported(bad: float) -> None:
    model = GantryModel(GantryParameters(), [0, 0, 0], 0.005)
    twin = GantryModel(GantryParameters(), [0, 0, 0], 0.005)
    good = [0.1, 0.2, 0.3]
    model.step(good)
    twin.step(good)
    s = model.step([0.5, bad, 0.5])
    twin.step(None)
    np.testing.assert_array_equal(s.rejected, [False, True, False])
    assert not s.clamped.any()
    np.testing.assert_array_equal(model.rejected_counts, [0, 1, 0])
    for _ in range(50):
        s, t = model.step(None), twin.step(None)
        np.testing.assert_array_equal(s.position, t.position)  # as if the bad command never came
        assert not s.rejected.any()
    s = model.step([bad, bad, 0.0])
    np.testing.assert_array_equal(model.rejected_counts, [1, 2, 0])
    assert np.all(np.isfinite(s.position))


@pytest.mark.parametrize("command", [[0.0, 0.0], [[0.0, 0.0, 0.0]], 0.0, ["a", "b", "c"]])
def test_malformed_command_raises_without_advancing(command) -> None:
    model = GantryModel(GantryParameters(), [0, 0, 0], 0.005)
    with pytest.raises(GantryCommandError, match="command") as info:
        model.step(command)
    assert isinstance(info.value, ValueError)
    assert model.measured_state.time == 0.0


# -- noise and determinism ---------------------------------------------------------------------


def _noisy_run(seed: int, n: int = 300, **noise) -> list[GantryState]:
    params = GantryParameters(seed=seed, **noise)
    rng = np.random.default_rng(11)
    commands = rng.uniform(-0.2, 0.2, size=(n, 3))
    return run(GantryModel(params, [0, 0, 0], 0.005), commands)


def test_same_seed_and_inputs_give_identical_outputs() -> None:
    noise = dict(noise_std=1e-3, velocity_noise_std=1e-2, acceleration_noise_std=0.1)
    first, second = _noisy_run(5, **noise), _noisy_run(5, **noise)
    other = _noisy_run(6, **noise)
    for name in ("position", "velocity", "acceleration", "end_effector_acceleration", "effort"):
        np.testing.assert_array_equal(stack(first, name), stack(second, name))
        assert not np.array_equal(stack(first, name), stack(other, name))


def test_noise_is_white_with_the_configured_spread_and_leaves_the_dynamics_alone() -> None:
    stds = dict(noise_std=2e-4, velocity_noise_std=3e-3, acceleration_noise_std=0.05)
    n = 20000
    noisy = GantryModel(GantryParameters(seed=42, **stds), [0, 0, 0], 0.005)
    clean = GantryModel(GantryParameters(), [0, 0, 0], 0.005)
    rng = np.random.default_rng(1)
    names = ("position", "velocity", "acceleration", "end_effector_acceleration")
    errors = {k: [] for k in names}
    truth_seen_by_noisy, truth = [], []
    for k in range(n):
        command = rng.uniform(-0.1, 0.1, size=3) if k % 50 == 0 else None
        measured, clean_state = noisy.step(command), clean.step(command)
        truth_seen_by_noisy.append([getattr(noisy.true_state, name) for name in names])
        truth.append([getattr(clean_state, name) for name in names])
        for name, e in errors.items():
            e.append(getattr(measured, name) - getattr(clean_state, name))
    # The noise must not feed back into the plant: its true state is the clean one, bit for bit.
    np.testing.assert_array_equal(np.array(truth_seen_by_noisy), np.array(truth))
    expected = dict(
        position=stds["noise_std"],
        velocity=stds["velocity_noise_std"],
        acceleration=stds["acceleration_noise_std"],
        end_effector_acceleration=stds["acceleration_noise_std"],
    )
    for name, e in errors.items():
        e = np.array(e)
        sigma = expected[name]
        np.testing.assert_allclose(e.std(axis=0), sigma, rtol=0.03)
        assert np.all(np.abs(e.mean(axis=0)) < 4 * sigma / math.sqrt(n))
        lag1 = np.mean(e[1:] * e[:-1], axis=0) / e.var(axis=0)
        assert np.all(np.abs(lag1) < 0.05)  # white: not accumulated into the state


def test_reading_state_does_not_advance_time_or_noise() -> None:
    params = GantryParameters(noise_std=1e-3, seed=9)
    looked, plain = GantryModel(params, [0, 0, 0], 0.01), GantryModel(params, [0, 0, 0], 0.01)
    for _ in range(10):
        a, b = looked.measured_state, looked.measured_state
        assert a is b
        _ = looked.true_state
        np.testing.assert_array_equal(looked.step([0.1, 0.1, 0.1]).position, plain.step([0.1, 0.1, 0.1]).position)
    assert looked.measured_state.time == pytest.approx(0.1)


def test_state_arrays_are_read_only() -> None:
    model = GantryModel(GantryParameters(), [0, 0, 0], 0.005)
    s = model.step([1.0, 0.0, 0.0])
    for name in ("position", "velocity", "acceleration", "end_effector_acceleration", "effort", "clamped", "rejected"):
        with pytest.raises(ValueError):
            getattr(s, name)[0] = 1


def test_defaults_make_a_three_axis_gantry() -> None:
    model = GantryModel(GantryParameters(), initial_positions=[0, 0, 0], step=0.005)
    assert model.num_axes == 3 and model.step_size == 0.005
    s = model.measured_state
    assert s.position.shape == s.effort.shape == s.clamped.shape == s.rejected.shape == (3,)
    assert s.clamped.dtype == bool and not s.rejected.any()


def test_parameters_are_normalised_and_hashable() -> None:
    p = GantryParameters(masses=np.array([1.0, 2.0, 3.0]), mode_axes=[2], position_min=[-1, -1, -1])
    assert p.masses == (1.0, 2.0, 3.0) and p.mode_axes == (2,) and p.position_min == (-1.0, -1.0, -1.0)
    assert hash(p) == hash(GantryParameters(masses=(1, 2, 3), mode_axes=(2,), position_min=(-1, -1, -1)))


def test_state_built_by_hand_defaults_rejected_to_false() -> None:
    z = np.zeros(2)
    s = GantryState(0.0, z, z, z, z, z, np.zeros(2, dtype=bool))
    np.testing.assert_array_equal(s.rejected, [False, False])


# -- stability ---------------------------------------------------------------------------------


def _impulse_l1_bounds(wn: float, zn: float, fm: float, zm: float, coupled: bool) -> np.ndarray:
    """Upper estimates of |y|_max / |u|_max for y = [x, v, a, a_ee] of one axis from zero state.

    For an LTI system, any input bounded by 1 gives |y(t)| <= |D| + integral |h(t)| dt. The
    integral is a Riemann sum of the impulse response from the continuous model, written here
    independently of the one under test.
    """
    wm = 2 * math.pi * fm
    c = 1.0 if coupled else 0.0
    ca = np.array([-wn**2, -2 * zn * wn, 0.0, 0.0])
    a = np.array(
        [[0, 1, 0, 0], ca, [0, 0, 0, 1], -c * ca + np.array([0, 0, -wm**2, -2 * zm * wm])], dtype=float
    )
    b = np.array([0.0, wn**2, 0.0, -c * wn**2])
    cc = np.array([[1, 0, 0, 0], [0, 1, 0, 0], ca, (1 - c) * ca + np.array([0, 0, -wm**2, -2 * zm * wm])], dtype=float)
    d = np.array([0.0, 0.0, wn**2, (1 - c) * wn**2])

    poles = np.linalg.eigvals(a)
    slowest = -poles.real.max()
    dt = 2 * math.pi / np.abs(poles).max() / 150
    horizon = 16.0 / slowest
    inner = 256
    outer = int(horizon / (dt * inner)) + 1
    phi = expm(a * dt)
    right = np.empty((inner, 4))
    right[0] = b
    for i in range(1, inner):
        right[i] = phi @ right[i - 1]
    jump = np.linalg.matrix_power(phi, inner)
    left = np.empty((outer, 4, 4))
    left[0] = cc
    for k in range(1, outer):
        left[k] = left[k - 1] @ jump
    impulse = np.einsum("koa,ia->kio", left, right)
    return 1.05 * np.abs(impulse).sum(axis=(0, 1)) * dt + np.abs(d) + 1e-9


# derandomize: the same examples on every run (no flakes, nothing written to .hypothesis/).
@settings(max_examples=40, deadline=None, database=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(
    h=st.floats(1e-4, 2e-2),
    bandwidth_hz=st.floats(2.0, 20.0),
    servo_damping=st.floats(0.1, 2.0),
    mode_frequency=st.floats(2.0, 20.0),
    mode_damping=st.floats(0.02, 0.5),
    num_axes=st.integers(1, 3),
    mode_mask=st.integers(0, 7),
    pattern=st.sampled_from(["random", "square_at_mode", "square_at_servo"]),
    seed=st.integers(0, 2**32 - 1),
)
def test_bounded_command_gives_bounded_response(
    h, bandwidth_hz, servo_damping, mode_frequency, mode_damping, num_axes, mode_mask, pattern, seed
) -> None:
    wn = 2 * math.pi * bandwidth_hz
    mode_axes = tuple(j for j in range(num_axes) if mode_mask >> j & 1)
    params = GantryParameters(
        servo_bandwidth=wn,
        servo_damping=servo_damping,
        mode_frequency=mode_frequency,
        mode_damping=mode_damping,
        mode_axes=mode_axes,
    )
    model = GantryModel(params, np.zeros(num_axes), h)
    n = 500
    t = np.arange(n) * h
    rng = np.random.default_rng(seed)
    if pattern == "random":
        commands = rng.uniform(-1.0, 1.0, size=(n, num_axes))
    else:
        # Resonant bang-bang input: close to the worst case a bounded command can do.
        if pattern == "square_at_mode":
            w = 2 * math.pi * mode_frequency
        else:  # the servo's resonant peak, or its natural frequency when it has none
            w = wn * math.sqrt(1 - 2 * servo_damping**2) if servo_damping < 0.7 else wn
        commands = np.sign(np.sin(w * t + rng.uniform(0, 2 * math.pi, size=(num_axes, 1)))).T
    commands = np.clip(commands, -1.0, 1.0)
    states = run(model, commands)
    outputs = np.stack(
        [stack(states, name) for name in ("position", "velocity", "acceleration", "end_effector_acceleration")], axis=-1
    )  # (steps, J, 4)
    assert np.all(np.isfinite(outputs))
    bounds = {c: _impulse_l1_bounds(wn, servo_damping, mode_frequency, mode_damping, c) for c in (False, True)}
    for j in range(num_axes):
        peak = np.abs(outputs[:, j, :]).max(axis=0)
        assert np.all(peak <= bounds[j in mode_axes]), (j, peak, bounds[j in mode_axes])


# -- parameter validation ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("parameters", "model_kwargs", "field"),
    [
        (dict(servo_bandwidth=0.0), {}, "servo_bandwidth"),
        (dict(servo_bandwidth=-5.0), {}, "servo_bandwidth"),
        (dict(servo_bandwidth=math.nan), {}, "servo_bandwidth"),
        (dict(servo_bandwidth=(50.0, 50.0)), {}, "servo_bandwidth"),
        (dict(servo_bandwidth="fast"), {}, "servo_bandwidth"),
        (dict(servo_damping=-1.0), {}, "servo_damping"),
        (dict(servo_damping=0.0), {}, "servo_damping"),
        (dict(servo_damping=(0.9, 0.9, math.inf)), {}, "servo_damping"),
        (dict(mode_frequency=0.0), {}, "mode_frequency"),
        (dict(mode_frequency=None), {}, "mode_frequency"),
        (dict(mode_damping=-0.01), {}, "mode_damping"),
        (dict(mode_damping=[[0.1]]), {}, "mode_damping"),
        (dict(masses=0.0), {}, "masses"),
        (dict(masses=(1.0, 2.0)), {}, "masses"),
        (dict(masses=()), {}, "masses"),
        (dict(position_min=(-1, -1)), {}, "position_min"),
        (dict(position_max=(1, 1, 1, 1)), {}, "position_max"),
        (dict(position_min=1.0, position_max=0.0), {}, "position_min"),
        (dict(position_min=(0, 0, 2), position_max=(1, 1, 1)), {}, "position_min"),
        (dict(position_min=math.nan), {}, "position_min"),
        (dict(position_max=-math.inf), {}, "position_max"),
        (dict(noise_std=-1e-3), {}, "noise_std"),
        (dict(noise_std=(1e-3, 1e-3, 1e-3)), {}, "noise_std"),
        (dict(velocity_noise_std=-1.0), {}, "velocity_noise_std"),
        (dict(acceleration_noise_std=math.inf), {}, "acceleration_noise_std"),
        (dict(seed=-1), {}, "seed"),
        (dict(seed=1.5), {}, "seed"),
        (dict(mode_axes=(3,)), {}, "mode_axes"),
        (dict(mode_axes=(0, 0)), {}, "mode_axes"),
        (dict(mode_axes=(-1,)), {}, "mode_axes"),
        (dict(mode_axes=(1.0,)), {}, "mode_axes"),
        ({}, dict(step=0.0), "step"),
        ({}, dict(step=-0.005), "step"),
        ({}, dict(step=math.nan), "step"),
        ({}, dict(step="5ms"), "step"),
        ({}, dict(initial_positions=[0.0, math.nan, 0.0]), "initial_positions"),
        ({}, dict(initial_positions=[]), "initial_positions"),
        ({}, dict(initial_positions=0.0), "initial_positions"),
        ({}, dict(initial_positions=[[0.0, 0.0, 0.0]]), "initial_positions"),
        (dict(position_max=0.5), dict(initial_positions=[0.0, 0.6, 0.0]), "initial_positions"),
    ],
)
def test_invalid_parameters_name_the_field(parameters, model_kwargs, field) -> None:
    kwargs = dict(initial_positions=[0.0, 0.0, 0.0], step=0.005) | model_kwargs
    with pytest.raises(GantryParameterError, match=rf"^{field}: ") as info:
        GantryModel(GantryParameters(**parameters), **kwargs)
    assert isinstance(info.value, ValueError)


def test_non_parameters_object_is_rejected() -> None:
    with pytest.raises(GantryParameterError, match="^parameters: "):
        GantryModel({"servo_damping": 0.9}, [0, 0, 0], 0.005)  # type: ignore[arg-type]
