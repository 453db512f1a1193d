"""Minimum-jerk joint trajectories, thesis eq. 2.19 (Flash and Hogan 1985, thesis ref. [12]).

Between the pre-grasp and the grasp pose every joint moves as

    theta(t) = theta_i + (theta_f - theta_i) (10 s^3 - 15 s^4 + 6 s^5),   s = t / T,

which starts and ends at rest with zero acceleration (thesis 2.2.2, Fig. 2.22). Its
derivatives, used as feed-forward velocity and acceleration by the joint controllers, are

    theta'(t)  = (theta_f - theta_i) (30 s^2 - 60 s^3 + 30 s^4) / T
    theta''(t) = (theta_f - theta_i) (60 s - 180 s^2 + 120 s^3) / T^2.

Before t = 0 the trajectory holds ``q_start``, after t = T it holds ``q_end`` (zero velocity and
acceleration), so a controller may sample it past its end.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cograsp.errors import ConfigError

__all__ = [
    "MIN_JERK_PEAK_SPEED_FACTOR",
    "MinJerkSample",
    "MinJerkTrajectory",
    "min_jerk",
    "min_jerk_duration",
]

FloatArray = NDArray[np.float64]

MIN_JERK_PEAK_SPEED_FACTOR = 1.875
"""Peak speed of eq. 2.19 over the mean speed: max theta' = 1.875 |theta_f - theta_i| / T,
reached at s = 1/2 (30/16 from the derivative above)."""


class MinJerkSample(NamedTuple):
    """One sample of a minimum-jerk trajectory.

    Shapes are ``broadcast(t.shape + q.shape)``: a scalar ``t`` gives ``(n,)`` arrays for
    ``(n,)`` joints, a ``(m,)`` array of times gives ``(m, n)``.
    """

    q: FloatArray
    """Position [rad] (or the unit of ``q_start``)."""
    qd: FloatArray
    """Velocity [rad/s]."""
    qdd: FloatArray
    """Acceleration [rad/s^2]."""


def min_jerk(q_start: ArrayLike, q_end: ArrayLike, T: float, t: ArrayLike) -> MinJerkSample:
    """Sample the minimum-jerk trajectory of eq. 2.19 from ``q_start`` to ``q_end``.

    Args:
        q_start: (n,) or scalar, start joint positions [rad].
        q_end: (n,) or scalar, end joint positions [rad], same shape as ``q_start``.
        T: duration [s], > 0.
        t: scalar or (m,) times [s] from the start; clamped to [0, T].

    Returns:
        ``MinJerkSample(q, qd, qdd)``, each of shape ``t.shape + q_start.shape``.

    Raises:
        ConfigError: ``T`` is not a positive finite number, or the shapes differ.
    """
    if not (np.isfinite(T) and T > 0.0):
        raise ConfigError(f"min_jerk duration T must be a positive number of seconds, got {T!r}")
    q0 = np.asarray(q_start, dtype=float)
    q1 = np.asarray(q_end, dtype=float)
    if q0.shape != q1.shape:
        raise ConfigError(
            f"min_jerk q_start and q_end must have the same shape, got {q0.shape} and {q1.shape}"
        )
    tt = np.asarray(t, dtype=float)
    s = np.clip(tt / T, 0.0, 1.0)[(...,) + (None,) * q0.ndim]
    delta = q1 - q0
    s2 = s * s
    s3 = s2 * s
    q = q0 + delta * (s3 * (10.0 + s * (-15.0 + 6.0 * s)))
    qd = delta * (s2 * (30.0 + s * (-60.0 + 30.0 * s))) / T
    qdd = delta * (s * (60.0 + s * (-180.0 + 120.0 * s))) / (T * T)
    # Outside [0, T] the polynomial derivatives vanish at the clamped ends already (s = 0 or 1).
    return MinJerkSample(q, qd, qdd)


def min_jerk_duration(q_start: ArrayLike, q_end: ArrayLike, max_speed: float) -> float:
    """Shortest duration [s] for which eq. 2.19 keeps every joint below ``max_speed``.

    Args:
        q_start, q_end: (n,) joint positions [rad].
        max_speed: joint speed limit [rad/s], > 0 (e.g. the 30 deg/s slew rate of Table 3.1).

    Returns:
        ``T = 1.875 max|q_end - q_start| / max_speed`` (0 when the two poses are equal).
    """
    if not (np.isfinite(max_speed) and max_speed > 0.0):
        raise ConfigError(f"max_speed must be a positive number of rad/s, got {max_speed!r}")
    span = float(np.max(np.abs(np.asarray(q_end, float) - np.asarray(q_start, float)), initial=0))
    return MIN_JERK_PEAK_SPEED_FACTOR * span / max_speed


class MinJerkTrajectory:
    """A minimum-jerk move (eq. 2.19) from ``q_start`` to ``q_end`` that starts at ``t0``.

    Args:
        q_start: (n,) start joint positions [rad].
        q_end: (n,) end joint positions [rad].
        duration_s: T [s], > 0.
        t0: start time [s] on the caller's clock.

    ``traj(t)`` (or ``traj.sample(t)``) returns :class:`MinJerkSample` at absolute time ``t``.
    """

    def __init__(
        self, q_start: ArrayLike, q_end: ArrayLike, duration_s: float, t0: float = 0.0
    ) -> None:
        self.q_start: FloatArray = np.array(q_start, dtype=float)
        self.q_end: FloatArray = np.array(q_end, dtype=float)
        if self.q_start.shape != self.q_end.shape:
            raise ConfigError(
                "MinJerkTrajectory q_start and q_end must have the same shape, got "
                f"{self.q_start.shape} and {self.q_end.shape}"
            )
        if not (np.isfinite(duration_s) and duration_s > 0.0):
            raise ConfigError(f"duration_s must be a positive number, got {duration_s!r}")
        self.duration_s = float(duration_s)
        self.t0 = float(t0)

    @classmethod
    def with_speed_limit(
        cls, q_start: ArrayLike, q_end: ArrayLike, max_speed: float, t0: float = 0.0,
        min_duration_s: float = 1e-3,
    ) -> MinJerkTrajectory:
        """The fastest move whose peak joint speed stays below ``max_speed`` [rad/s]."""
        T = max(min_jerk_duration(q_start, q_end, max_speed), min_duration_s)
        return cls(q_start, q_end, T, t0)

    @property
    def t_end(self) -> float:
        """Absolute time [s] at which the move ends."""
        return self.t0 + self.duration_s

    def done(self, t: float) -> bool:
        """True once ``t`` [s] has reached the end of the move."""
        return t >= self.t_end

    def sample(self, t: ArrayLike) -> MinJerkSample:
        """Position, velocity and acceleration at absolute time(s) ``t`` [s]."""
        return min_jerk(self.q_start, self.q_end, self.duration_s, np.asarray(t, float) - self.t0)

    __call__ = sample
