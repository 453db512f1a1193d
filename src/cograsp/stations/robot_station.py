"""The robot station: turns operator commands into robot commands (thesis Fig. 1.1, 2.1, 2.24).

It knows only a :class:`~cograsp.robot.interface.RobotInterface` and a stream of
:class:`~cograsp.stations.messages.OperatorCommand`; whether the commands come from a simulated
operator, a recording, a live tracker or a network link is not its business.

Modes: ``teleop`` (the arm follows J0..J3 of the operator, the wrist J4..J6 is held: thesis
2.1.3 teleoperates the four shoulder and elbow joints), then, when the operator closes the hand
(debounced), a *close behaviour* takes over: ``close_hand`` (full teleoperation: the robot
closes its hand), and later ``autonomous`` (gesture-activated grasping, thesis 2.2) or
``assist`` (IR assistance, thesis 2.3). Every transition is logged with its time.

Safety: a malformed message is dropped with a logged reason; NaN angles are held by the
robot's limiter; when no valid command arrives for ``command_timeout_s`` the arm holds its
posture (watchdog) until commands return.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from cograsp.errors import ConfigError, InvalidMessage, UnknownName
from cograsp.robot.interface import HandCommand, RobotInterface
from cograsp.robot.kinematics import Side
from cograsp.stations.messages import OperatorCommand

__all__ = ["CLOSE_BEHAVIOURS", "Mode", "RobotStation", "RobotStationConfig", "Transition"]

log = logging.getLogger(__name__)
FloatArray = NDArray[np.float64]

CLOSE_BEHAVIOURS = ("close_hand",)
"""What closing the operator's hand does; later issues add 'autonomous' and 'assist'."""


class Mode(Enum):
    TELEOP = "teleop"
    GRASPING = "grasping"  # the robot hand is closing / closed on the operator's signal
    AUTONOMOUS = "autonomous"
    ASSISTED = "assisted"
    DONE = "done"
    FAILED = "failed"


@dataclass(frozen=True)
class Transition:
    t: float
    source: Mode
    target: Mode
    reason: str


@dataclass(frozen=True)
class RobotStationConfig:
    """side: the teleoperated arm. wrist_deg: J4..J6 held during teleoperation.
    close_frames: consecutive 'closed' frames (30 Hz) that count as closing the hand."""

    side: Side = "right"
    wrist_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    on_close: str = "close_hand"
    command_timeout_s: float = 0.5
    close_frames: int = 3

    def __post_init__(self) -> None:
        if self.on_close not in CLOSE_BEHAVIOURS:
            raise UnknownName("close behaviour", self.on_close, list(CLOSE_BEHAVIOURS))
        if self.close_frames < 1 or self.command_timeout_s <= 0:
            raise ConfigError("close_frames must be >= 1 and command_timeout_s > 0")


@dataclass
class RobotStation:
    robot: RobotInterface
    config: RobotStationConfig = field(default_factory=RobotStationConfig)

    def __post_init__(self) -> None:
        self.mode = Mode.TELEOP
        self.transitions: list[Transition] = []
        self.rejected: list[str] = []
        self.last_command: OperatorCommand | None = None
        self._last_rx_t: float | None = None
        self._closed_count = 0
        self._wrist = np.deg2rad(np.array(self.config.wrist_deg))
        self.watchdog_tripped = False

    # --- input ------------------------------------------------------------------------
    def receive(self, message: OperatorCommand | str | bytes, t: float) -> bool:
        """Take one message at robot time t [s]; False (and a logged reason) if it is invalid."""
        try:
            cmd = message if isinstance(message, OperatorCommand) else OperatorCommand.from_json(message)
        except InvalidMessage as exc:
            self.rejected.append(str(exc))
            log.warning("robot station dropped a message: %s", exc)
            return False
        if self.last_command is not None and cmd.seq <= self.last_command.seq:
            self.rejected.append(f"stale command seq {cmd.seq} <= {self.last_command.seq}")
            return False
        self.last_command = cmd
        self._last_rx_t = t
        return True

    def _set_mode(self, t: float, mode: Mode, reason: str) -> None:
        if mode is not self.mode:
            self.transitions.append(Transition(t, self.mode, mode, reason))
            log.info("%.3f s: %s -> %s (%s)", t, self.mode.value, mode.value, reason)
            self.mode = mode

    # --- the 30 Hz loop ------------------------------------------------------------------
    def tick(self, t: float) -> None:
        """One control cycle at robot time t [s]."""
        side = self.config.side
        cmd = self.last_command
        stale = self._last_rx_t is None or t - self._last_rx_t > self.config.command_timeout_s
        if self.mode is Mode.TELEOP:
            if stale:
                if not self.watchdog_tripped and self._last_rx_t is not None:
                    log.warning("%.3f s: no operator command for %.2f s, holding", t, t - self._last_rx_t)
                self.watchdog_tripped = self._last_rx_t is not None
                return  # the robot keeps its last goal: hold
            self.watchdog_tripped = False
            assert cmd is not None
            q4 = cmd.q_arm.get(side)
            if q4 is not None:
                self.robot.set_arm_target(side, np.concatenate([np.asarray(q4), self._wrist]))
            closed = cmd.hand_closed.get(side)
            self._closed_count = self._closed_count + 1 if closed else 0
            if self._closed_count >= self.config.close_frames:
                self._on_close(t)

    def _on_close(self, t: float) -> None:
        if self.config.on_close == "close_hand":
            self.robot.command_hand(self.config.side, HandCommand.CLOSE)
            self._set_mode(t, Mode.GRASPING, "operator closed the hand")

    def finish(self, t: float, success: bool, reason: str) -> None:
        """Record the end of the trial (called by the scenario after the grasp check)."""
        self._set_mode(t, Mode.DONE if success else Mode.FAILED, reason)
