"""The objects-unseen start of the side approach over a table (issue 19): clear of it.

The side approach (cograsp.scenarios.ir) puts the palm vertical with x_tool down; its centred
start (sensor 2 at half the object's height) put the palm's lower edge into the table for
objects under ~8 cm. :func:`cograsp.scenarios.ir.ir_start_pose` with ``table_clearance``
raises that start so the hand's lowest point stays :data:`TABLE_CLEARANCE_M` above the table,
and for an object standing on the table uses :func:`tilted_start_pose` (round 6; before, only
for one too short to be seen from the raised start). The thesis'
own experiments keep their start (``table_clearance`` is off by default).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from cograsp.robot.hand import (
    FINGER_BASE_Z,
    FINGER_RADIUS,
    FINGER_SPREAD,
    PALM_CENTER_Z,
    PALM_HALF,
    PHALANX_LENGTH,
    THUMB_BASE,
)
from cograsp.sim.proximity import sensor_origins_tool

START_DEPTH_M = 0.075
"""Autonomous start: sensor 2's optical origin this far [m] from the face it looks at
(inside [l1, l2] = [4, 12] cm, thesis 2.3.1). Here, below the start poses of
:mod:`cograsp.scenarios.ir` and :mod:`cograsp.scenarios.ir_settle`, which both use it."""

__all__ = [
    "HAND_BELOW_TOOL_M",
    "SHORT_LIFT_M",
    "SHORT_TILT_RAD",
    "PLACE_CLEARANCE_M",
    "SIDE_ROTATION",
    "TABLE_CLEARANCE_M",
    "hand_drop_below_tool",
    "tilted_start_pose",
]

FloatArray = NDArray[np.float64]

SIDE_ROTATION = np.column_stack([(0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)])
"""R_world_tool of the level side approach (cograsp.scenarios.ir.approach_rotation("side"); a
test checks they agree)."""


def _hand_outline_tool() -> FloatArray:
    """(n, 3) [m, tool frame] points bounding the open hand: the palm box's corners, the
    straight fingers' tips and bases widened by their radius, the thumb base widened by it
    (robot/hand.py's geometry)."""
    pts = [(sx * PALM_HALF[0], sy * PALM_HALF[1], PALM_CENTER_Z + sz * PALM_HALF[2])
           for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    tip_z = FINGER_BASE_Z + sum(PHALANX_LENGTH)
    for x in FINGER_SPREAD:
        for z in (FINGER_BASE_Z, tip_z):
            pts += [(x + dx, dy, z) for dx in (-FINGER_RADIUS, FINGER_RADIUS)
                    for dy in (-FINGER_RADIUS, FINGER_RADIUS)]
    tx, ty, tz = THUMB_BASE
    pts += [(tx + dx, ty + dy, tz) for dx in (-FINGER_RADIUS, FINGER_RADIUS)
            for dy in (-FINGER_RADIUS, FINGER_RADIUS)]
    return np.array(pts)


_HAND_OUTLINE = _hand_outline_tool()


def hand_drop_below_tool(R_world_tool: FloatArray) -> float:
    """How far [m] the open hand's lowest point lies below the tool origin with the hand at
    orientation R_world_tool (3, 3): HAND_BELOW_TOOL_M in the level side approach, more when
    the hand is tilted (the tilted start's fingers and palm corner)."""
    return float(-(_HAND_OUTLINE @ np.asarray(R_world_tool)[2]).min())


HAND_BELOW_TOOL_M = hand_drop_below_tool(SIDE_ROTATION)
"""How far [m] the hand reaches along +x_tool (down, in the level side approach) from the tool
frame's origin: the palm's edge (PALM_HALF, 4.2 cm; the ring finger reaches 3.7 cm, the thumb
sits at -x), robot/hand.py's geometry; tests/test_hold_start.py checks it on the MuJoCo model."""


TABLE_CLEARANCE_M = 0.01
"""With ``table_clearance`` the side approach's start keeps the hand's lowest point (the palm
edge) this far [m] above the table (objects-unseen; design choice, not tuned: 1 cm leaves
room for the assistance's few-mm vertical corrections)."""

PLACE_CLEARANCE_M = 0.005
"""The holding assistance's placing moves (the shift before the close) never take the hand's
lowest point (:func:`hand_drop_below_tool`, any orientation) nearer the table than this [m].
Round 6, on the 52 objects of the four splits seen by then, 3 repeats, 312 trials: 1 cm held
236 (the shift on the tilted start cut short: more slips and knock-overs), **0.5 cm 245**
(table collisions 2 of 156), 0 cm 245 (8 collisions), -0.5 cm 238 (23); rounds 4-5 took the
drop as HAND_BELOW_TOOL_M |x_tool . z|, 1 cm too little on the tilted start (242, 16)."""

SHORT_TILT_RAD = math.radians(45.0)
"""With ``table_clearance``, an object standing on the table (round 6; rounds 2-5: one too
short for the level side approach, whose raised sensor 2 would look over its top) is
approached with the palm tilted down by this angle about the approach direction, the sensors
looking down at its near face (chosen on the dev split's 5 short objects on the table,
holding assistance: 1 trial each, lift 0: 30 deg held 0/5, 45 deg 2/5, 60 deg 1/5; 3 trials
each, lift 3 cm: 40 deg 3/15, 45 deg 7/15, 50 deg 4/15)."""
SHORT_LIFT_M = 0.03
"""... and the tilted start raised by this much [m] above sensor 2 looking at the face's middle
from START_DEPTH_M (chosen on the dev split as above, 45 deg, 3 trials of each of the 5
objects: 1 cm held 5/15, 2 cm 4/15, 3 cm 7/15, 4 cm 3/15, 5 cm 1/15)."""

_TOOL_S2 = sensor_origins_tool()[1]


def tilted_start_pose(p: FloatArray, face_y: float, height: float,
                      depth_m: float) -> FloatArray:
    """T_world_tool (4, 4) of the side start tilted by SHORT_TILT_RAD (palm normal down toward
    the object) for an object standing at p (3,) [m] with its near face at y = face_y
    [m]: sensor 2 ``depth_m`` back along its ray from the middle of the face (as
    ``centred``), raised by SHORT_LIFT_M."""
    c, s = math.cos(SHORT_TILT_RAD), math.sin(SHORT_TILT_RAD)
    R = np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]]) @ SIDE_ROTATION
    s2 = np.array([p[0], face_y, p[2] + height / 2]) - R[:, 1] * depth_m
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = s2 - R @ _TOOL_S2 + np.array([0.0, 0.0, SHORT_LIFT_M])
    return T
