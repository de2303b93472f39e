"""Simulated gantry: the plant shared by the closed-loop simulation and the simulator node.

ROS-free and numpy-only at run time. Per axis ``j`` (SI units: m, s, kg):

* **Servo.** The position command drives a second-order loop
  ``x'' = wn^2 (u(t - h) - x) - 2 zeta wn x'`` where ``wn`` is ``servo_bandwidth``
  [rad/s], ``zeta`` is ``servo_damping`` and ``h`` is the step. The input is held
  constant between samples (zero-order hold) and arrives one sample late: a command
  passed to ``GantryModel.step`` at time ``t_k`` starts acting at ``t_{k+1}``.
* **Flexible mode.** The end effector is a mass on a spring-damper carried by the
  axis. Its deflection relative to the axis obeys
  ``q'' + 2 zm wm q' + wm^2 q = -x''`` (``wm = 2 pi mode_frequency``,
  ``zm = mode_damping``), and the measured end-effector acceleration is the
  absolute one, ``x'' + q'' = -2 zm wm q' - wm^2 q``. The mode does not load the
  axis (the servo is taken as stiff against the payload). Axes not listed in
  ``mode_axes`` have a rigid end effector: its acceleration equals the axis one.
* **Effort** is ``mass * acceleration`` per axis.

Exact discretization: with state ``s = [x, x', q, q']`` (stacked over axes) and
input ``u``, ``expm([[A, B], [0, 0]] h)`` gives ``s_{k+1} = Ad s_k + Bd u``, exact at
the sample instants for any step and unconditionally stable (the continuous
system is). The matrices are built once; ``GantryModel.step`` is two small
matrix-vector products plus the outputs, with no per-axis Python loop.

The acceleration reported at a sample instant is the one *after* the instant
(right limit): ZOH makes ``x''`` jump when the delayed input changes, and the
value after the jump is the acceleration the drive is applying from now on. It
depends only on commands already received, because of the one-sample delay.
Dynamics above the Nyquist frequency (e.g. a 30 Hz mode at a 20 ms step) are
still integrated exactly but appear aliased in the samples, as on real hardware.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from typing import Sequence, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from ..core.errors import InputError
from ..core.inputs import as_float_array, per_joint

__all__ = [
    "GantryCommandError",
    "GantryModel",
    "GantryParameterError",
    "GantryParameters",
    "GantryState",
]

PerAxis = Union[float, Sequence[float]]
"""A scalar applied to every axis, or one value per axis."""


class GantryParameterError(InputError):
    """A model parameter (or constructor argument) is invalid; the message names the field."""


class GantryCommandError(InputError):
    """A command of the wrong shape or type (a caller bug, unlike a non-finite value)."""


def _fmt(value: float) -> str:
    return f"{value:g}"


def _as_float_array(name: str, value: object) -> NDArray[np.float64]:
    if value is None:
        raise GantryParameterError(f"{name}: must be given, got None")
    array = as_float_array(value, name, GantryParameterError, finite=False)
    if array.ndim > 1:
        raise GantryParameterError(
            f"{name}: must be a scalar or a 1-D sequence, got shape {array.shape}"
        )
    if array.ndim == 1 and array.size == 0:
        raise GantryParameterError(f"{name}: must not be empty")
    return array


def _normalize(name: str, value: object, *, allow_zero: bool) -> float | tuple[float, ...]:
    # Stored as float / tuple so the frozen dataclass stays hashable and comparable
    # (numpy arrays would make == ambiguous and the "frozen" record mutable).
    array = _as_float_array(name, value)
    for v in array.ravel():
        if not math.isfinite(v):
            raise GantryParameterError(f"{name}: must be finite, got {_fmt(v)}")
        if v < 0.0 or (v == 0.0 and not allow_zero):
            what = "non-negative" if allow_zero else "positive"
            raise GantryParameterError(f"{name}: must be {what}, got {_fmt(v)}")
    return float(array) if array.ndim == 0 else tuple(float(v) for v in array)


def _normalize_limit(name: str, value: object, open_side: float) -> float | tuple[float, ...] | None:
    if value is None:
        return None
    array = _as_float_array(name, value)
    for v in array.ravel():
        # An infinite bound is allowed only on its open side (-inf for a minimum).
        if math.isnan(v) or v == -open_side:
            raise GantryParameterError(f"{name}: must be finite or {_fmt(open_side)}, got {_fmt(v)}")
    return float(array) if array.ndim == 0 else tuple(float(v) for v in array)


def _check_ordered(low: NDArray[np.float64], high: NDArray[np.float64]) -> None:
    bad = np.flatnonzero(low > high)
    if bad.size:
        j = int(bad[0])
        raise GantryParameterError(
            f"position_min: must not exceed position_max, got {_fmt(low[j])} > {_fmt(high[j])} (axis {j})"
        )


@dataclass(frozen=True)
class GantryParameters:
    """Physical parameters of the simulated gantry (SI units).

    ``PerAxis`` fields take a scalar (the same for every axis) or one value per axis;
    sequences are stored as tuples. Values are checked here; lengths and axis indices by
    ``GantryModel``, which knows the axis count.

    ``servo_bandwidth`` natural frequency ``wn`` of the closed servo loop [rad/s], > 0;
    ``servo_damping`` its damping ratio, > 0; ``mode_frequency`` natural frequency of the
    end effector's flexible mode [Hz, not rad/s], > 0; ``mode_damping`` its damping
    ratio, >= 0 (0 is an undamped idealisation); ``mode_axes`` indices of the axes that
    carry the mode (None: all, (): none, rigid); ``masses`` moving mass per axis [kg],
    > 0 (effort = mass * acceleration); ``position_min``/``position_max`` command limits
    per axis [m] (None: unlimited); ``noise_std``, ``velocity_noise_std``,
    ``acceleration_noise_std`` standard deviations of white Gaussian noise on the measured
    position [m], velocity [m/s] and axis and end-effector acceleration [m/s^2], >= 0;
    ``seed`` of the noise generator, >= 0.
    """

    servo_bandwidth: PerAxis = 2.0 * math.pi * 8.0
    servo_damping: PerAxis = 0.9
    mode_frequency: PerAxis = 6.0
    mode_damping: PerAxis = 0.02
    mode_axes: tuple[int, ...] | None = None
    masses: PerAxis = 10.0
    position_min: PerAxis | None = None
    position_max: PerAxis | None = None
    noise_std: float = 0.0
    velocity_noise_std: float = 0.0
    acceleration_noise_std: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        def put(name: str, value: object) -> None:
            object.__setattr__(self, name, value)

        put("servo_bandwidth", _normalize("servo_bandwidth", self.servo_bandwidth, allow_zero=False))
        put("servo_damping", _normalize("servo_damping", self.servo_damping, allow_zero=False))
        put("mode_frequency", _normalize("mode_frequency", self.mode_frequency, allow_zero=False))
        put("mode_damping", _normalize("mode_damping", self.mode_damping, allow_zero=True))
        put("masses", _normalize("masses", self.masses, allow_zero=False))
        for name in ("noise_std", "velocity_noise_std", "acceleration_noise_std"):
            value = _normalize(name, getattr(self, name), allow_zero=True)
            if isinstance(value, tuple):
                raise GantryParameterError(f"{name}: must be a scalar, got {len(value)} values")
            put(name, value)

        position_min = _normalize_limit("position_min", self.position_min, -math.inf)
        position_max = _normalize_limit("position_max", self.position_max, math.inf)
        if position_min is not None and position_max is not None:
            try:
                low, high = np.broadcast_arrays(np.atleast_1d(position_min), np.atleast_1d(position_max))
            except ValueError:
                pass  # unequal lengths: GantryModel reports them against the axis count
            else:
                _check_ordered(low, high)
        put("position_min", position_min)
        put("position_max", position_max)

        if self.mode_axes is not None:
            try:
                axes = tuple(self._index(a) for a in self.mode_axes)
            except TypeError as exc:
                raise GantryParameterError(
                    f"mode_axes: must be None or a sequence of axis indices, got {self.mode_axes!r}"
                ) from exc
            if any(a < 0 for a in axes):
                raise GantryParameterError(f"mode_axes: indices must be non-negative, got {axes}")
            if len(set(axes)) != len(axes):
                raise GantryParameterError(f"mode_axes: indices must be unique, got {axes}")
            put("mode_axes", axes)

        try:
            seed = self._index(self.seed)
        except TypeError as exc:
            raise GantryParameterError(f"seed: must be an integer, got {self.seed!r}") from exc
        if seed < 0:
            raise GantryParameterError(f"seed: must be non-negative, got {seed}")
        put("seed", seed)

    @staticmethod
    def _index(value: object) -> int:
        if isinstance(value, bool):  # True/False are ints to Python, never meant as indices
            raise TypeError("bool is not an index")
        return operator.index(value)


@dataclass(frozen=True, eq=False)
class GantryState:
    """Measured state at one sample instant; J axes.

    ``time`` since the model was constructed [s]; (J,) arrays: ``position`` [m],
    ``velocity`` [m/s], ``acceleration`` of the axis just after the instant [m/s^2],
    ``end_effector_acceleration`` (absolute, along each axis) [m/s^2], ``effort`` (drive
    force, mass * ``acceleration``) [N], ``clamped`` (the command of the step that
    produced this state was clamped on the axis), ``rejected`` (the command was
    non-finite on the axis, so the whole command was ignored and the previous one held;
    None on construction means all False).

    Arrays are read-only (the record is shared, not copied). ``eq=False`` because
    element-wise array comparison has no single truth value; compare fields with numpy.
    """

    time: float
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    end_effector_acceleration: NDArray[np.float64]
    effort: NDArray[np.float64]
    clamped: NDArray[np.bool_]
    rejected: NDArray[np.bool_] | None = field(default=None)

    def __post_init__(self) -> None:
        if self.rejected is None:
            object.__setattr__(self, "rejected", np.zeros_like(np.asarray(self.clamped), dtype=bool))


class GantryModel:
    """Discrete-time simulated gantry with ``J`` axes (see the module docstring for the physics).

    Commands are position set-points, shape ``(J,)`` [m]:

    * beyond ``position_min``/``position_max`` they are clamped, flagged in
      ``GantryState.clamped`` and counted in ``clamp_counts`` (the true
      position may still overshoot a limit if the servo is underdamped — the limits
      act on the command, as in a drive's set-point limiter);
    * ``None`` holds the last accepted command;
    * with a non-finite entry (nan/inf) the **whole** command is ignored and the last
      accepted one held, flagged in ``GantryState.rejected`` and counted in
      ``rejected_counts``. This is chosen over raising because the model stands
      in for a drive, and a drive with a set-point watchdog holds rather than
      stopping; an exception would leave the plant un-advanced (a gap in simulated
      time) and force every 200 Hz caller to wrap ``step``. The whole vector is held,
      not only the bad axes, so coordinated axes never mix an old and a new set-point.
      A command of the wrong shape is a caller bug and raises ``GantryCommandError``.

    Noise (if any) is added to the reported state only; the dynamics and
    ``true_state`` never see it. Same parameters, seed and commands give
    bit-identical results.
    """

    def __init__(self, parameters: GantryParameters, initial_positions: ArrayLike, step: float) -> None:
        """A plant at rest at ``initial_positions`` ((J,) [m], also the first held command;
        it sets the number of axes J), stepping every ``step`` seconds (the sample period
        ``h``, > 0; exact for any value, 1e-4 to 2e-2 typical)."""
        if not isinstance(parameters, GantryParameters):
            raise GantryParameterError(
                f"parameters: must be a GantryParameters, got {type(parameters).__name__}"
            )
        try:
            h = float(step)
        except (TypeError, ValueError) as exc:
            raise GantryParameterError(f"step: must be a number of seconds, got {step!r}") from exc
        if not (math.isfinite(h) and h > 0.0):
            raise GantryParameterError(f"step: must be positive and finite [s], got {_fmt(h)}")

        x0 = _as_float_array("initial_positions", initial_positions)
        if x0.ndim != 1:
            raise GantryParameterError(
                "initial_positions: must be a 1-D sequence with one value per axis, got a scalar"
            )
        if not np.all(np.isfinite(x0)):
            j = int(np.flatnonzero(~np.isfinite(x0))[0])
            raise GantryParameterError(f"initial_positions: must be finite, axis {j} is {_fmt(x0[j])}")
        num_axes = x0.size
        p = parameters

        def per_axis(name: str, value: object) -> NDArray[np.float64]:
            return per_joint(value, num_axes, name, GantryParameterError, finite=False)

        wn = per_axis("servo_bandwidth", p.servo_bandwidth)
        zn = per_axis("servo_damping", p.servo_damping)
        wm = 2.0 * math.pi * per_axis("mode_frequency", p.mode_frequency)
        zm = per_axis("mode_damping", p.mode_damping)
        masses = per_axis("masses", p.masses)
        low = per_axis("position_min", -math.inf if p.position_min is None else p.position_min)
        high = per_axis("position_max", math.inf if p.position_max is None else p.position_max)
        _check_ordered(low, high)
        outside = (x0 < low) | (x0 > high)
        if np.any(outside):
            j = int(np.flatnonzero(outside)[0])
            raise GantryParameterError(
                f"initial_positions: axis {j} at {_fmt(x0[j])} is outside "
                f"[{_fmt(low[j])}, {_fmt(high[j])}]"
            )

        coupled = np.ones(num_axes)
        if p.mode_axes is not None:
            out_of_range = [a for a in p.mode_axes if a >= num_axes]
            if out_of_range:
                raise GantryParameterError(
                    f"mode_axes: index {out_of_range[0]} out of range for {num_axes} axes"
                )
            coupled = np.zeros(num_axes)
            coupled[list(p.mode_axes)] = 1.0

        ad, bd, c_out, d_out = self._build_matrices(h, wn, zn, wm, zm, coupled)

        self._parameters = p
        self._num_axes = num_axes
        self._h = h
        self._ad, self._bd, self._c_out, self._d_out = ad, bd, c_out, d_out
        self._masses = masses
        self._low, self._high = low, high

        self._s = np.zeros(4 * num_axes)
        self._s[:num_axes] = x0
        # The delay register: the command that acts over the next interval.
        self._held = x0.copy()
        self._steps = 0
        self._clamp_counts = np.zeros(num_axes, dtype=np.int64)
        self._rejected_counts = np.zeros(num_axes, dtype=np.int64)
        self._no_flags = np.zeros(num_axes, dtype=bool)
        self._no_flags.flags.writeable = False

        self._noise_scale = np.repeat(
            [p.noise_std, p.velocity_noise_std, p.acceleration_noise_std, p.acceleration_noise_std],
            num_axes,
        )
        self._noisy = bool(np.any(self._noise_scale > 0.0))
        self._rng = np.random.default_rng(p.seed)

        self._measure(self._no_flags, self._no_flags)

    @staticmethod
    def _build_matrices(
        h: float,
        wn: NDArray[np.float64],
        zn: NDArray[np.float64],
        wm: NDArray[np.float64],
        zm: NDArray[np.float64],
        coupled: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Discrete (Ad, Bd) and output (C, D) matrices; state stacked as [x, x', q, q'] blocks."""
        j = wn.size
        x, v, q, dq = (slice(k * j, (k + 1) * j) for k in range(4))
        n = 4 * j

        # Axis acceleration as a row operator on (state, input): a = Ca s + Da u.
        ca = np.zeros((j, n))
        ca[:, x] = np.diag(-wn**2)
        ca[:, v] = np.diag(-2.0 * zn * wn)
        da = np.diag(wn**2)

        a = np.zeros((n, n))
        b = np.zeros((n, j))
        a[x, v] = np.eye(j)
        a[v] = ca
        b[v] = da
        a[q, dq] = np.eye(j)
        # Relative-deflection dynamics forced by -a on coupled axes; uncoupled axes get
        # no forcing, so their q stays exactly 0 and the end effector is rigid.
        a[dq] = -coupled[:, None] * ca
        a[dq, q] += np.diag(-wm**2)
        a[dq, dq] += np.diag(-2.0 * zm * wm)
        b[dq] = -coupled[:, None] * da

        augmented = np.zeros((n + j, n + j))
        augmented[:n, :n] = a * h
        augmented[:n, n:] = b * h
        phi = expm(augmented)
        ad = np.ascontiguousarray(phi[:n, :n])
        bd = np.ascontiguousarray(phi[:n, n:])

        # Outputs [x, x', a, a_ee] = C s + D u, u = the command acting after the instant.
        c_out = np.zeros((n, n))
        d_out = np.zeros((n, j))
        c_out[x, x] = np.eye(j)
        c_out[v, v] = np.eye(j)
        c_out[q] = ca
        d_out[q] = da
        # a_ee = a + q'' = (1 - c) a - wm^2 q - 2 zm wm q'  (exact for both cases of c).
        c_out[dq] = (1.0 - coupled)[:, None] * ca
        c_out[dq, q] += np.diag(-wm**2)
        c_out[dq, dq] += np.diag(-2.0 * zm * wm)
        d_out[dq] = (1.0 - coupled)[:, None] * da
        return ad, bd, c_out, d_out

    # -- public API ---------------------------------------------------------------------------

    @property
    def num_axes(self) -> int:
        """Number of axes ``J``."""
        return self._num_axes

    @property
    def step_size(self) -> float:
        """Sample period [s]."""
        return self._h

    @property
    def parameters(self) -> GantryParameters:
        return self._parameters

    @property
    def measured_state(self) -> GantryState:
        """Current measured (noisy, if configured) state, without advancing."""
        return self._state

    @property
    def true_state(self) -> GantryState:
        """Current noise-free state, for scoring a simulation against the truth."""
        return self._make_state(self._y_true, self._flags)

    @property
    def clamp_counts(self) -> NDArray[np.int64]:
        """(J,) number of steps whose command was clamped, per axis (a copy)."""
        return self._clamp_counts.copy()

    @property
    def rejected_counts(self) -> NDArray[np.int64]:
        """(J,) number of steps whose command was non-finite on the axis (a copy)."""
        return self._rejected_counts.copy()

    def step(self, command: ArrayLike | None = None) -> GantryState:
        """Accept ``command`` ((J,) positions [m], or None to hold) and advance one step.

        Returns the measured state at the end of the step (also ``measured_state``). The
        command starts acting one step later (transport delay).
        """
        clamped = rejected = self._no_flags
        accepted = self._held
        if command is not None:
            u = self._as_command(command)
            finite = np.isfinite(u)
            if finite.all():
                accepted = np.minimum(np.maximum(u, self._low), self._high)
                clamped = accepted != u
                self._clamp_counts += clamped
            else:
                rejected = ~finite
                self._rejected_counts += rejected
        # The delayed command drives this interval; the new one waits in the register.
        self._s = self._ad @ self._s + self._bd @ self._held
        self._held = accepted
        self._steps += 1
        self._measure(clamped, rejected)
        return self._state

    # -- internals -----------------------------------------------------------------------------

    def _as_command(self, command: ArrayLike) -> NDArray[np.float64]:
        u = as_float_array(command, "command", GantryCommandError, finite=False)
        if u.shape != (self._num_axes,):
            raise GantryCommandError(
                f"command: expected shape ({self._num_axes},), got {u.shape}"
            )
        return u

    def _measure(self, clamped: NDArray[np.bool_], rejected: NDArray[np.bool_]) -> None:
        y = self._c_out @ self._s + self._d_out @ self._held
        y.flags.writeable = False
        self._y_true = y
        self._flags = (clamped, rejected)
        if self._noisy:
            y = y + self._noise_scale * self._rng.standard_normal(y.size)
            y.flags.writeable = False
        self._state = self._make_state(y, self._flags)

    def _make_state(
        self, y: NDArray[np.float64], flags: tuple[NDArray[np.bool_], NDArray[np.bool_]]
    ) -> GantryState:
        j = self._num_axes
        acceleration = y[2 * j : 3 * j]
        effort = self._masses * acceleration
        effort.flags.writeable = False
        clamped, rejected = flags
        if clamped is not self._no_flags:
            clamped.flags.writeable = False
        if rejected is not self._no_flags:
            rejected.flags.writeable = False
        return GantryState(
            # Multiplying (not summing h) keeps long runs free of accumulated rounding.
            time=self._steps * self._h,
            position=y[:j],
            velocity=y[j : 2 * j],
            acceleration=acceleration,
            end_effector_acceleration=y[3 * j :],
            effort=effort,
            clamped=clamped,
            rejected=rejected,
        )
