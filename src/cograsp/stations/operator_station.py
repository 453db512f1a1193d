"""The operator station: skeleton -> filter -> retarget, hand state -> OperatorCommand (30 Hz).

Thesis Fig. 2.1: the Kinect's skeleton (any :class:`~cograsp.operator.sources.SkeletonSource`
frame) is retargeted to J0..J3 (eq. 2.2-2.11) and filtered (mean-5 of eq. 2.12-2.13 or One
Euro); the hand state comes from the operator's hand cloud (eq. 2.1, debounced) or the glove.
The station never talks to the robot directly: it emits commands for a link.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cograsp.operator.filters import make_filter
from cograsp.operator.hand_state import HandState, HandStateDebouncer
from cograsp.operator.retarget import N_ARM_ANGLES, TeleopFilter
from cograsp.operator.skeleton import Joint, SkeletonFrame
from cograsp.stations.messages import OperatorCommand

__all__ = ["LEFT_HAND_RAISED_M", "OperatorStation"]

FloatArray = NDArray[np.float64]

LEFT_HAND_RAISED_M = 0.15
"""The left hand counts as raised when it is this far above the left shoulder [m] (thesis
3.4.2: "raising the left hand" closes the robot hand manually; the threshold is a design
choice, a hand clearly lifted above shoulder height)."""


@dataclass
class OperatorStation:
    """filter_name: 'one_euro' (default) or 'mean5' (the thesis' filter)."""

    filter_name: str = "one_euro"
    debounce_frames: int = 3

    def __post_init__(self) -> None:
        self.pipeline = TeleopFilter(joint_filter=make_filter(self.filter_name, 2 * N_ARM_ANGLES))
        self.debouncer = {s: HandStateDebouncer(self.debounce_frames) for s in ("right", "left")}
        self.seq = 0

    def reset_arm(self, q_right: FloatArray, q_left: FloatArray | None = None) -> None:
        """Start the retargeting's held values at known postures J0..J3 [rad]."""
        self.pipeline.retargeter.arms[0].reset(list(np.asarray(q_right, dtype=float)))
        if q_left is not None:
            self.pipeline.retargeter.arms[1].reset(list(np.asarray(q_left, dtype=float)))

    def step(
        self,
        frame: SkeletonFrame,
        hand_right: HandState | None = None,
        gesture: str | None = None,
    ) -> OperatorCommand:
        """One tracker frame (and the raw hand state of the right hand) -> one command."""
        q = self.pipeline.step(frame.p_tracker_joints, frame.confidence, frame.timestamp_s)
        hand_closed: dict[str, bool | None] = {}
        if hand_right is not None:
            state = self.debouncer["right"].update(hand_right)
            hand_closed["right"] = None if state is HandState.UNKNOWN else state is HandState.CLOSED
        raised = False
        if frame.tracked(Joint.LEFT_HAND) and frame.tracked(Joint.LEFT_SHOULDER):
            up = frame.position(Joint.LEFT_HAND)[1] - frame.position(Joint.LEFT_SHOULDER)[1]
            raised = bool(up > LEFT_HAND_RAISED_M)  # tracker y is up
        self.seq += 1
        q_arm: dict[str, tuple[float, float, float, float] | None] = {}
        for i, side in enumerate(("right", "left")):
            if frame.arm_tracked(side):
                qs = q[i]
                q_arm[side] = (float(qs[0]), float(qs[1]), float(qs[2]), float(qs[3]))
            else:
                q_arm[side] = None
        return OperatorCommand(frame.timestamp_s, self.seq, q_arm, hand_closed, raised, gesture)
