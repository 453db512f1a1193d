"""Joint controllers of the Meka (thesis 3.1, eq. 3.1-3.3).

- Arm and torso: joint-angle control with gravity compensation (eq. 3.2),
  ``tau = K (q_d - q) + D (qd_d - qd) + I int(q_d - q) dt + G``. The thesis writes
  ``K (q - q_d)`` with negative-definite gains; here the gains are positive and the error is
  target minus measured. G is supplied by the caller (the simulation uses MuJoCo's bias forces).
- Hand: preshape by joint-angle control, then torque control of the tendons J1-J4 at 120 mNm
  with the thumb roll J0 held (eq. 3.3, ``tau = tau_d + G``); opening returns to position
  control at 0.

These are pure array computations: the same classes drive the simulation and would drive the
real robot through an adapter.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from cograsp.errors import ConfigError

__all__ = [
    "ARM_GAINS",
    "GRASP_TORQUE",
    "HandController",
    "HandMode",
    "JointPID",
    "PIDGains",
    "TORSO_GAINS",
]

FloatArray = NDArray[np.float64]

GRASP_TORQUE = 0.120
"""Finger closing torque [N m] at the tendon motors J1-J4: thesis 3.1, "a torque=120mNm"."""


@dataclass(frozen=True)
class PIDGains:
    """Diagonal gains of eq. 3.2: K [N m/rad], D [N m s/rad], I [N m/(rad s)]."""

    K: tuple[float, ...]
    D: tuple[float, ...]
    I: tuple[float, ...]
    i_limit: float = 2.0  # N m, anti-windup clamp of each integral term

    def __post_init__(self) -> None:
        n = len(self.K)
        if len(self.D) != n or len(self.I) != n:
            raise ConfigError("PID gains K, D and I need the same length")
        if min(self.K + self.D + self.I) < 0:
            raise ConfigError("PID gains must be non-negative")


# Tuned in simulation for a ~5 Hz closed-loop bandwidth on the arm (the Meka's stiffness 0.75
# of Table 3.1 is a fraction of its maximum, not an SI gain, so it cannot be used directly).
ARM_GAINS = PIDGains(
    K=(200.0, 200.0, 120.0, 120.0, 30.0, 15.0, 15.0),
    D=(16.0, 16.0, 9.0, 9.0, 1.5, 0.6, 0.6),
    I=(40.0, 40.0, 20.0, 20.0, 5.0, 2.0, 2.0),
)
TORSO_GAINS = PIDGains(K=(1500.0, 1500.0), D=(150.0, 150.0), I=(100.0, 100.0), i_limit=10.0)


@dataclass
class JointPID:
    """Joint-angle control with gravity compensation, eq. 3.2, for n joints."""

    gains: PIDGains
    integral: FloatArray = field(init=False)

    def __post_init__(self) -> None:
        self._K = np.array(self.gains.K)
        self._D = np.array(self.gains.D)
        self._I = np.array(self.gains.I)
        self.integral = np.zeros(len(self.gains.K))

    def reset(self) -> None:
        """Clear the integral term."""
        self.integral[:] = 0.0

    def torque(
        self,
        q: FloatArray,
        qd: FloatArray,
        q_des: FloatArray,
        qd_des: FloatArray,
        gravity: FloatArray,
        dt: float,
    ) -> FloatArray:
        """Joint torques [N m], shape (n,): eq. 3.2 with G = ``gravity``."""
        e = q_des - q
        self.integral = np.clip(self.integral + e * dt, -self.gains.i_limit, self.gains.i_limit)
        return self._K * e + self._D * (qd_des - qd) + self._I * self.integral + gravity


class HandMode(Enum):
    """The H2 hand's control modes (thesis 3.1)."""

    POSITION = "position"  # preshape / open: joint-angle control of all five actuators
    TORQUE = "torque"  # grasp: J1-J4 at a set torque, J0 (thumb roll) held


# Tendon-motor position gains (shaft radians): stiff enough to hold a preshape.
HAND_KP = (0.6, 0.15, 0.15, 0.15, 0.15)  # N m / rad: J0 (thumb roll, joint), J1-J4 (tendons)
HAND_KD = (0.02, 0.004, 0.004, 0.004, 0.004)


@dataclass
class HandController:
    """Preshape, close by torque, and open: thesis 3.1's grasping strategy for one hand.

    Actuator order: J0 thumb roll [rad of the roll joint], J1 thumb flexion, J2 index,
    J3 middle, J4 ring [rad of tendon travel].
    """

    grasp_torque: float = GRASP_TORQUE
    mode: HandMode = HandMode.POSITION
    target: FloatArray = field(default_factory=lambda: np.zeros(5))

    def __post_init__(self) -> None:
        if not (0.0 < self.grasp_torque <= 0.5):
            raise ConfigError(f"grasp torque must be in (0, 0.5] N m, got {self.grasp_torque}")
        self._kp = np.array(HAND_KP)
        self._kd = np.array(HAND_KD)

    def preshape(self, target: FloatArray) -> None:
        """Joint-angle control toward ``target`` (5,)."""
        self.mode = HandMode.POSITION
        self.target = np.asarray(target, dtype=float).copy()

    def close(self, held: FloatArray) -> None:
        """Switch J1-J4 to torque control at ``grasp_torque``; hold J0 where it is (held[0])."""
        self.mode = HandMode.TORQUE
        self.target = np.asarray(held, dtype=float).copy()

    def open(self) -> None:
        """Back to position control at 0 (thesis: "set J0-J5 to 0 degrees")."""
        self.mode = HandMode.POSITION
        self.target = np.zeros(5)

    def torque(self, pos: FloatArray, vel: FloatArray, gravity: FloatArray) -> FloatArray:
        """Actuator torques (5,) from actuator positions/velocities and gravity terms."""
        tau = self._kp * (self.target - pos) - self._kd * vel + gravity
        if self.mode is HandMode.TORQUE:
            tau[1:] = self.grasp_torque + gravity[1:]
        return tau
