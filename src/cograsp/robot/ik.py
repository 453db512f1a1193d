"""Analytic inverse kinematics of the 7-DOF Meka A2 arm, J2 free, with a torso fallback.

Thesis section 2.2.2 ("Deciding How to Grasp"): the thesis generated an OpenRAVE ikfast solver
with J2 (humeral rotation) as the free angle, iterated the free angle, checked the joint
limits, chose the solution closest to the current joints, and bent and rotated the torso when
the arm alone could not reach. This module does the same in closed form.

Geometry (modified DH, :mod:`cograsp.robot.kinematics`, theta_i = offset_i + q_i): J0 and J1
axes meet at the shoulder point S; J2 is offset from S by a2 (0.03175 m) and the elbow by a3
(-0.00502 m); J4, J5, J6 meet at the wrist centre W (a spherical wrist), d_tool = 0.04414 m
behind the tool origin along tool z. For a fixed J2 the position of W gives, exactly:

1. |W - S|^2, which depends on J2 and J3 only and is *linear* in (sin th3, cos th3) with the
   offsets included::

       -2 d4 (a3 + a2 cos th2) sin th3 + 2 d2 d4 cos th3
           = |W - S|^2 - a2^2 - a3^2 - d2^2 - d4^2 - 2 a2 a3 cos th2

   so th3 has two closed-form solutions (no law-of-cosines approximation of the offsets);
2. th1 from one component of the rotated target (sin th1 p_x + cos th1 p_y = t_z), two
   solutions; th0 from the other two components by atan2;
3. th4, th5, th6 from the wrist rotation R_03^T R_target (two branches, th5 and -th5); the
   wrist singularity (th5 = 0 or 180 deg, i.e. J5 = -+90 deg) lies outside every limit profile.

So each J2 gives up to 8 solutions. Iterating the free angle J2 (the thesis' ikfast-like
step) happens in two ways in :func:`solve_arm`, both keeping the solutions inside the
joint-limit profile, picking the one closest to the current joints in a weighted joint
distance and verifying it by forward kinematics:

- the fast path (:func:`_solve_fast`, plain float math): J2 starts at the current joints' J2
  (or, when nothing there is within the limits, at the nearest coarse-grid J2 that has a
  within-limit solution), the closest branch there is followed to its closest solution by a
  1-D search in J2 (Newton steps on the joint paths, whose slopes along the branch, the
  arm's self-motion, come in closed form by implicit differentiation; joint-limit crossings
  located exactly), and a branch-and-bound check of the other branches at every sample of
  the sweep's coarse J2 grid that could hold a closer candidate (after an interval bound over
  the whole J2 range has dropped an elbow solution that cannot be within the limits) proves
  that none does. A target near the current posture usually takes this path;
- the sweep, when the fast path declines (nothing within the limits near the current J2, a
  fold, a closer candidate elsewhere, ...): one vectorised closed-form evaluation of a coarse
  grid over the J2 range (which includes the current J2), then a plain-float 1-D search
  along the best branch (parabolic steps; where the branch ends at a fold, where two J1 or
  two J3 solutions meet and the joints move like the square root of the distance to it, the
  fold is located exactly and the partner branch searched as well).

Either way the answer is no farther from the current joints than any within-limit candidate
of the coarse grid, except that the fast path trusts the branch it followed to have no second
minimum near the current J2 beyond what its search saw (FAST_TRUST); the tests compare both
paths. :func:`solve_with_torso` searches torso yaw and pitch (the T2 torso,
:func:`cograsp.robot.kinematics.fk_chest`), smallest torso motion first, when the arm alone
cannot reach.

The left arm mirrors the right: its DH table flips d0 and a2 and its DH angles are
offset + ARM_JOINT_SIGN * q (:func:`cograsp.robot.kinematics.arm_frames`); the solver works in
DH angles and maps limits, current joints and answers through the signs.

Cost: numpy's per-call overhead, not arithmetic, dominates at these sizes: the sweep (one
pass of flat same-shape arrays, joint-major) takes 0.3-0.5 ms per solve on a shared 2-core
machine, the fast path, which calls no numpy at all, a quarter to a third of that
(``cograsp.robot.ik_mink.compare_on_random_targets``; ``cograsp bench --only ik_solve_us``).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cograsp.errors import ConfigError, IKInfeasible
from cograsp.robot import kinematics
from cograsp.robot.kinematics import Side
from cograsp.robot.limits import JointLimits, arm_limits, torso_limits

__all__ = [
    "DEFAULT_FREE_SAMPLES",
    "IKSolution",
    "ORIENTATION_TOLERANCE",
    "POSITION_TOLERANCE",
    "WholeBodyIKSolution",
    "arm_candidates",
    "fk_arm_batch",
    "fk_chest_batch",
    "pose_error",
    "solve_arm",
    "solve_with_torso",
]

FloatArray = NDArray[np.float64]

DEFAULT_FREE_SAMPLES = 48
"""Coarse J2 grid size: 48 samples over the calibrated 170.4 deg range, a 3.6 deg step."""
FALLBACK_FACTOR = 8
"""When the coarse grid finds nothing, sweep once more with this many times the samples: a
narrow feasible J2 window can fall between coarse samples."""

POSITION_TOLERANCE = 1e-6
"""FK check of a returned solution: position error [m] above this rejects it."""
ORIENTATION_TOLERANCE = 1e-6
"""FK check of a returned solution: orientation error [rad] above this rejects it."""
_LIMIT_TOL = 1e-9
"""Joint-limit tolerance [rad] (as JointLimits.contains)."""

_TWO_PI = 2.0 * math.pi
_Branch = tuple[float, float, bool]
"""A branch of the closed form: (J3 arccos sign, J1 arccos sign, flipped wrist)."""
_BOTH_ELBOWS = (1.0, -1.0)
"""Both J3 arccos signs (:func:`_elbow_signs` may drop one)."""
_Solution = tuple[float, list[float]]
"""(weighted squared distance to the current joints [rad^2], q (7,) [rad])."""
_ONES7 = np.ones(7)
_ONES7.setflags(write=False)
_ONES7_LIST = [1.0] * 7
_record = tuple.__new__
"""_record(Cls, (v0, v1, ...)) builds the NamedTuple Cls(v0, v1, ...) without its generated
Python __new__ (half the cost; for the records every fast-path solve builds). Nothing checks
the field count: a caller passes every field, in order (a field added to _Target, _Sample,
_Search, _BranchMinimum or _FastSolution must be added at its _record call too)."""


# --------------------------------------------------------------------------------------------
# results


@dataclass(frozen=True)
class IKSolution:
    """An arm IK solution.

    q: (7,) joint angles J0..J6 [rad], within the limit profile.
    position_error: |p_fk - p_target| [m]; orientation_error: rotation angle between
    R_fk and R_target [rad] (both from an FK check of q).
    distance: weighted joint distance sqrt(sum w_i (q_i - q_current_i)^2) [rad].
    free_angle: the J2 value [rad] the solution was found at (= q[2]).
    n_candidates: number of within-limit solutions the sweep found (all J2 samples, branches),
    or, when the fast path answered, that its 1-D search evaluated.
    """

    q: FloatArray
    position_error: float
    orientation_error: float
    distance: float
    free_angle: float
    n_candidates: int


@dataclass(frozen=True)
class WholeBodyIKSolution:
    """A torso-plus-arm IK solution.

    q_torso: (2,) torso yaw and pitch [rad] (the slave pitch follows the pitch 1:1).
    q_arm: (7,) arm joints [rad]. arm: the arm solution in the arm base frame at q_torso.
    torso_motion: weighted distance of q_torso from the current torso angles [rad].
    """

    q_torso: FloatArray
    q_arm: FloatArray
    arm: IKSolution
    torso_motion: float


# --------------------------------------------------------------------------------------------
# geometry


class _ArmGeometry(NamedTuple):
    """The DH constants the closed form needs, for one side."""

    rows: tuple[kinematics.DHRow, ...]
    d0: float  # shoulder offset along the base y axis (sign gives the side) [m]
    a2: float  # humeral offset [m]
    d2: float  # upper-arm length [m]
    a3: float  # elbow offset [m]
    d4: float  # forearm length [m]
    d_tool: float  # wrist centre -> tool origin along tool z [m]
    offsets: tuple[float, ...]  # theta offsets of J0..J6 [rad]
    r_min: float  # smallest |W - S| over all J2, J3 [m]
    r_max: float  # largest |W - S| [m]
    dh_ca: FloatArray  # (8,) cos alpha of the rows
    dh_sa: FloatArray  # (8,) sin alpha
    dh_a: FloatArray  # (8,) a [m]
    dh_d: FloatArray  # (8,) d [m]
    offsets_col: FloatArray  # (7, 1, 1) theta offsets, shaped for _candidates
    signs: FloatArray  # (7,) kinematics.ARM_JOINT_SIGN: DH angle = offset + sign * q
    signs_list: tuple[float, ...]  # the same, as floats
    mirrored: bool  # any sign is -1 (the left arm)
    # Coefficients of the elbow equation (module docstring, step 1), hoisted for the scalar
    # paths: alpha = e3_alpha cos th2 - e3_alpha0, beta = e3_beta, and its right-hand side
    # k3 - e3_gamma cos th2 (k3 per target, _Target).
    e3_alpha: float  # -2 d4 a2 [m^2]
    e3_alpha0: float  # 2 d4 a3 [m^2]
    e3_beta: float  # 2 d2 d4 [m^2]
    e3_gamma: float  # 2 a2 a3 [m^2]
    # The scalar paths' constants in one flat tuple, unpacked by one statement per call
    # (cheaper than the attribute look-ups): a2, d2, a3, d4, the 7 theta offsets, e3_alpha,
    # e3_alpha0, e3_beta, e3_gamma.
    chain: tuple[float, ...]


_EXPECTED_ALPHA_DEG = (90.0, 90.0, 90.0, 90.0, -90.0, 90.0, 90.0, 90.0)


@lru_cache(maxsize=4)
def _geometry(side: Side) -> _ArmGeometry:
    """Constants of the closed form; checks that the DH table has the structure it assumes."""
    rows = kinematics.arm_dh(side)
    alphas = tuple(round(math.degrees(r.alpha), 9) for r in rows)
    zero = (rows[0].a, rows[1].a, rows[1].d, rows[3].d, rows[4].a, rows[5].a, rows[5].d,
            rows[6].a, rows[6].d, rows[7].a, rows[7].theta_offset)
    if len(rows) != 8 or alphas != _EXPECTED_ALPHA_DEG or any(abs(v) > 1e-12 for v in zero):
        raise ConfigError(
            "the analytic IK assumes the A2 arm's DH structure (spherical wrist, alphas "
            f"{_EXPECTED_ALPHA_DEG}); kinematics.arm_dh({side!r}) does not have it"
        )
    a2, d2, a3, d4 = rows[2].a, rows[2].d, rows[3].a, rows[4].d
    # Reach of the wrist centre from the shoulder over every J2, J3 (limits aside): a bound
    # for any profile.
    th2 = np.linspace(-math.pi, math.pi, 361)[:, None]
    th3 = np.linspace(-math.pi, math.pi, 361)[None, :]
    big_a = a3 - d4 * np.sin(th3)
    r2 = a2**2 + 2 * a2 * np.cos(th2) * big_a + big_a**2 + (d2 + d4 * np.cos(th3)) ** 2
    return _ArmGeometry(
        rows=rows,
        d0=rows[0].d,
        a2=a2,
        d2=d2,
        a3=a3,
        d4=d4,
        d_tool=rows[7].d,
        # plain floats (the DH table holds numpy scalars, several times slower in scalar math)
        offsets=tuple(float(r.theta_offset) for r in rows[:7]),
        r_min=float(np.sqrt(r2.min())),
        r_max=float(np.sqrt(r2.max())),
        dh_ca=np.cos([r.alpha for r in rows]),
        dh_sa=np.sin([r.alpha for r in rows]),
        dh_a=np.array([r.a for r in rows]),
        dh_d=np.array([r.d for r in rows]),
        offsets_col=np.array([r.theta_offset for r in rows[:7]]).reshape(7, 1, 1),
        signs=np.asarray(kinematics.ARM_JOINT_SIGN[side], dtype=float).copy(),
        signs_list=tuple(np.asarray(kinematics.ARM_JOINT_SIGN[side], dtype=float).tolist()),
        mirrored=bool(np.any(np.asarray(kinematics.ARM_JOINT_SIGN[side]) < 0)),
        # the same products, in the same order, as the numpy sweep's (_candidates)
        e3_alpha=-2.0 * d4 * a2,
        e3_alpha0=2.0 * d4 * a3,
        e3_beta=2.0 * d2 * d4,
        e3_gamma=2.0 * a2 * a3,
        chain=(
            float(a2), float(d2), float(a3), float(d4),
            *(float(r.theta_offset) for r in rows[:7]),
            -2.0 * d4 * a2, 2.0 * d4 * a3, 2.0 * d2 * d4, 2.0 * a2 * a3,
        ),
    )


def _check_side(side: str) -> Side:
    if side not in ("right", "left"):
        raise ConfigError(f"side must be 'right' or 'left', got {side!r}")
    return side  # type: ignore[return-value]


# --------------------------------------------------------------------------------------------
# batched forward kinematics (verification, targets, torso search)


def _dh_batch(row: kinematics.DHRow, q: FloatArray) -> FloatArray:
    """Transforms (K, 4, 4) of one modified-DH row at angles q: (K,) [rad]."""
    ca, sa = math.cos(row.alpha), math.sin(row.alpha)
    th = q + row.theta_offset
    ct, st = np.cos(th), np.sin(th)
    T = np.zeros(q.shape + (4, 4))
    T[..., 0, 0] = ct
    T[..., 0, 1] = -st
    T[..., 0, 3] = row.a
    T[..., 1, 0] = st * ca
    T[..., 1, 1] = ct * ca
    T[..., 1, 2] = -sa
    T[..., 1, 3] = -sa * row.d
    T[..., 2, 0] = st * sa
    T[..., 2, 1] = ct * sa
    T[..., 2, 2] = ca
    T[..., 2, 3] = ca * row.d
    T[..., 3, 3] = 1.0
    return T


def fk_arm_batch(q_arm: ArrayLike, side: Side = "right") -> FloatArray:
    """T_armbase_tool for many joint vectors: q_arm (K, 7) [rad] -> (K, 4, 4).

    Same chain as :func:`cograsp.robot.kinematics.fk_arm` (joint signs included), vectorised
    over K.
    """
    q = np.atleast_2d(np.asarray(q_arm, dtype=float))
    if q.shape[-1] != 7:
        raise ConfigError(f"q_arm must have shape (K, 7), got {q.shape}")
    side = _check_side(side)
    rows = kinematics.arm_dh(side)
    q = q * kinematics.ARM_JOINT_SIGN[side]  # DH angle = offset + sign * q
    T = _dh_batch(rows[0], q[:, 0])
    for i in range(1, 7):
        T = T @ _dh_batch(rows[i], q[:, i])
    return T @ kinematics.dh_transform(rows[7], 0.0)


def fk_chest_batch(q_torso: ArrayLike) -> FloatArray:
    """T_world_armbase for many torso configurations: q_torso (K, 2) [rad] -> (K, 4, 4).

    Same chain as :func:`cograsp.robot.kinematics.fk_chest` (slave pitch = pitch).
    """
    q = np.atleast_2d(np.asarray(q_torso, dtype=float))
    rows = kinematics.TORSO_DH
    T = _dh_batch(rows[0], q[:, 0]) @ _dh_batch(rows[1], q[:, 1]) @ _dh_batch(rows[2], q[:, 1])
    T = T @ kinematics.dh_transform(rows[3], 0.0) @ kinematics.T_chest_armbase
    T[:, 2, 3] += kinematics.BASE_HEIGHT
    return T


def pose_error(T_a: FloatArray, T_b: FloatArray) -> tuple[float, float]:
    """Position error [m] and rotation angle [rad] between two (4, 4) poses.

    The angle is 2 asin(|R_a - R_b|_F / sqrt(8)), exact and well conditioned for small angles
    (acos of the trace loses half the digits there).
    """
    d = (T_a[:3, 3] - T_b[:3, 3]).tolist()
    e = T_a[:3, :3] - T_b[:3, :3]
    s = math.sqrt(float(np.vdot(e, e)) / 8.0)
    return math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 2.0 * math.asin(min(1.0, s))


# --------------------------------------------------------------------------------------------
# the closed form


class _Target(NamedTuple):
    """Per-target quantities of the closed form."""

    t_sq: float  # |W - S|^2 [m^2]
    tx: float  # W - S in the frame Rx(-90 deg) of the base: (x, z, -y) [m]
    ty: float
    tz: float
    r_col0: tuple[float, float, float]  # columns of the target rotation R
    r1: tuple[float, float, float]
    r_col2: tuple[float, float, float]
    k3: float  # t_sq - a2^2 - a3^2 - d2^2 - d4^2: the J2-free part of the elbow equation [m^2]
    phi: float  # atan2(ty, tx) [rad]: the J0 equation's phase


def _target(T: FloatArray, geo: _ArmGeometry) -> _Target:
    return _target_rows(T.tolist(), geo)


def _target_rows(rows: list[list[float]], geo: _ArmGeometry) -> _Target:
    """_Target of the pose given as T.tolist() (4 rows of 4 floats)."""
    (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz) = rows[:3]
    d_tool = geo.d_tool
    # Wrist centre W = p - d_tool z; shoulder S = Rx(90 deg) (0, 0, d0) = (0, -d0, 0).
    dx, dy, dz = px - d_tool * r02, py - d_tool * r12 + geo.d0, pz - d_tool * r22
    t_sq = dx * dx + dy * dy + dz * dz
    a2, d2, a3, d4 = geo.a2, geo.d2, geo.a3, geo.d4
    return _record(_Target, (
        t_sq, dx, dz, -dy, (r00, r10, r20), (r01, r11, r21), (r02, r12, r22),
        t_sq - a2 * a2 - a3 * a3 - d2 * d2 - d4 * d4, math.atan2(dz, dx),
    ))


@lru_cache(maxsize=32)
def _branch_signs(n: int) -> tuple[FloatArray, FloatArray]:
    """Sign of the J3 and of the J1 arccos branch for the 4 n flat shoulder-elbow samples."""
    s3 = np.tile(np.array([1.0, 1.0, -1.0, -1.0]), n)
    s1 = np.tile(np.array([1.0, -1.0, 1.0, -1.0]), n)
    s3.setflags(write=False)
    s1.setflags(write=False)
    return s3, s1


def _candidates(
    tgt: _Target, geo: _ArmGeometry, q2: FloatArray, flip: bool = True
) -> FloatArray:
    """All closed-form solutions for the J2 values q2: (N,) -> (7, B, 4 N) [rad].

    Axis 1: wrist branch (B = 2, or B = 1 without the flipped wrist, see _needs_flip);
    axis 2: sample n * 4 + 2 * (J3 branch) + (J1 branch). Entries are
    NaN where a branch has no solution (arccos of a value beyond +-1). Angles are raw (not
    wrapped into the limits).

    The numpy call overhead, not the arithmetic, sets the cost here, so every quantity lives in
    a flat array of the full size 4 N (same-shape operations are 2-3x cheaper than
    broadcasting ones) and the expressions are multiplied out by hand.
    """
    a2, d2, a3, d4 = geo.a2, geo.d2, geo.a3, geo.d4
    off = geo.offsets
    n4 = 4 * q2.shape[0]
    sign3, sign1 = _branch_signs(q2.shape[0])
    q2f = np.repeat(q2, 4)
    with np.errstate(invalid="ignore", divide="ignore"):
        th2 = q2f + off[2]
        c2, s2 = np.cos(th2), np.sin(th2)

        # 1. Elbow: alpha sin th3 + beta cos th3 = gamma (exact, offsets included).
        alpha = (-2.0 * d4 * a2) * c2 - 2.0 * d4 * a3
        beta = 2.0 * d2 * d4
        gamma = (tgt.t_sq - a2 * a2 - a3 * a3 - d2 * d2 - d4 * d4) - (2.0 * a2 * a3) * c2
        th3 = np.arctan2(alpha, beta) + sign3 * np.arccos(gamma / np.hypot(alpha, beta))
        s3, c3 = np.sin(th3), np.cos(th3)
        big_a = a3 - d4 * s3
        # W - S in the frame after row 1 before the J0, J1 rotations: (px, py, pz).
        px = a2 + c2 * big_a
        py = -d2 - d4 * c3
        pz = s2 * big_a

        # 2. Shoulder: sin th1 px + cos th1 py = t_z, then th0 from the other two components.
        th1 = np.arctan2(px, py) + sign1 * np.arccos(tgt.tz / np.hypot(px, py))
        c1, s1 = np.cos(th1), np.sin(th1)
        th0 = math.atan2(tgt.ty, tgt.tx) - np.arctan2(-pz, c1 * px - s1 * py)
        c0, s0 = np.cos(th0), np.sin(th0)

        # 3. Wrist. M = Rz(th4) Rx90 Rz(th5) Rx90 Rz(th6) = Rx90 W Rx(-90), W = R_03^T R, so
        # cos th5 = -W11, th4 = atan2(-W21, W01), th6 = atan2(W12, W10). Only the vectors
        # u = R_03^T r_1 (column 1 of W) and v = R^T (R_03 e_1) (row 1 of W) are needed, with
        # R_03 = H(th0, th1) H(th2, th3), H(a, b) = Rx90 Rz(a) Rx90 Rz(b)
        #      = [[ca cb, -ca sb, sa], [-sb, -cb, 0], [sa cb, -sa sb, -ca]].
        r0, r1, r2 = tgt.r1
        h = c0 * r0 + s0 * r2  # y = H(th0, th1)^T r_1
        y0 = c1 * h - s1 * r1
        y1 = -(s1 * h + c1 * r1)
        y2 = s0 * r0 - c0 * r2
        z = c2 * y0 + s2 * y2  # u = H(th2, th3)^T y
        u0 = c3 * z - s3 * y1
        u1 = s3 * z + c3 * y1  # = -W11
        u2 = s2 * y0 - c2 * y2
        e0 = -c2 * s3  # e = H(th2, th3) e_1 = (e0, -c3, e2); m = H(th0, th1) e = R_03 e_1
        e2 = -s2 * s3
        f = c1 * e0 + s1 * c3
        m1 = c1 * c3 - s1 * e0
        m0 = c0 * f + s0 * e2
        m2 = s0 * f - c0 * e2
        ra, rb = tgt.r_col0, tgt.r_col2
        v0 = ra[0] * m0 + ra[1] * m1 + ra[2] * m2
        v2 = rb[0] * m0 + rb[1] * m1 + rb[2] * m2
        th5 = np.arccos(u1)  # in [0, pi]: the sin th5 >= 0 wrist branch
        th4 = np.arctan2(-u2, u0)
        th6 = np.arctan2(v2, v0)

    q = np.empty((7, 2 if flip else 1, n4))
    q[0] = th0
    q[1] = th1
    q[2] = th2
    q[3] = th3
    q[4, 0] = th4
    q[5, 0] = th5
    q[6, 0] = th6
    if flip:
        q[4, 1] = th4 + math.pi
        q[5, 1] = -th5
        q[6, 1] = th6 + math.pi
    q -= geo.offsets_col
    return q


def _needs_flip(limits: JointLimits) -> bool:
    """Whether the flipped-wrist branch (th5 < 0) can lie within the limits.

    The unflipped branch gives J5 = th5 - 90 deg in [-90, 90] deg, the flipped one
    J5 = -th5 - 90 deg, i.e. [90, 270] deg after wrapping: only a J5 range reaching +-90 deg
    can hold it. Both arm profiles stop J5 at +-58.8 deg, so the sweep skips that half.
    """
    return not (limits.lower[5] > -0.5 * math.pi and limits.upper[5] < 0.5 * math.pi)


class _Bounds(NamedTuple):
    """Per-solve constants of the sweep, shaped (7, 1) for the joint-major candidate arrays."""

    lo: FloatArray  # lower limits - tolerance
    inv_lo: FloatArray  # lo / (2 pi)
    hi: FloatArray  # upper limits + tolerance
    qc: FloatArray  # current joints
    w: FloatArray  # (7,) distance weights
    flip: bool  # whether the flipped wrist can be within the limits


def _bounds(limits: JointLimits, qc: FloatArray, w: FloatArray) -> _Bounds:
    lo = (limits.lower - _LIMIT_TOL)[:, None]
    return _Bounds(
        lo, lo / _TWO_PI, (limits.upper + _LIMIT_TOL)[:, None], qc[:, None], w,
        _needs_flip(limits),
    )


def _wrap_into(q: FloatArray, bounds: _Bounds) -> tuple[FloatArray, FloatArray]:
    """Wrap angles (7, M) into [lower, lower + 2 pi); return them and the (M,) within-limit mask.

    Every arm range is narrower than 2 pi, so each angle has at most one representative
    inside the limits. Columns with a NaN are outside. Joint-major layout: reductions over
    the 7 joints run along the outer axis, which numpy does fast.
    """
    qw = q - _TWO_PI * np.floor(q * (1.0 / _TWO_PI) - bounds.inv_lo)
    with np.errstate(invalid="ignore"):
        ok = np.max(qw - bounds.hi, axis=0) <= 0.0  # NaN compares False
    return qw, ok


def _dh_limits(limits: JointLimits, geo: _ArmGeometry) -> JointLimits:
    """The limits in DH angle space (sign * q): a joint with sign -1 swaps and negates them."""
    if not geo.mirrored:
        return limits
    neg = geo.signs < 0
    return JointLimits(
        np.where(neg, -limits.upper, limits.lower), np.where(neg, -limits.lower, limits.upper)
    )


def arm_candidates(
    T_armbase_tool: ArrayLike,
    q2: ArrayLike,
    limits: JointLimits | None = None,
    side: Side = "right",
) -> FloatArray:
    """Every closed-form solution within the limits for the given J2 values.

    T_armbase_tool: (4, 4) target tool pose in the arm base frame. q2: (N,) J2 values [rad].
    Returns (M, 7) [rad], angles wrapped into the limit profile (default: calibrated).
    """
    geo = _geometry(_check_side(side))
    limits = _dh_limits(arm_limits() if limits is None else limits, geo)
    T = _as_pose(T_armbase_tool)
    q2 = geo.signs[2] * np.atleast_1d(np.asarray(q2, dtype=float))
    bounds = _bounds(limits, np.zeros(7), np.ones(7))
    q = _candidates(_target(T, geo), geo, q2, bounds.flip)
    qw, ok = _wrap_into(q.reshape(7, -1), bounds)
    return qw[:, ok].T * geo.signs


def _as_pose(T: ArrayLike) -> FloatArray:
    """T as a float (4, 4) array; IKInfeasible if not finite, ConfigError if not a pose."""
    return _pose_rows(T)[0]


def _pose_rows(T: ArrayLike) -> tuple[FloatArray, list[list[float]]]:
    """:func:`_as_pose`, and the pose as T.tolist() (4 rows of 4 floats) for scalar math."""
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ConfigError(f"target pose must be a (4, 4) homogeneous transform, got {T.shape}")
    rows = T.tolist()  # plain floats: cheaper than numpy calls at this size
    (x0, y0, z0, px), (x1, y1, z1, py), (x2, y2, z2, pz) = rows[:3]
    tol = 1e-6  # orthonormal columns, right-handed
    handed = (x1 * y2 - x2 * y1) * z0 + (x2 * y0 - x0 * y2) * z1 + (x0 * y1 - x1 * y0) * z2
    # Written to fail on NaN (every comparison with NaN is False), so that a pose passing it
    # has a finite rotation block; then only the position is left to check.
    if not (
        handed >= 0.0
        and -tol <= x0 * x0 + x1 * x1 + x2 * x2 - 1.0 <= tol
        and -tol <= y0 * y0 + y1 * y1 + y2 * y2 - 1.0 <= tol
        and -tol <= z0 * z0 + z1 * z1 + z2 * z2 - 1.0 <= tol
        and -tol <= x0 * y0 + x1 * y1 + x2 * y2 <= tol
        and -tol <= x0 * z0 + x1 * z1 + x2 * z2 <= tol
        and -tol <= y0 * z0 + y1 * z1 + y2 * z2 <= tol
        and math.isfinite(px + py + pz)
    ):
        if not math.isfinite(sum(map(sum, rows))):
            raise IKInfeasible("target pose is not finite (NaN or inf entries); nothing to reach")
        raise ConfigError("target pose's rotation block is not a rotation matrix")
    return T, rows


# --------------------------------------------------------------------------------------------
# the free-angle sweep


def _sweep(
    tgt: _Target, geo: _ArmGeometry, q2: FloatArray, bounds: _Bounds
) -> tuple[FloatArray, FloatArray]:
    """Wrapped candidates (7, B*N*4) for the J2 values q2 (N,), and their squared weighted
    distance to the current joints (B*N*4,), inf where a candidate does not exist or breaks a
    limit."""
    q = _candidates(tgt, geo, q2, bounds.flip).reshape(7, -1)
    qw, ok = _wrap_into(q, bounds)
    diff = qw - bounds.qc
    cost = bounds.w @ (diff * diff)
    cost[~ok] = np.inf
    return qw, cost


NEAR_MISSES = 4
"""When the coarse grid finds nothing: how many least-violating samples to search around."""
NEAR_MISS_POINTS = 41
"""Fine samples over +-1 coarse step around each near miss (0.18 deg with the default grid)."""


def _near_miss_grid(
    qw: FloatArray, bounds: _Bounds, step: float, lo2: float, hi2: float
) -> FloatArray:
    """J2 samples around the coarse candidates that miss the limits by the least.

    A target made by joints near their limits can have a feasible J2 window narrower than the
    coarse step; the candidates that exist but break a limit by a little point to it.
    """
    # Angular distance of each joint to its range (qw lies in [lo, lo + 2 pi)): past the upper
    # limit, or below the lower one (wrapped to just under lo + 2 pi).
    over = np.minimum(qw - bounds.hi, bounds.lo + _TWO_PI - qw)
    with np.errstate(invalid="ignore"):
        excess = np.max(over, axis=0)  # NaN where the candidate does not exist
    excess[np.isnan(excess)] = np.inf
    k = min(NEAR_MISSES, excess.shape[0])
    idx = np.argpartition(excess, k - 1)[:k]
    centres = qw[2, idx[np.isfinite(excess[idx])]]
    if centres.size == 0:
        return np.empty(0)
    offsets = np.linspace(-step, step, NEAR_MISS_POINTS)
    return np.clip((centres[:, None] + offsets).ravel(), lo2, hi2)


@lru_cache(maxsize=16)
def _unit_grid(n: int) -> FloatArray:
    """n points evenly spread over [0, 1] (cached: np.linspace costs more than a solve step)."""
    g = np.linspace(0.0, 1.0, n)
    g.setflags(write=False)
    return g


def _fk_one(q: FloatArray, geo: _ArmGeometry) -> FloatArray:
    """T_armbase_tool (4, 4) of one joint vector (7,), all 8 DH rows built in one go."""
    rows = geo.rows
    th = np.array([r.theta_offset for r in rows])
    th[:7] += q
    ct, st = np.cos(th), np.sin(th)
    ca, sa, a, d = geo.dh_ca, geo.dh_sa, geo.dh_a, geo.dh_d
    T = np.zeros((8, 4, 4))
    T[:, 0, 0] = ct
    T[:, 0, 1] = -st
    T[:, 0, 3] = a
    T[:, 1, 0] = st * ca
    T[:, 1, 1] = ct * ca
    T[:, 1, 2] = -sa
    T[:, 1, 3] = -sa * d
    T[:, 2, 0] = st * sa
    T[:, 2, 1] = ct * sa
    T[:, 2, 2] = ca
    T[:, 2, 3] = ca * d
    T[:, 3, 3] = 1.0
    out = T[0]
    for i in range(1, 8):
        out = out @ T[i]
    return out


def _verified_best(
    qw: FloatArray, cost: FloatArray, T: FloatArray, geo: _ArmGeometry
) -> tuple[int, float, float] | None:
    """Index of the cheapest candidate that passes the FK check, with its errors; else None."""
    cost = cost.copy()
    for _ in range(8):
        i = int(np.argmin(cost))
        if not math.isfinite(cost[i]):
            return None
        dp, dr = pose_error(_fk_one(qw[:, i], geo), T)
        if dp <= POSITION_TOLERANCE and dr <= ORIENTATION_TOLERANCE:
            return i, dp, dr
        cost[i] = np.inf  # numerically bad (near a singular branch): reject it
    return None


_Angles = tuple[float, float, float, float, float, float, float]
"""(7,) joint angles [rad] or slopes [1] of one closed-form solution."""


def _branch_point(
    tgt: _Target, geo: _ArmGeometry, q2: float, branch: _Branch, slopes: bool
) -> tuple[_Angles, _Angles | None] | None:
    """One branch of :func:`_candidates` at one J2, in plain float math (no numpy overhead).

    q2: J2 [rad]; branch: (J3 arccos sign, J1 arccos sign, flipped wrist). Returns the 7 joint
    angles [rad] (DH angle minus offset, not wrapped into the limits) and, if slopes, their
    slopes dq/dJ2 along the branch (:func:`_joint_slopes`, from the closed form's own sines
    and cosines; else None); None if the branch does not exist at q2 (an arccos argument
    beyond +-1) or, with slopes, sits exactly on a singularity.
    """
    a2, d2, a3, d4, off0, off1, off2, off3, off4, off5, off6, e3a, e3a0, beta, e3g = geo.chain
    _, _, _, tz, (ra0, ra1, ra2), (r0, r1, r2), (rb0, rb1, rb2), k3, phi = tgt
    sign3, sign1, flip = branch
    th2 = q2 + off2
    c2, s2 = math.cos(th2), math.sin(th2)
    alpha = e3a * c2 - e3a0
    x3 = (k3 - e3g * c2) / math.hypot(alpha, beta)
    if not -1.0 <= x3 <= 1.0:
        return None
    th3 = math.atan2(alpha, beta) + sign3 * math.acos(x3)
    s3, c3 = math.sin(th3), math.cos(th3)
    big_a = a3 - d4 * s3
    px, py, pz = a2 + c2 * big_a, -d2 - d4 * c3, s2 * big_a
    rho = math.hypot(px, py)
    if rho == 0.0 or not -rho <= tz <= rho:
        return None
    th1 = math.atan2(px, py) + sign1 * math.acos(tz / rho)
    c1, s1 = math.cos(th1), math.sin(th1)
    th0 = phi - math.atan2(-pz, c1 * px - s1 * py)
    c0, s0 = math.cos(th0), math.sin(th0)
    h = c0 * r0 + s0 * r2
    y0, y1, y2 = c1 * h - s1 * r1, -(s1 * h + c1 * r1), s0 * r0 - c0 * r2
    z = c2 * y0 + s2 * y2
    u0, u1, u2 = c3 * z - s3 * y1, s3 * z + c3 * y1, s2 * y0 - c2 * y2
    e0, e2 = -c2 * s3, -s2 * s3
    f, m1 = c1 * e0 + s1 * c3, c1 * c3 - s1 * e0
    m0, m2 = c0 * f + s0 * e2, s0 * f - c0 * e2
    c5 = 1.0 if u1 > 1.0 else (u1 if u1 > -1.0 else -1.0)  # u1 clipped into [-1, 1]
    th5 = math.acos(c5)
    th4 = math.atan2(-u2, u0)
    th6 = math.atan2(rb0 * m0 + rb1 * m1 + rb2 * m2, ra0 * m0 + ra1 * m1 + ra2 * m2)
    if flip:
        th4, th5, th6 = th4 + math.pi, -th5, th6 + math.pi
    angles = (th0 - off0, th1 - off1, q2, th3 - off3, th4 - off4, th5 - off5, th6 - off6)
    if not slopes:
        return angles, None
    s5 = math.hypot(u0, u2)  # = sin th5 (u is a unit vector), and (u0, -u2) / s5 = (c4, s4)
    if s5 == 0.0:
        return None
    c4, s4 = u0 / s5, -u2 / s5
    if flip:
        c4, s4, s5 = -c4, -s4, -s5
    dq = _joint_slopes(geo, tz, c1, s1, c2, s2, c3, s3, px, py, pz, c4, s4, c5, s5)
    return None if dq is None else (angles, dq)


def _branch_angles(tgt: _Target, geo: _ArmGeometry, q2: float, branch: _Branch) -> _Angles | None:
    """The joint angles of :func:`_branch_point` alone (7,) [rad], or None."""
    point = _branch_point(tgt, geo, q2, branch, False)
    return None if point is None else point[0]


def _within_limits(
    q: Sequence[float],
    lo: Sequence[float],
    hi: Sequence[float],
    qc: list[float],
    w: list[float],
) -> tuple[float, list[float]] | None:
    """(weighted squared distance to qc [rad^2], q wrapped into the limits) or None if a joint
    breaks its limit.

    q: (7,) angles [rad]; lo, hi: (7,) limits widened by _LIMIT_TOL. Each angle goes to its
    representative in [lo, lo + 2 pi); every arm range is narrower than 2 pi, so that is the
    only one that can lie within the limits. The tightest limits (the wrist's) are checked
    first. Unrolled: this is the inner loop of the fast path and the 1-D searches.
    """
    tau = _TWO_PI
    q0, q1, q2, q3, q4, q5, q6 = q
    lo0, lo1, lo2, lo3, lo4, lo5, lo6 = lo
    hi0, hi1, hi2, hi3, hi4, hi5, hi6 = hi
    q5 = lo5 + (q5 - lo5) % tau
    if q5 > hi5:
        return None
    q4 = lo4 + (q4 - lo4) % tau
    if q4 > hi4:
        return None
    q6 = lo6 + (q6 - lo6) % tau
    if q6 > hi6:
        return None
    q3 = lo3 + (q3 - lo3) % tau
    if q3 > hi3:
        return None
    q1 = lo1 + (q1 - lo1) % tau
    if q1 > hi1:
        return None
    q0 = lo0 + (q0 - lo0) % tau
    if q0 > hi0:
        return None
    q2 = lo2 + (q2 - lo2) % tau
    if q2 > hi2:
        return None
    c0, c1, c2, c3, c4, c5, c6 = qc
    w0, w1, w2, w3, w4, w5, w6 = w
    d0, d1, d2, d3 = q0 - c0, q1 - c1, q2 - c2, q3 - c3
    d4, d5, d6 = q4 - c4, q5 - c5, q6 - c6
    cost = (
        w0 * d0 * d0 + w1 * d1 * d1 + w2 * d2 * d2 + w3 * d3 * d3
        + w4 * d4 * d4 + w5 * d5 * d5 + w6 * d6 * d6
    )
    return cost, [q0, q1, q2, q3, q4, q5, q6]


def _branch_solution(
    tgt: _Target,
    geo: _ArmGeometry,
    q2: float,
    branch: _Branch,
    lo: Sequence[float],
    hi: Sequence[float],
    qc: list[float],
    w: list[float],
) -> tuple[float, list[float]] | None:
    """One branch at one J2 (:func:`_branch_angles`) checked against the limits lo, hi (widened
    by _LIMIT_TOL, :func:`_within_limits`): (cost, q) or None if it does not exist there or
    breaks a limit.
    """
    q = _branch_angles(tgt, geo, q2, branch)
    return None if q is None else _within_limits(q, lo, hi, qc, w)


def _fold_measure(tgt: _Target, geo: _ArmGeometry, q2: float, sign3: float, use_x3: bool) -> float:
    """|x| - 1 for the arccos argument that folds a branch at J2 = q2 (<= 0: the branch exists).

    use_x3: the elbow argument x3 (J3 branches meet at |x3| = 1); else the shoulder argument
    x1 of the J3 branch sign3 (J1 branches meet at |x1| = 1).
    """
    a2, d2, a3, d4 = geo.a2, geo.d2, geo.a3, geo.d4
    c2 = math.cos(q2 + geo.offsets[2])
    alpha = (-2.0 * d4 * a2) * c2 - 2.0 * d4 * a3
    beta = 2.0 * d2 * d4
    x3 = ((tgt.t_sq - a2 * a2 - a3 * a3 - d2 * d2 - d4 * d4) - (2.0 * a2 * a3) * c2) / math.hypot(
        alpha, beta
    )
    if use_x3 or abs(x3) > 1.0:
        return abs(x3) - 1.0 if use_x3 else 1.0
    th3 = math.atan2(alpha, beta) + sign3 * math.acos(x3)
    big_a = a3 - d4 * math.sin(th3)
    rho = math.hypot(a2 + c2 * big_a, -d2 - d4 * math.cos(th3))
    return abs(tgt.tz) / rho - 1.0 if rho > 0.0 else 1.0


_FOLD_ITERATIONS = 40
"""At most this many regula-falsi steps to locate a branch fold in J2."""


def _fold_point(
    tgt: _Target, geo: _ArmGeometry, q_in: float, q_out: float, sign3: float
) -> tuple[float, bool] | None:
    """The J2 in [q_in, q_out] where the branch through q_in (existing) folds before q_out.

    Near a fold the joints move like sqrt(distance to the fold), so the closest solution often
    sits exactly on it, where bisection converges slowly; the fold is a root of a smooth
    function of J2, found by the Illinois variant of regula falsi. Returns the root on the
    existing side and whether it is an elbow (J3) fold rather than a shoulder (J1) one, or
    None when q_out is infeasible for another reason (a joint limit).
    """
    use_x3 = _fold_measure(tgt, geo, q_out, sign3, True) > 0.0
    g_in = _fold_measure(tgt, geo, q_in, sign3, use_x3)
    g_out = _fold_measure(tgt, geo, q_out, sign3, use_x3)
    if not (g_in <= 0.0 < g_out):
        return None
    side = 0
    for _ in range(_FOLD_ITERATIONS):
        x = (q_in * g_out - q_out * g_in) / (g_out - g_in)
        gx = _fold_measure(tgt, geo, x, sign3, use_x3)
        if gx <= 0.0:
            q_in, g_in = x, gx
            if side == -1:
                g_out *= 0.5
            side = -1
        else:
            q_out, g_out = x, gx
            if side == 1:
                g_in *= 0.5
            side = 1
        if -1e-14 < g_in or abs(q_out - q_in) < 1e-13:
            break
    return q_in, use_x3


REFINE_ITERATIONS = 5
"""Steps of the 1-D search in J2 on the best branch (parabolic steps, bisection where the
branch leaves the limits), after the coarse grid."""
_REFINE_XTOL = 1e-5
"""Stop the J2 search when its bracket is shorter than this [rad]."""


class _Search(NamedTuple):
    """What a 1-D search in J2 along one branch needs besides the bracket."""

    tgt: _Target
    geo: _ArmGeometry
    lower: Sequence[float]  # (7,) joint limits [rad]
    upper: Sequence[float]
    qc: list[float]  # (7,) current joints [rad]
    w: list[float]  # (7,) distance weights
    lo: Sequence[float]  # (7,) limits widened by _LIMIT_TOL, as _within_limits takes them
    hi: Sequence[float]


def _search_context(
    tgt: _Target,
    geo: _ArmGeometry,
    lower: list[float],
    upper: list[float],
    qc: list[float],
    w: list[float],
) -> _Search:
    """The :class:`_Search` of a solve: limits, current joints, weights as (7,) lists."""
    lo = [v - _LIMIT_TOL for v in lower]
    hi = [v + _LIMIT_TOL for v in upper]
    return _Search(tgt, geo, lower, upper, qc, w, lo, hi)


def _search_branch(
    ctx: _Search,
    branch: _Branch,
    a: float,
    fa: float,
    c: float,
    fc: float,
    b: float,
    fb: float,
) -> _Solution | None:
    """Minimise the cost along one branch in the bracket a <= c <= b (f = inf: infeasible).

    Successive parabolic interpolation while both ends are feasible, bisection of the larger
    side otherwise (the minimum can then sit on a joint limit). Returns the best solution
    found that beats fc, or None.
    """
    best: _Solution | None = None
    for _ in range(REFINE_ITERATIONS):
        if b - a < _REFINE_XTOL:
            break
        x = math.nan
        if math.isfinite(fa) and math.isfinite(fb):
            p = (c - a) * (fc - fb)
            r = (c - b) * (fc - fa)
            if p != r:
                x = c - 0.5 * ((c - a) * p - (c - b) * r) / (p - r)
        converged = abs(x - c) < _REFINE_XTOL  # False for NaN
        if not (a < x < b) or abs(x - c) < 0.01 * _REFINE_XTOL:
            x = 0.5 * (a + c) if c - a > b - c else 0.5 * (c + b)
            converged = False
        sol = _branch_solution(ctx.tgt, ctx.geo, x, branch, ctx.lo, ctx.hi, ctx.qc, ctx.w)
        fx = sol[0] if sol is not None else math.inf
        if converged and fx < fc:  # a parabolic step this small: the minimum is found
            return sol
        if fx < fc:
            if x < c:
                b, fb = c, fc
            else:
                a, fa = c, fc
            c, fc, best = x, fx, sol
        elif x < c:
            a, fa = x, fx
        else:
            b, fb = x, fx
    return best


def _refine(
    tgt: _Target,
    geo: _ArmGeometry,
    cost: FloatArray,
    grid: FloatArray,
    n_uniform: int,
    limits: JointLimits,
    qc: FloatArray,
    w: FloatArray,
) -> _Solution | None:
    """Refine the best sample of a J2 sweep along its branch: (cost, q), or None if no better.

    The bracket is the best sample's grid neighbours on the same branch (their costs are known
    from the sweep, inf where the branch does not exist or breaks a limit). Where a neighbour
    lies beyond a branch fold (the two J1 or the two J3 solutions meet), the fold is located
    exactly and becomes the bracket end; the partner branch, which continues from the fold
    back toward the coarse sample, is searched too.
    """
    i = int(np.argmin(cost))
    fc = float(cost[i])
    if not math.isfinite(fc):
        return None
    n_grid = grid.shape[0]
    n, b = divmod(i % (4 * n_grid), 4)  # layout of _candidates: (wrist, sample, 4 branches)
    flip = i >= 4 * n_grid
    branch = (1.0 if b < 2 else -1.0, 1.0 if b % 2 == 0 else -1.0, flip)
    ctx = _search_context(
        tgt, geo, limits.lower.tolist(), limits.upper.tolist(), qc.tolist(), w.tolist()
    )
    c = float(grid[n])
    if n < n_uniform:  # a uniform-grid sample: neighbours i -+ 4
        a = float(grid[n - 1]) if n > 0 else c
        fa = float(cost[i - 4]) if n > 0 else math.inf
        bb = float(grid[n + 1]) if n < n_uniform - 1 else c
        fb = float(cost[i + 4]) if n < n_uniform - 1 else math.inf
    else:  # the extra sample at the current J2: bracket by one grid step each side
        h = float(grid[1] - grid[0])
        a, bb = max(c - h, ctx.lower[2]), min(c + h, ctx.upper[2])
        fa = fb = math.inf
    best: _Solution | None = None
    partner: tuple[_Branch, float, float, float, float] | None = None
    c0 = c
    for side in (-1, 1):
        end, f_end = (a, fa) if side < 0 else (bb, fb)
        if f_end != math.inf or end == c0:
            continue
        fold = _fold_point(tgt, geo, c0, end, branch[0])
        if fold is None:
            continue
        x, elbow = fold
        sol = _branch_solution(tgt, geo, x, branch, ctx.lo, ctx.hi, ctx.qc, ctx.w)
        if sol is None:
            continue
        if side < 0:
            a, fa = x, sol[0]
        else:
            bb, fb = x, sol[0]
        if sol[0] < fc:
            best, c, fc = sol, x, sol[0]
        if partner is None and n < n_uniform:
            other = (-branch[0], branch[1], flip) if elbow else (branch[0], -branch[1], flip)
            j = i ^ (2 if elbow else 1)  # the partner branch at the same sample
            partner = (other, min(x, c0), max(x, c0), float(cost[j]), sol[0])
    found = _search_branch(ctx, branch, a, fa, c, fc, bb, fb)
    if found is not None:
        best, fc = found, found[0]
    if partner is not None:
        other, lo, hi, f_c0, f_x = partner
        # the partner's bracket: [coarse sample, fold] with both ends known
        f_lo, f_hi = (f_x, f_c0) if lo < c0 else (f_c0, f_x)
        mid = lo if f_lo <= f_hi else hi
        found = _search_branch(ctx, other, lo, f_lo, mid, min(f_lo, f_hi), hi, f_hi)
        if found is not None and found[0] < fc:
            best = found
    return best


# --------------------------------------------------------------------------------------------
# the fast path: the free-angle iteration started at the current J2


FAST_ITERATIONS = 10
"""Steps of the fast path's 1-D search at most; without convergence it declines."""
FAST_FTOL = 1e-8
"""The fast path's search stops when its next step would lower the squared distance by less
than this [rad^2] (as its model predicts): the distance is then within about
FAST_FTOL / (2 distance), ~1e-8 rad, of the minimum's (a few 1e-6 rad next to a fold, where
the joints move like a square root of J2), far below the encoder resolution (0.022 deg,
3.8e-4 rad)."""
FAST_FOLD_HALVINGS = 3
"""Where a step of the fast path's search lands beyond the end of its branch (a fold), it is
halved up to this many times before the search declines."""
FAST_MAX_STEP = 0.5
"""Longest step [rad] of the fast path's search: a longer one means the current J2 is not
near a minimum of its branch, and the fast path declines."""


class _Sample(NamedTuple):
    """The J2-only constants of the closed form at one free-angle sample."""

    q2: float  # J2 [rad] (DH angle space)
    c2: float  # cos th2
    s2: float  # sin th2
    phase3: float  # atan2(alpha, beta) of the elbow equation [rad]
    inv_h3: float  # 1 / hypot(alpha, beta) [1/m^2]
    g3: float  # 2 a2 a3 cos th2 [m^2]


def _sample(q2: float, geo: _ArmGeometry) -> _Sample:
    _, _, _, _, _, _, off2, _, _, _, _, e3a, e3a0, beta, e3g = geo.chain
    th2 = q2 + off2
    c2 = math.cos(th2)
    alpha = e3a * c2 - e3a0
    return _record(_Sample, (
        q2, c2, math.sin(th2), math.atan2(alpha, beta), 1.0 / math.hypot(alpha, beta), e3g * c2
    ))


@lru_cache(maxsize=32)
def _grid_samples(
    side: Side, lo2: float, hi2: float, n: int
) -> tuple[tuple[float, ...], tuple[_Sample, ...]]:
    """The sweep's coarse J2 grid (n samples over [lo2, hi2] [rad], DH angle space, as
    solve_arm builds it): its J2 values (ascending) and each sample's constants."""
    geo = _geometry(side)
    q2 = tuple((lo2 + (hi2 - lo2) * _unit_grid(n)).tolist())
    return q2, tuple(_sample(x, geo) for x in q2)


def _other_branch_closer(
    grid: tuple[tuple[float, ...], tuple[_Sample, ...]],
    ctx: _Search,
    flip: bool,
    skip: _Branch,
    bound: float,
    skip_from: float = -math.inf,
    skip_to: float = math.inf,
    elbows: tuple[float, ...] = _BOTH_ELBOWS,
) -> bool:
    """Whether a branch other than skip (skip too, outside J2 in [skip_from, skip_to] [rad])
    has a within-limit candidate closer than bound [rad^2] at a sample of the coarse J2 grid
    (:func:`_grid_samples`).

    Only samples with w2 (J2 - qc2)^2 < bound can hold one; at each, the elbow and shoulder
    stages of the closed form give the distance of J2, J3 and J1 so far, which drops almost
    every other branch (the other J3 solution is usually outside the elbow's limits, the other
    J1 solution far from the current one); the few left go on to J0 and the wrist with the
    same pruning (:func:`_finish_branch`). Exact: the same candidates as the numpy sweep's.

    The other J1 solution of skip's elbow usually goes without solving for J1: the two are the
    zeros of F(th1) = px sin th1 + py cos th1 - tz (th1 = J1 + offset), with slopes of opposite
    signs (skip's, -sign1 rho sin(acos(tz / rho)), and the other's). Within r1 of the current
    th1c, r1^2 = (bound - distance so far) / w1 < (pi/2)^2, F is monotone if
    |F'(th1c)| >= rho r1 (>= rho sin r1); then it has at most one zero there, of the sign of
    F'(th1c). If that is skip's sign, the other solution is farther than r1: too far.

    elbows: the J3 arccos signs to check, those :func:`_elbow_signs` leaves (a dropped one
    has no within-limit J3 solution at any J2 of the profile).
    """
    tgt, geo, _, _, qc, w, lo, hi = ctx
    a2, d2, a3, d4 = geo.a2, geo.d2, geo.a3, geo.d4
    off1, off3 = geo.offsets[1], geo.offsets[3]
    k3, tz = tgt.k3, tgt.tz
    qc1, qc2, qc3 = qc[1], qc[2], qc[3]
    w1, w2, w3 = w[1], w[2], w[3]
    lo1, hi1, lo3, hi3 = lo[1], hi[1], lo[3], hi[3]
    tau = _TWO_PI
    wrists = (False, True) if flip else (False,)
    c1c, s1c = math.cos(qc1 + off1), math.sin(qc1 + off1)
    quick = not flip and w1 > 0.0  # the monotonicity test applies (one wrist per J1)
    r1_max = 0.25 * math.pi * math.pi * w1  # (pi/2)^2 w1
    skip3, skip1, skip_flip = skip
    q2s, samples = grid
    first, last = 0, len(samples)
    if w2 > 0.0:  # the J2 window
        half = math.sqrt(bound / w2)
        first = bisect.bisect_left(q2s, qc2 - half)
        last = bisect.bisect_right(q2s, qc2 + half)
    for q2, c2, s2, phase3, inv_h3, g3 in samples[first:last]:
        d = q2 - qc2
        f2 = w2 * d * d
        x3 = (k3 - g3) * inv_h3
        if f2 >= bound or not -1.0 <= x3 <= 1.0:
            continue
        skipping = skip_from <= q2 <= skip_to  # skip's branch is left out at this J2
        acos3 = math.acos(x3)
        for sign3 in elbows:
            th3 = phase3 + sign3 * acos3
            v3 = lo3 + (th3 - off3 - lo3) % tau
            if v3 > hi3:
                continue
            d = v3 - qc3
            f3 = f2 + w3 * d * d
            if f3 >= bound:
                continue
            s3, c3 = math.sin(th3), math.cos(th3)
            big_a = a3 - d4 * s3
            px, py = a2 + c2 * big_a, -d2 - d4 * c3
            if quick and skipping and sign3 == skip3:
                room = bound - f3  # = w1 r1^2
                slope = px * c1c - py * s1c  # F'(th1c)
                if (
                    room < r1_max
                    and slope * skip1 < 0.0
                    and slope * slope * w1 >= (px * px + py * py) * room
                ):
                    continue
            rho = math.hypot(px, py)
            if not (rho > 0.0 and -rho <= tz <= rho):
                continue
            phase1, acos1 = math.atan2(px, py), math.acos(tz / rho)
            for sign1 in (1.0, -1.0):
                todo = wrists
                if skipping and sign1 == skip1 and sign3 == skip3:
                    if not flip:
                        continue
                    todo = (not skip_flip,)
                th1 = phase1 + sign1 * acos1
                v1 = lo1 + (th1 - off1 - lo1) % tau
                if v1 > hi1:
                    continue
                d = v1 - qc1
                f1 = f3 + w1 * d * d
                if f1 < bound and (
                    _finish_branch(
                        ctx, todo, q2, c2, s2, v3, s3, c3, px, py, s2 * big_a, th1, v1, f1, bound
                    )
                    is not None
                ):
                    return True
    return False


def _finish_branch(
    ctx: _Search,
    wrists: tuple[bool, ...],
    q2: float,
    c2: float,
    s2: float,
    v3: float,
    s3: float,
    c3: float,
    px: float,
    py: float,
    pz: float,
    th1: float,
    v1: float,
    f1: float,
    bound: float,
) -> tuple[float, list[float], bool] | None:
    """The last stages of the closed form (J0, then the wrist) of a branch whose J2, J3 and J1
    are known, as a branch and bound: the joints come in the order J0, J5, J4, J6 and a branch
    is dropped as soon as one breaks its limit or the weighted squared distance so far
    reaches bound [rad^2].

    The elbow and shoulder stages' results (as :func:`_branch_angles` computes them): q2 [rad]
    with c2, s2 = cos, sin th2; v3 (J3 wrapped into the limits) with s3, c3 = sin, cos th3;
    (px, py, pz) = W - S before the J0, J1 rotations [m]; th1 (DH angle) and v1 (J1 wrapped
    into the limits) [rad]; f1: the weighted squared distance of J2, J3 and J1 [rad^2].
    wrists: the wrist branches to try, (False,), (True,) or (False, True) (False: sin th5 >= 0;
    True: the flipped one). Returns (cost, q (7,) wrapped into the limits, flipped) of the
    closest of them closer than bound, or None.
    """
    tgt, geo, _, _, qc, w, lo, hi = ctx
    off0, _, _, _, off4, off5, off6 = geo.offsets
    tau = _TWO_PI
    c1, s1 = math.cos(th1), math.sin(th1)
    th0 = tgt.phi - math.atan2(-pz, c1 * px - s1 * py)
    v0 = lo[0] + (th0 - off0 - lo[0]) % tau
    if v0 > hi[0]:
        return None
    d = v0 - qc[0]
    f0 = f1 + w[0] * d * d
    if f0 >= bound:
        return None
    c0, s0 = math.cos(th0), math.sin(th0)  # the wrist, as in _branch_angles
    r0, r1, r2 = tgt.r1
    ra0, ra1, ra2 = tgt.r_col0
    rb0, rb1, rb2 = tgt.r_col2
    h = c0 * r0 + s0 * r2
    y0, y1, y2 = c1 * h - s1 * r1, -(s1 * h + c1 * r1), s0 * r0 - c0 * r2
    z = c2 * y0 + s2 * y2
    u0, u1, u2 = c3 * z - s3 * y1, s3 * z + c3 * y1, s2 * y0 - c2 * y2
    e0, e2 = -c2 * s3, -s2 * s3
    f, m1 = c1 * e0 + s1 * c3, c1 * c3 - s1 * e0
    m0, m2 = c0 * f + s0 * e2, s0 * f - c0 * e2
    th5 = math.acos(1.0 if u1 > 1.0 else (u1 if u1 > -1.0 else -1.0))  # clipped into [-1, 1]
    th4 = math.atan2(-u2, u0)
    th6 = math.atan2(rb0 * m0 + rb1 * m1 + rb2 * m2, ra0 * m0 + ra1 * m1 + ra2 * m2)
    found: tuple[float, list[float], bool] | None = None
    for flipped in wrists:
        if flipped:
            th4, th5, th6 = th4 + math.pi, -th5, th6 + math.pi
        v5 = lo[5] + (th5 - off5 - lo[5]) % tau
        if v5 > hi[5]:
            continue
        d = v5 - qc[5]
        f5 = f0 + w[5] * d * d
        if f5 >= bound:
            continue
        v4 = lo[4] + (th4 - off4 - lo[4]) % tau
        if v4 > hi[4]:
            continue
        d = v4 - qc[4]
        f4 = f5 + w[4] * d * d
        if f4 >= bound:
            continue
        v6 = lo[6] + (th6 - off6 - lo[6]) % tau
        if v6 > hi[6]:
            continue
        d = v6 - qc[6]
        cost = f4 + w[6] * d * d
        if cost < bound:
            bound = cost
            found = (cost, [v0, v1, q2, v3, v4, v5, v6], flipped)
    return found


_WRISTS = {False: (False,), True: (False, True)}
"""The wrist branches (flipped or not) to try, by whether the flipped one can be within the
limits (_needs_flip)."""


def _best_at(
    smp: _Sample,
    ctx: _Search,
    flip: bool,
    bound: float = math.inf,
    elbows: tuple[float, ...] = _BOTH_ELBOWS,
) -> tuple[float, list[float], _Branch] | None:
    """The closest within-limit solution at one J2 sample, if it is closer than bound.

    The closed form of :func:`_branch_angles` for every branch at once (shared J2 and J3
    parts), as a branch and bound: the joints come in the closed form's order J2, J3, J1, J0,
    J5, J4, J6 (the last four by :func:`_finish_branch`), and a branch is dropped as soon as a
    joint breaks its limit or the weighted squared distance of the joints so far reaches
    bound [rad^2] (the other terms only add to it); of the two J1 solutions the closer goes
    first, so that the other is usually dropped early. elbows: the J3 arccos signs to try
    (default both; :func:`_elbow_signs`). Returns (cost, q (7,) wrapped into the limits,
    branch), or None if no branch beats bound.
    """
    q2, c2, s2, phase3, inv_h3, g3 = smp
    tgt, geo, _, _, qc, w, lo, hi = ctx
    d = q2 - qc[2]
    f2 = w[2] * d * d
    if f2 >= bound:
        return None
    x3 = (tgt.k3 - g3) * inv_h3
    if not -1.0 <= x3 <= 1.0:  # the wrist centre is out of reach at this J2
        return None
    _, _, a2, d2, a3, d4 = geo[:6]
    off1, off3 = geo.offsets[1], geo.offsets[3]
    tz = tgt.tz
    lo1, hi1, lo3, hi3 = lo[1], hi[1], lo[3], hi[3]
    qc1, qc3, w1, w3 = qc[1], qc[3], w[1], w[3]
    tau = _TWO_PI
    wrists = _WRISTS[flip]
    found: tuple[float, list[float], _Branch] | None = None
    acos3 = math.acos(x3)
    for sign3 in elbows:  # 1. elbow (the J3 signs left by _elbow_signs)
        th3 = phase3 + sign3 * acos3
        v3 = lo3 + (th3 - off3 - lo3) % tau
        if v3 > hi3:
            continue
        d = v3 - qc3
        f3 = f2 + w3 * d * d
        if f3 >= bound:
            continue
        s3, c3 = math.sin(th3), math.cos(th3)
        big_a = a3 - d4 * s3
        px, py = a2 + c2 * big_a, -d2 - d4 * c3
        rho = math.hypot(px, py)
        if not (rho > 0.0 and -rho <= tz <= rho):
            continue
        phase1, acos1 = math.atan2(px, py), math.acos(tz / rho)
        shoulders = []
        for sign1 in (1.0, -1.0):  # 2. shoulder
            th1 = phase1 + sign1 * acos1
            v1 = lo1 + (th1 - off1 - lo1) % tau
            if v1 <= hi1:
                d = v1 - qc1
                shoulders.append((f3 + w1 * d * d, th1, v1, sign1))
        if len(shoulders) == 2 and shoulders[1][0] < shoulders[0][0]:
            shoulders.reverse()
        for f1, th1, v1, sign1 in shoulders:
            if f1 >= bound:
                continue
            sol = _finish_branch(
                ctx, wrists, q2, c2, s2, v3, s3, c3, px, py, s2 * big_a, th1, v1, f1, bound
            )
            if sol is not None:  # 3. J0 and the wrist
                bound = sol[0]
                found = (sol[0], sol[1], (sign3, sign1, sol[2]))
    return found


FAST_TRUST = 0.6
"""Half-width [rad] of the J2 window (w2 (J2 - current J2)^2 < the answer's squared distance)
up to which the fast path trusts the branch it followed to have no other minimum in the
window outside what its search saw; beyond, it checks that branch's grid samples there too
(a start far from the target: its cost along a branch can have several minima). With
weights given to solve_arm it trusts nothing (0)."""


class _BranchMinimum(NamedTuple):
    """The closest solution along one branch found by :func:`_branch_search`."""

    cost: float  # weighted squared distance to the current joints [rad^2]
    q2: float  # its J2 [rad]
    q: list[float]  # (7,) joints [rad], within the limits
    curvature: float  # h of the last model: cost ~ cost_min + h (J2 - J2_min)^2 [1]
    n_points: int  # within-limit solutions the search evaluated
    q2_from: float  # the J2 interval [rad] known to be within the limits on this branch
    q2_to: float  # (narrower than the J2 limits where the search met another joint's)
    seen_from: float  # the J2 interval [rad] the search evaluated
    seen_to: float


_CROSSING_ITERATIONS = 40
"""Regula falsi (or bisection) steps at most to locate where a branch leaves a joint's
limits (the search's wide first steps can leave a wide bracket)."""
_CROSSING_XTOL = 1e-12
"""... until the bracket is shorter than this [rad] of J2."""


def _limit_crossing(
    ctx: _Search,
    branch: _Branch,
    x_in: float,
    x_out: float,
    q_out: Sequence[float],
) -> tuple[float, float, list[float]] | None:
    """Where the branch, within the limits at J2 = x_in, leaves them toward x_out [rad].

    q_out: the branch's (unwrapped) angles at x_out, where some joint breaks its limit. The
    Illinois variant of regula falsi on that joint's signed distance to the limit it crosses
    (switching joint if another one breaks its limit first), bisecting where rounding leaves
    the distances no sign change to interpolate (an end that converged from outside would
    otherwise leave the within-limit end short of the crossing). Returns (cost, J2, q) of the
    within-limit end of the final bracket (at most _CROSSING_XTOL from the crossing), or None
    if the branch ends (a fold) in between.
    """
    tgt, geo, _, _, qc, w, lo, hi = ctx
    pi, tau = math.pi, _TWO_PI

    def excess(q: Sequence[float]) -> tuple[int, float, bool]:
        """The joint furthest beyond its limits, how far [rad], and whether past the upper."""
        worst, amount, upper = -1, 0.0, True
        for j in range(7):
            v = lo[j] + (q[j] - lo[j]) % tau
            if v > hi[j]:
                over, under = v - hi[j], lo[j] + tau - v
                if min(over, under) > amount:
                    worst, amount, upper = j, min(over, under), over <= under
        return worst, amount, upper

    def margin(q: Sequence[float], j: int, upper: bool) -> float:
        """Signed distance [rad] of joint j inside the limit it crosses (< 0: beyond)."""
        if upper:
            return -((q[j] - hi[j] + pi) % tau - pi)
        return (q[j] - lo[j] + pi) % tau - pi

    q_in = _branch_angles(tgt, geo, x_in, branch)
    sol_in = None if q_in is None else _within_limits(q_in, lo, hi, qc, w)
    j, _, upper = excess(q_out)
    if q_in is None or sol_in is None or j < 0:
        return None
    m_in, m_out = margin(q_in, j, upper), margin(q_out, j, upper)
    side = 0
    for _ in range(_CROSSING_ITERATIONS):
        if abs(x_out - x_in) < _CROSSING_XTOL:
            break
        x = (x_in * m_out - x_out * m_in) / (m_out - m_in) if m_in > 0.0 > m_out else math.nan
        if not min(x_in, x_out) < x < max(x_in, x_out):  # margins lost to rounding: bisect
            x = 0.5 * (x_in + x_out)
        q = _branch_angles(tgt, geo, x, branch)
        if q is None:  # a fold between: not a limit crossing
            return None
        sol = _within_limits(q, lo, hi, qc, w)
        if sol is not None:
            x_in, q_in, m_in, sol_in = x, q, margin(q, j, upper), sol
            if side == -1:
                m_out *= 0.5
            side = -1
            continue
        k, _, k_upper = excess(q)
        if k != j:  # another joint leaves its limits first: follow that one (from x_in)
            j, upper = k, k_upper
            m_in = margin(q_in, j, upper)
            side = 0
        x_out, m_out, q_out = x, margin(q, j, upper), q
        if side == 1:
            m_in *= 0.5
        side = 1
    return sol_in[0], x_in, sol_in[1]


def _self_motion(tgt: _Target, geo: _ArmGeometry, q: Sequence[float]) -> _Angles | None:
    """The slopes dq/dJ2 (7,) [1] of the joint path through the solution q along its branch
    (:func:`_joint_slopes`), from q (7,) alone [rad, DH angles minus offsets, wrapped or not];
    None exactly on a singularity."""
    _, _, _, _, _, off1, off2, off3, off4, off5, _, _, _, _, _ = geo.chain
    a2, d2, a3, d4 = geo.a2, geo.d2, geo.a3, geo.d4
    th1, th2, th3, th4, th5 = q[1] + off1, q[2] + off2, q[3] + off3, q[4] + off4, q[5] + off5
    c2, s2, c3, s3 = math.cos(th2), math.sin(th2), math.cos(th3), math.sin(th3)
    big_a = a3 - d4 * s3
    return _joint_slopes(
        geo, tgt.tz, math.cos(th1), math.sin(th1), c2, s2, c3, s3,
        a2 + c2 * big_a, -d2 - d4 * c3, s2 * big_a,
        math.cos(th4), math.sin(th4), math.cos(th5), math.sin(th5),
    )


def _joint_slopes(
    geo: _ArmGeometry,
    tz: float,
    c1: float,
    s1: float,
    c2: float,
    s2: float,
    c3: float,
    s3: float,
    px: float,
    py: float,
    pz: float,
    c4: float,
    s4: float,
    c5: float,
    s5: float,
) -> _Angles | None:
    """The slopes dq/dJ2 (7,) [1] of the joint path of a solution along its branch: the arm's
    self-motion there (the Jacobian's null space), scaled to dJ2 = 1.

    The solution as the closed form sees it (:func:`_branch_point`): cosines and sines of its
    DH angles th1..th5, (px, py, pz) = W - S before the J0, J1 rotations [m], and tz, the
    target's [m]. Implicit differentiation of the closed form's equations, so it holds for
    any branch:

    1. elbow, alpha sin th3 + beta cos th3 = k3 - e3_gamma cos th2 with
       alpha = e3_alpha cos th2 - e3_alpha0: dth3 = sin th2 (e3_gamma + e3_alpha sin th3) /
       (alpha cos th3 - beta sin th3);
    2. shoulder, F = sin th1 px + cos th1 py - tz = 0: dth1 = -(sin th1 dpx + cos th1 dpy) / X,
       X = cos th1 px - sin th1 py (= dF/dth1), and th0 = phi - atan2(-pz, X):
       dth0 = (X dpz - pz dX) / (pz^2 + X^2);
    3. wrist: the tool keeps its orientation, so the wrist's angular velocity cancels that of
       frame 3, omega_3 (body frame; R_03 = Rx90 Rz(th0) Rx90 Rz(th1) Rx90 Rz(th2) Rx90
       Rz(th3), summed from J0 outward). With M = Rz(th4) Rx90 Rz(th5) Rx90 Rz(th6)
       = Rx90 W Rx(-90) (as in :func:`_candidates`), M's spatial angular velocity
       dth4 e_z + dth5 (s4, -c4, 0) + dth6 (c4 s5, s4 s5, -c5) = -Rx90 omega_3 = t, so
       dth6 = (c4 t_x + s4 t_y) / s5, dth5 = s4 t_x - c4 t_y, dth4 = t_z + c5 dth6.

    The slopes grow without bound toward a fold (where two J1 or two J3 solutions meet) and
    the wrist singularity (sin th5 = 0); None exactly on one. The tests compare them with
    finite differences of :func:`_branch_angles`.
    """
    _, _, a3, d4, _, _, _, _, _, _, _, e3a, e3a0, beta, e3g = geo.chain
    den3 = (e3a * c2 - e3a0) * c3 - beta * s3
    x1 = c1 * px - s1 * py
    if den3 == 0.0 or x1 == 0.0 or s5 == 0.0:
        return None
    dth3 = s2 * (e3g + e3a * s3) / den3  # 1. elbow
    big_a, dbig_a = a3 - d4 * s3, -d4 * c3 * dth3
    dpx, dpy, dpz = c2 * dbig_a - s2 * big_a, d4 * s3 * dth3, s2 * dbig_a + c2 * big_a
    dth1 = -(s1 * dpx + c1 * dpy) / x1  # 2. shoulder
    dx1 = c1 * dpx - s1 * dpy - dth1 * tz  # (s1 px + c1 py = tz)
    dth0 = (x1 * dpz - pz * dx1) / (pz * pz + x1 * x1)
    # 3. wrist: omega_3 = e_z dth3 + A3 (e_z + A2 (e_z dth1 + A1 e_z dth0)), A = Rz(-th) Rx(-90)
    wx, wy, wz = s1 * dth0, c1 * dth0, dth1  # (the first rotation, of (0, 0, dth0))
    wx, wy, wz = c2 * wx + s2 * wz, c2 * wz - s2 * wx, 1.0 - wy
    wx, wy, wz = c3 * wx + s3 * wz, c3 * wz - s3 * wx, dth3 - wy
    tx, ty, tz = -wx, wz, -wy  # t = -Rx90 omega_3
    dth6 = (c4 * tx + s4 * ty) / s5
    return dth0, dth1, 1.0, dth3, tz + c5 * dth6, s4 * tx - c4 * ty, dth6


_Point = tuple[float, float, list[float], _Angles]
"""A point of the fast path's J2 search: (cost [rad^2], J2 [rad], q (7,) within the limits
[rad], its slopes dq/dJ2 (7,) along the branch, :func:`_joint_slopes`)."""


def _newton_step(
    p: _Point, other: _Point | None, qc: list[float], w: list[float]
) -> tuple[float, float]:
    """A Newton step for the distance f = sum w_j (q_j - qc_j)^2 along a branch from the point p.

    f'(p) is exact (the slopes at p); f''/2 = sum w_j (q_j'^2 + (q_j - qc_j) q_j'') takes q_j''
    at p from the cubic Hermite interpolant of the joint path through p and other (values and
    slopes at both, so q_j'' is accurate to the square of their spacing), or drops that term
    (Gauss-Newton: the joint paths taken as their tangents) when there is no other point yet.
    Returns the step's J2 [rad] (NaN when the model is not convex) and h = f''/2 [1].
    """
    # Unrolled over the 7 joints (the inner loop of the search: an index loop costs twice as
    # much); the sums run in joint order, as a loop's would.
    _, a, (q0, q1, q2, q3, q4, q5, q6), (m0, m1, m2, m3, m4, m5, m6) = p
    c0, c1, c2, c3, c4, c5, c6 = qc
    w0, w1, w2, w3, w4, w5, w6 = w
    r0, r1, r2, r3, r4, r5, r6 = q0 - c0, q1 - c1, q2 - c2, q3 - c3, q4 - c4, q5 - c5, q6 - c6
    if other is None:
        g = (
            w0 * m0 * r0 + w1 * m1 * r1 + w2 * m2 * r2 + w3 * m3 * r3
            + w4 * m4 * r4 + w5 * m5 * r5 + w6 * m6 * r6
        )
        h = (
            w0 * m0 * m0 + w1 * m1 * m1 + w2 * m2 * m2 + w3 * m3 * m3
            + w4 * m4 * m4 + w5 * m5 * m5 + w6 * m6 * m6
        )
    else:
        _, b, (b0, b1, b2, b3, b4, b5, b6), (n0, n1, n2, n3, n4, n5, n6) = other
        ih = 1.0 / (b - a)
        t, u = 2.0 * ih, 3.0 * ih  # q_j''(a) = t (u (qb_j - qa_j) - 2 m_j - mb_j)
        g = (
            w0 * r0 * m0 + w1 * r1 * m1 + w2 * r2 * m2 + w3 * r3 * m3
            + w4 * r4 * m4 + w5 * r5 * m5 + w6 * r6 * m6
        )
        h = (
            w0 * (m0 * m0 + r0 * (t * (u * (b0 - q0) - 2.0 * m0 - n0)))
            + w1 * (m1 * m1 + r1 * (t * (u * (b1 - q1) - 2.0 * m1 - n1)))
            + w2 * (m2 * m2 + r2 * (t * (u * (b2 - q2) - 2.0 * m2 - n2)))
            + w3 * (m3 * m3 + r3 * (t * (u * (b3 - q3) - 2.0 * m3 - n3)))
            + w4 * (m4 * m4 + r4 * (t * (u * (b4 - q4) - 2.0 * m4 - n4)))
            + w5 * (m5 * m5 + r5 * (t * (u * (b5 - q5) - 2.0 * m5 - n5)))
            + w6 * (m6 * m6 + r6 * (t * (u * (b6 - q6) - 2.0 * m6 - n6)))
        )
    return (a - g / h if h > 0.0 else math.nan), h


def _branch_search(
    ctx: _Search, branch: _Branch, x0: float, f0: float, q0: list[float]
) -> _BranchMinimum | None:
    """The closest solution along one branch near J2 = x0, by Newton steps on the joint paths
    with their analytic slopes (:func:`_joint_slopes`).

    Starts from x0 [rad] (cost f0, solution q0) with a Gauss-Newton step, then Newton steps
    (:func:`_newton_step`) from the closest point so far, its second derivative from the
    cubic Hermite interpolants through it and the last other point (the Gauss-Newton step
    again where that model is not convex, next to a fold), until a step would gain
    less than FAST_FTOL (the slope is exact at the point, so the test needs no probe next to
    it): on the benchmark's targets 2.2 evaluations after x0, against 3.7 for the former
    search from two points by their values alone. Steps are clipped into the known
    within-limit J2 interval: the J2 limits, narrowed where a point broke another joint's
    limit and :func:`_limit_crossing` located the crossing (which then counts as a point), so
    a minimum on a joint limit is found as well: there the clipped step is 0, the exact slope
    pointing out of the interval. A step that lands beyond the branch's end (a fold) is
    halved, FAST_FOLD_HALVINGS times at most.
    Returns the closest point, or None when the minimum is not one this search can trust:
    the branch ends (a fold) at each halving, no model is convex, a step exceeds
    FAST_MAX_STEP or fails to get closer twice in a row, or FAST_ITERATIONS steps do not
    converge. The sweep handles those.
    """
    tgt, geo, lower, upper, qc, w, lo, hi = ctx
    lo2, hi2 = lower[2], upper[2]
    m0 = _self_motion(tgt, geo, q0)
    if m0 is None:
        return None
    best: _Point = (f0, x0, q0, m0)
    other: _Point | None = None
    seen_from = seen_to = x0
    misses = 0
    for n_points in range(1, FAST_ITERATIONS + 1):
        x_step, h = _newton_step(best, other, qc, w)
        if not h > 0.0 and other is not None:  # next to a fold: the Gauss-Newton step
            x_step, h = _newton_step(best, None, qc, w)
        if not h > 0.0:
            return None
        a = best[1]
        x = lo2 if x_step < lo2 else (hi2 if x_step > hi2 else x_step)
        step = abs(x - a)
        if h * step * step < FAST_FTOL:  # the predicted gain, or less
            return _record(_BranchMinimum, (
                best[0], a, best[2], h, n_points, lo2, hi2, seen_from, seen_to
            ))
        if step > FAST_MAX_STEP or (other is not None and x == other[1]):
            return None
        evaluated = _branch_point(tgt, geo, x, branch, True)
        if evaluated is None:
            for _ in range(FAST_FOLD_HALVINGS):
                x = 0.5 * (a + x)  # the branch ends (a fold) before x: step half as far
                evaluated = _branch_point(tgt, geo, x, branch, True)
                if evaluated is not None:
                    break
            if evaluated is None:
                return None
        q, m = evaluated
        if x < seen_from:
            seen_from = x
        elif x > seen_to:
            seen_to = x
        sol = _within_limits(q, lo, hi, qc, w)
        if sol is None:  # a joint leaves its limits: the crossing from the closest point bounds J2
            crossing = _limit_crossing(ctx, branch, a, x, q)
            if crossing is None or crossing[1] == a:
                return None
            f, x, q_in = crossing
            if x > a:
                hi2 = x
            else:
                lo2 = x
            m = _self_motion(tgt, geo, q_in)
        else:
            f, q_in = sol
        if m is None:
            return None
        point: _Point = (f, x, q_in, m)
        if f < best[0]:
            best, other, misses = point, best, 0
        else:
            other, misses = point, misses + 1
            if misses == 2:  # no progress
                return None
    return None


FAST_START_SAMPLES = 6
"""When the current J2 has no within-limit solution, the fast path starts instead at the
nearest of this many coarse-grid J2 samples around it (nearest first) that has one (6 of the
default grid's 3.6 deg steps: up to about 11 deg away)."""


def _nearest_feasible(
    grid: tuple[tuple[float, ...], tuple[_Sample, ...]],
    ctx: _Search,
    flip: bool,
    x0: float,
    elbows: tuple[float, ...] = _BOTH_ELBOWS,
) -> tuple[float, list[float], _Branch] | None:
    """The closest solution (:func:`_best_at`) at the coarse-grid J2 sample nearest to x0
    [rad] that has one within the limits, trying the FAST_START_SAMPLES samples nearest x0 in
    order of distance; None if none of them has one.

    Only the search's starting point: the answer's quality rests, as from the current J2, on
    the branch search and the certificate (:func:`_other_branch_closer`), which trusts the
    branch followed between the J2 values the search saw (FAST_TRUST). That trust is what a
    far start strains: with 12 samples (+-20 deg) the fast path answered farther than the
    sweep on 2 of 2000 benchmark targets, with 6 (+-11 deg) on none of those nor of 6000
    test-like ones (both arms, both profiles, 0.2-0.4 rad start noise).
    """
    q2s, samples = grid
    right = bisect.bisect_left(q2s, x0)
    left = right - 1
    for _ in range(FAST_START_SAMPLES):
        if left >= 0 and (right >= len(q2s) or x0 - q2s[left] <= q2s[right] - x0):
            i, left = left, left - 1
        elif right < len(q2s):
            i, right = right, right + 1
        else:
            return None
        found = _best_at(samples[i], ctx, flip, math.inf, elbows)
        if found is not None:
            return found
    return None


def _elbow_range(
    geo: _ArmGeometry, lo2: float, hi2: float
) -> tuple[float, float, float, float, float, float]:
    """The ranges over J2 in [lo2, hi2] [rad] (DH angle space) of the elbow equation's parts
    that do not depend on the target (module docstring, step 1): (cos th2 min, max [1], phase
    atan2(alpha, beta) min, max [rad], hypot(alpha, beta) min, max [m^2]), for
    :func:`_elbow_signs`. alpha = e3_alpha cos th2 - e3_alpha0 is monotone in cos th2, the
    phase in alpha (beta > 0), the hypotenuse least where alpha = 0."""
    th_lo, th_hi = lo2 + geo.offsets[2], hi2 + geo.offsets[2]
    c_ends = (math.cos(th_lo), math.cos(th_hi))
    c2_lo, c2_hi = min(c_ends), max(c_ends)
    if math.floor(th_hi / _TWO_PI) * _TWO_PI >= th_lo:  # holds a multiple of 2 pi
        c2_hi = 1.0
    if math.floor((th_hi - math.pi) / _TWO_PI) * _TWO_PI + math.pi >= th_lo:  # pi + 2 k pi
        c2_lo = -1.0
    al = sorted((geo.e3_alpha * c2_lo - geo.e3_alpha0, geo.e3_alpha * c2_hi - geo.e3_alpha0))
    beta = geo.e3_beta
    h_ends = (math.hypot(al[0], beta), math.hypot(al[1], beta))
    h_lo = beta if al[0] <= 0.0 <= al[1] else min(h_ends)
    return (
        c2_lo, c2_hi, math.atan2(al[0], beta), math.atan2(al[1], beta), h_lo, max(h_ends)
    )


_ELBOW_EPS = 1e-9
"""Widening [rad] of the J3 range of :func:`_elbow_signs`, for rounding."""
_ELBOW_CHOICES = {
    (True, True): _BOTH_ELBOWS, (True, False): (1.0,), (False, True): (-1.0,), (False, False): ()
}
"""The J3 arccos signs :func:`_elbow_signs` keeps, by whether (+1, -1) can be within the limits."""


def _elbow_signs(
    tgt: _Target, geo: _ArmGeometry, elbow: tuple[float, float, float, float, float, float],
    lo3: float, hi3: float,
) -> tuple[float, ...]:
    """The J3 arccos signs (of 1.0, -1.0) whose J3 solution can lie within [lo3, hi3] (the J3
    limits widened by _LIMIT_TOL [rad]) at some J2 of the profile's range: an interval bound
    over that whole range drops a sign (for the A2 arm, the -1 solution is outside the elbow's
    limits unless the elbow is almost straight).

    elbow: the profile's :func:`_elbow_range`. The right-hand side over the elbow's
    hypotenuse, x3 = (k3 - e3_gamma cos th2) / hypot(alpha, beta), ranges between the bounds
    of its numerator (linear in cos th2) over those of the hypotenuse, so each J3 solution
    th3 = phase +- arccos(x3) within a range of the phase plus or minus one of arccos(x3).
    """
    c2_lo, c2_hi, ph_lo, ph_hi, h_lo, h_hi = elbow
    e3g, off3 = geo.e3_gamma, geo.offsets[3]
    n_a, n_b = tgt.k3 - e3g * c2_lo, tgt.k3 - e3g * c2_hi
    n_lo, n_hi = (n_a, n_b) if n_a <= n_b else (n_b, n_a)
    x3_lo = n_lo / (h_hi if n_lo >= 0.0 else h_lo)
    x3_hi = n_hi / (h_lo if n_hi >= 0.0 else h_hi)
    if x3_hi < -1.0 or x3_lo > 1.0:  # the wrist centre is out of reach at every J2
        return ()
    acos_lo, acos_hi = math.acos(min(x3_hi, 1.0)), math.acos(max(x3_lo, -1.0))
    eps, tau = _ELBOW_EPS, _TWO_PI
    # Each sign's J3 over [v_lo, v_lo + (t_hi - t_lo)], wrapped: does it meet [lo3, hi3]?
    t_lo, t_hi = ph_lo + acos_lo, ph_hi + acos_hi  # sign +1
    v_lo = lo3 + (t_lo - off3 - eps - lo3) % tau
    plus = v_lo <= hi3 or v_lo + (t_hi - t_lo) + 2.0 * eps >= lo3 + tau
    t_lo, t_hi = ph_lo - acos_hi, ph_hi - acos_lo  # sign -1
    v_lo = lo3 + (t_lo - off3 - eps - lo3) % tau
    minus = v_lo <= hi3 or v_lo + (t_hi - t_lo) + 2.0 * eps >= lo3 + tau
    return _ELBOW_CHOICES[plus, minus]


class _Profile(NamedTuple):
    """Per-limit-profile constants of the fast path (DH angle space), built once per profile
    (:func:`_profile`); tuples, so that a cached profile cannot be changed by its users."""

    lower: tuple[float, ...]  # (7,) joint limits [rad]
    upper: tuple[float, ...]
    lo: tuple[float, ...]  # (7,) limits widened by _LIMIT_TOL, as _within_limits takes them
    hi: tuple[float, ...]
    flip: bool  # whether the flipped wrist can be within the limits (_needs_flip)
    grid: tuple[tuple[float, ...], tuple[_Sample, ...]]  # the coarse J2 grid (_grid_samples)
    elbow: tuple[float, float, float, float, float, float]  # _elbow_range of the J2 limits


_PROFILES: dict[tuple[object, ...], _Profile] = {}
"""Cache of :func:`_profile`, keyed by side, grid size and the limits' values (not by the
JointLimits object, whose arrays may change in place)."""
_PROFILES_MAX = 64


def _profile(side: Side, geo: _ArmGeometry, limits: JointLimits, free_samples: int) -> _Profile:
    """The :class:`_Profile` of the user-space limits (7,) [rad] for one side and coarse grid
    size, from the cache when the same values were seen before."""
    key = (side, free_samples, limits.lower.tobytes(), limits.upper.tobytes())
    prof = _PROFILES.get(key)
    if prof is None:
        dh = _dh_limits(limits, geo)
        lower, upper = tuple(dh.lower.tolist()), tuple(dh.upper.tolist())
        prof = _Profile(
            lower, upper,
            tuple(v - _LIMIT_TOL for v in lower), tuple(v + _LIMIT_TOL for v in upper),
            _needs_flip(dh), _grid_samples(side, lower[2], upper[2], free_samples),
            _elbow_range(geo, lower[2], upper[2]),
        )
        if len(_PROFILES) >= _PROFILES_MAX:
            _PROFILES.clear()
        _PROFILES[key] = prof
    return prof


class _FastSolution(NamedTuple):
    """An answer of :func:`_solve_fast` (DH angle space)."""

    cost: float  # weighted squared distance to the current joints [rad^2]
    q: list[float]  # (7,) joints [rad], within the limits
    position_error: float  # FK check [m]
    orientation_error: float  # FK check [rad]
    n_candidates: int  # within-limit solutions evaluated


def _solve_fast(
    tgt: _Target,
    geo: _ArmGeometry,
    rows: list[list[float]],
    prof: _Profile,
    qc: list[float],
    w: list[float],
    trust: float = FAST_TRUST,
) -> _FastSolution | None:
    """solve_arm's fast path, in plain float math: the thesis' ikfast-like iteration of the
    free angle J2, started at the current joints' J2 instead of swept over its range.

    1. The closest within-limit solution at J2 = the current J2 (clipped into its limits),
       all branches (:func:`_best_at`); if there is none, at the nearest coarse-grid J2 that
       has one (:func:`_nearest_feasible`, FAST_START_SAMPLES samples at most).
    2. The closest solution along its branch from there (:func:`_branch_search`, Newton
       steps with the joint paths' analytic slopes): a minimum inside the J2 interval the
       branch stays within the limits, or on its end (cost f*).
    3. The check that no grid candidate is closer (:func:`_other_branch_closer`): the other
       branches at every sample of the sweep's coarse J2 grid that could beat f*, and the
       branch followed beyond a joint limit the search met or, when that J2 window is wider
       than trust [rad] (a start far from the target), outside the J2 interval the search
       saw. Elsewhere the branch followed is trusted to have no other minimum, as it has for
       targets near the current posture (tests compare with the sweep).
    4. The FK check (POSITION_TOLERANCE, ORIENTATION_TOLERANCE).

    rows: the target pose as T.tolist(); prof: the limit profile's constants
    (:func:`_profile`, with the sweep's coarse grid); qc (7,) [rad], w (7,): DH angle space.
    Returns None when a step declines: solve_arm then runs the sweep.
    """
    lower, upper, flip, grid = prof.lower, prof.upper, prof.flip, prof.grid
    x0 = min(max(qc[2], lower[2]), upper[2])
    ctx = _record(_Search, (tgt, geo, lower, upper, qc, w, prof.lo, prof.hi))
    elbows = _elbow_signs(tgt, geo, prof.elbow, prof.lo[3], prof.hi[3])
    start = _best_at(_sample(x0, geo), ctx, flip, math.inf, elbows)
    if start is None:  # nothing within the limits at the current J2: the nearest grid J2
        start = _nearest_feasible(grid, ctx, flip, x0, elbows)
        if start is None:
            return None
        x0 = start[1][2]
    f0, q0, branch = start
    found = _branch_search(ctx, branch, x0, f0, q0)
    if found is None:
        return None
    f_best, q_best = found.cost, found.q
    # A grid sample of the branch so near the minimum that the search's tolerance cannot
    # tell them apart may be closer by up to FAST_FTOL: take it then (the sweep would).
    i = bisect.bisect_left(grid[0], found.q2)
    for g in grid[0][max(i - 1, 0) : i + 1]:
        if found.curvature * (g - found.q2) ** 2 < FAST_FTOL:
            sol = _branch_solution(tgt, geo, g, branch, ctx.lo, ctx.hi, qc, w)
            if sol is not None and sol[0] < f_best:
                f_best, q_best = sol
    # The branch followed is checked like the others where it may have another minimum:
    # beyond a joint limit the search met (it may come back within the limits there), and,
    # when the window of J2 that could hold a closer candidate is wider than trust, outside
    # the J2 interval the search saw.
    skip_from, skip_to = found.q2_from, found.q2_to
    if w[2] * trust * trust < f_best:
        skip_from, skip_to = max(skip_from, found.seen_from), min(skip_to, found.seen_to)
    if _other_branch_closer(grid, ctx, flip, branch, f_best, skip_from, skip_to, elbows):
        return None
    dp, dr = _fk_error(q_best, geo, rows)
    if dp <= POSITION_TOLERANCE and dr <= ORIENTATION_TOLERANCE:
        return _record(_FastSolution, (f_best, q_best, dp, dr, found.n_points))
    return None


def _fk_error(
    q: list[float], geo: _ArmGeometry, rows: list[list[float]]
) -> tuple[float, float]:
    """:func:`pose_error` of FK(q) against the pose rows (T.tolist()), in plain float math.

    q: (7,) DH-space joint angles [rad]. A modified-DH row Rx(alpha) Tx(a) Rz(th) Tz(d) with
    alpha = +-90 deg (sa = sin alpha = +-1, cos alpha = 0; :func:`_geometry` checks) maps the
    frame's axes (X, Y, Z) and origin p to (ct X + sa st Z, sa ct Z - st X, -sa Y) and
    p + a X - sa d Y. Unrolled over the A2 table's 8 rows, skipping the lengths that
    :func:`_geometry` checks are zero (only d0, a2, d2, a3, d4 and d_tool are not; row 4 has
    alpha = -90 deg, the others +90 deg; the tool row is fixed with no offset).
    Returns (position error [m], orientation error [rad]).
    """
    off0, off1, off2, off3, off4, off5, off6 = geo.offsets
    q0, q1, q2, q3, q4, q5, q6 = q
    # rows 0 and 1 (from the identity; row 1 has a = d = 0): p = -d0 Y; after row 0
    # X, Y, Z = (c0, 0, s0), (-s0, 0, c0), (0, -1, 0), after row 1 (multiplied out, the zeros
    # dropped) the three below
    c0, s0 = math.cos(off0 + q0), math.sin(off0 + q0)
    ct, st = math.cos(off1 + q1), math.sin(off1 + q1)
    p0, p1, p2 = 0.0, -geo.d0, 0.0
    x0, x1, x2 = ct * c0, -st, ct * s0
    y0, y1, y2 = -st * c0, -ct, -st * s0
    z0, z1, z2 = s0, 0.0, -c0
    # row 2 (a2, d2, alpha = 90 deg)
    a, d = geo.a2, geo.d2
    p0, p1, p2 = p0 + a * x0 - d * y0, p1 + a * x1 - d * y1, p2 + a * x2 - d * y2
    ct, st = math.cos(off2 + q2), math.sin(off2 + q2)
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = (
        ct * x0 + st * z0, ct * x1 + st * z1, ct * x2 + st * z2,
        ct * z0 - st * x0, ct * z1 - st * x1, ct * z2 - st * x2,
        -y0, -y1, -y2,
    )
    # row 3 (a3, d = 0, alpha = 90 deg)
    a = geo.a3
    p0, p1, p2 = p0 + a * x0, p1 + a * x1, p2 + a * x2
    ct, st = math.cos(off3 + q3), math.sin(off3 + q3)
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = (
        ct * x0 + st * z0, ct * x1 + st * z1, ct * x2 + st * z2,
        ct * z0 - st * x0, ct * z1 - st * x1, ct * z2 - st * x2,
        -y0, -y1, -y2,
    )
    # row 4 (a = 0, d4, alpha = -90 deg): p + d4 Y; X, Y, Z = ct X - st Z, -ct Z - st X, Y
    d = geo.d4
    p0, p1, p2 = p0 + d * y0, p1 + d * y1, p2 + d * y2
    ct, st = math.cos(off4 + q4), math.sin(off4 + q4)
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = (
        ct * x0 - st * z0, ct * x1 - st * z1, ct * x2 - st * z2,
        -ct * z0 - st * x0, -ct * z1 - st * x1, -ct * z2 - st * x2,
        y0, y1, y2,
    )
    # rows 5 and 6 (a = d = 0, alpha = 90 deg): the wrist centre stays put
    ct, st = math.cos(off5 + q5), math.sin(off5 + q5)
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = (
        ct * x0 + st * z0, ct * x1 + st * z1, ct * x2 + st * z2,
        ct * z0 - st * x0, ct * z1 - st * x1, ct * z2 - st * x2,
        -y0, -y1, -y2,
    )
    ct, st = math.cos(off6 + q6), math.sin(off6 + q6)
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = (
        ct * x0 + st * z0, ct * x1 + st * z1, ct * x2 + st * z2,
        ct * z0 - st * x0, ct * z1 - st * x1, ct * z2 - st * x2,
        -y0, -y1, -y2,
    )
    # row 7, the tool (d_tool, alpha = 90 deg, th = 0): p - d_tool Y; X, Y, Z = X, Z, -Y
    d = geo.d_tool
    p0, p1, p2 = p0 - d * y0, p1 - d * y1, p2 - d * y2
    (t00, t01, t02, t03), (t10, t11, t12, t13), (t20, t21, t22, t23) = rows[:3]
    e0, e1, e2 = p0 - t03, p1 - t13, p2 - t23
    dp = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    # |R_fk - R|_F^2 (tool X, Y, Z = X, Z, -Y of frame 6); products, not ** 2 (a pow call)
    x0, x1, x2 = x0 - t00, x1 - t10, x2 - t20
    z0, z1, z2 = z0 - t01, z1 - t11, z2 - t21
    y0, y1, y2 = y0 + t02, y1 + t12, y2 + t22
    e = (
        x0 * x0 + x1 * x1 + x2 * x2
        + z0 * z0 + z1 * z1 + z2 * z2
        + y0 * y0 + y1 * y1 + y2 * y2
    )
    return dp, 2.0 * math.asin(min(1.0, math.sqrt(e / 8.0)))


def solve_arm(
    T_armbase_tool: ArrayLike,
    q_current: ArrayLike,
    limits: JointLimits | None = None,
    side: Side = "right",
    free_samples: int = DEFAULT_FREE_SAMPLES,
    free_angle: float | None = None,
    weights: ArrayLike | None = None,
) -> IKSolution:
    """Analytic IK of one arm, J2 free (thesis 2.2.2, the ikfast-style solver).

    T_armbase_tool: (4, 4) target tool pose in the arm's base (upright chest) frame [m].
    q_current: (7,) current joints [rad]; the solution closest to it is returned.
    limits: joint-limit profile (default: ``arm_limits()``, the calibrated one).
    free_samples: coarse J2 grid size over the J2 range (the current J2 is added to it).
    free_angle: if given, J2 is held at this value [rad] instead of swept.
    weights: (7,) weights of the joint distance sqrt(sum w (q - q_current)^2) (default ones).

    First the fast path (:func:`_solve_fast`): J2 from the current J2 (or the nearest coarse-grid
    J2 with a within-limit solution) along the closest branch there, accepted when no other
    branch has a closer candidate on the coarse grid. Else the
    sweep of the coarse grid; when it finds no solution, fine grids around the candidates that
    miss the limits by the least, then one FALLBACK_FACTOR times finer uniform grid, are tried
    (narrow feasible J2 windows). The answer is never farther from q_current than any
    within-limit candidate of the coarse grid (the sweep's 1-D search only accepts
    improvements), except that the fast path trusts the branch it follows to have a single
    minimum within FAST_TRUST of the current J2 outside what its search saw (tests compare
    the two paths; a counter-example, a second minimum on the same branch, turns up in about
    one in several thousand random targets near the current posture).

    Raises IKInfeasible when no solution within the limits exists, saying whether the position
    is out of reach or which joint limits cut every solution.
    """
    side = _check_side(side)
    geo = _geometry(side)
    limits = arm_limits() if limits is None else limits
    T, rows = _pose_rows(T_armbase_tool)
    qc = np.asarray(q_current, dtype=float)
    qc_list = qc.tolist() if qc.shape == (7,) else []
    # (a sum of floats is finite only if every term is: one call instead of seven)
    if not qc_list or not (math.isfinite(sum(qc_list)) or all(map(math.isfinite, qc_list))):
        raise ConfigError(f"q_current must be 7 finite angles [rad], got {qc!r}")
    if weights is None:
        w, w_list = _ONES7, _ONES7_LIST
    else:
        w = np.asarray(weights, dtype=float)
        if w.shape != (7,) or not np.all(w >= 0):
            raise ConfigError("weights must be 7 non-negative numbers")
        w_list = w.tolist()
    if free_samples < 2:
        raise ConfigError(f"free_samples must be at least 2, got {free_samples}")
    tgt = _target_rows(rows, geo)
    if free_angle is not None:
        lo2, hi2 = float(limits.lower[2]), float(limits.upper[2])
        if not lo2 - _LIMIT_TOL <= free_angle <= hi2 + _LIMIT_TOL:
            raise IKInfeasible(
                f"fixed J2 = {math.degrees(free_angle):.1f} deg is outside its limits "
                f"[{math.degrees(lo2):.1f}, {math.degrees(hi2):.1f}] deg"
            )
    user_limits = limits
    if geo.mirrored:  # solve in DH angle space (sign * q), map the answer back
        qc = geo.signs * qc
        qc_list = qc.tolist()
        free_angle = None if free_angle is None else float(geo.signs[2] * free_angle)

    if free_angle is None:
        # Fast path: the free-angle iteration from the current J2, in plain float math.
        # Uneven weights (a joint weighted 0) can flatten the distance along a branch into
        # several minima: then the fast path trusts its search nowhere beyond what it saw.
        trust = FAST_TRUST if weights is None else 0.0
        prof = _profile(side, geo, user_limits, free_samples)
        fast = _solve_fast(tgt, geo, rows, prof, qc_list, w_list, trust)
        if fast is not None:
            q = np.array(fast.q)
            if geo.mirrored:
                q *= geo.signs
            return IKSolution(
                q, fast.position_error, fast.orientation_error, math.sqrt(fast.cost),
                fast.q[2] * geo.signs_list[2], fast.n_candidates,
            )

    limits = _dh_limits(limits, geo)  # the sweep, in DH angle space too
    bounds = _bounds(limits, qc, w)
    lo2, hi2 = float(limits.lower[2]), float(limits.upper[2])
    if free_angle is not None:
        qw, cost = _sweep(tgt, geo, np.array([float(free_angle)]), bounds)
        n_found = int(np.isfinite(cost).sum())
    else:
        # The numpy sweep, when the scan found nothing: the coarse grid over the J2 range plus
        # the current J2, then the fallbacks for narrow feasible J2 windows.
        grid = np.empty(free_samples + 1)
        grid[:-1] = lo2 + (hi2 - lo2) * _unit_grid(free_samples)
        grid[-1] = min(max(float(qc[2]), lo2), hi2)
        qw, cost = _sweep(tgt, geo, grid, bounds)
        n_uniform = free_samples
        if not cost.min() < math.inf:  # a narrow feasible window: look near the misses
            step = (hi2 - lo2) / (free_samples - 1)
            grid = _near_miss_grid(qw, bounds, step, lo2, hi2)
            n_uniform = 0  # no uniform-grid neighbours: the 1-D search brackets by +-1 sample
            if grid.size:
                qw, cost = _sweep(tgt, geo, grid, bounds)
        if not cost.min() < math.inf:
            n = free_samples * FALLBACK_FACTOR
            grid = lo2 + (hi2 - lo2) * _unit_grid(n)
            n_uniform = n
            qw, cost = _sweep(tgt, geo, grid, bounds)
        n_found = int(np.count_nonzero(cost < math.inf))
        refined = _refine(tgt, geo, cost, grid, n_uniform, limits, qc, w)
        if refined is not None:
            q = np.array(refined[1])
            dp, dr = pose_error(_fk_one(q, geo), T)
            if dp <= POSITION_TOLERANCE and dr <= ORIENTATION_TOLERANCE:
                if geo.mirrored:
                    q *= geo.signs
                return IKSolution(q, dp, dr, math.sqrt(refined[0]), float(q[2]), n_found)

    best = _verified_best(qw, cost, T, geo)
    if best is None:
        fixed = None if free_angle is None else float(geo.signs[2] * free_angle)
        raise IKInfeasible(_diagnose(tgt, geo, T, user_limits, side, fixed))
    i, dp, dr = best
    q = qw[:, i] * geo.signs
    return IKSolution(
        q=q,
        position_error=dp,
        orientation_error=dr,
        distance=math.sqrt(float(cost[i])),
        free_angle=float(q[2]),
        n_candidates=n_found,
    )


def _diagnose(
    tgt: _Target,
    geo: _ArmGeometry,
    T: FloatArray,
    limits: JointLimits,
    side: Side,
    free_angle: float | None,
) -> str:
    """Why no solution exists: out of reach, or which joint limits cut the candidates.

    limits and free_angle in user joint space (as solve_arm takes them).
    """
    r = math.sqrt(tgt.t_sq)
    j2 = "its range" if free_angle is None else f"{math.degrees(free_angle):.1f} deg"
    limits = _dh_limits(limits, geo)
    if free_angle is not None:
        free_angle = float(geo.signs[2] * free_angle)
    p = T[:3, 3]
    where = f"{side} arm, tool at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m in the arm base frame"
    if free_angle is None:
        grid = np.linspace(limits.lower[2], limits.upper[2], 4 * DEFAULT_FREE_SAMPLES)
    else:
        grid = np.array([float(free_angle)])
    q = _candidates(tgt, geo, grid, _needs_flip(limits)).reshape(7, -1).T
    q = q[~np.isnan(q).any(axis=1)]
    if q.shape[0] == 0:
        return (
            f"no IK solution ({where}): the wrist centre is {r:.3f} m from the shoulder, the "
            f"arm reaches {geo.r_min:.3f} to {geo.r_max:.3f} m (and J2 at "
            f"{j2} "
            "cannot place it); move the target or the torso (solve_with_torso)"
        )
    lo = limits.lower - _LIMIT_TOL
    qw = lo + np.mod(q - lo, _TWO_PI)
    over = qw > limits.upper + _LIMIT_TOL
    counts = over.sum(axis=0)
    worst = [f"J{j} ({counts[j]} of {q.shape[0]})" for j in np.argsort(-counts) if counts[j]]
    if not worst:
        return (
            f"no IK solution ({where}): every within-limit candidate failed the FK check "
            "(numerically singular configuration)"
        )
    return (
        f"no IK solution within the joint limits ({where}, wrist centre {r:.3f} m from the "
        f"shoulder): the position is reachable but candidates violate {', '.join(worst)}; "
        "change the target orientation or use the torso (solve_with_torso)"
    )


# --------------------------------------------------------------------------------------------
# torso search


TORSO_YAW_STEP = math.radians(10.0)
"""Torso yaw grid step [rad] of the search (10 deg)."""
TORSO_PITCH_STEP = math.radians(4.0)
"""Torso pitch grid step [rad] of the search (4 deg; the pitch range is 34 deg)."""
TORSO_BISECTIONS = 6
"""Bisection steps between the current torso pose and the first feasible grid pose."""


def solve_with_torso(
    T_world_tool: ArrayLike,
    q_torso_current: ArrayLike,
    q_arm_current: ArrayLike,
    limits: JointLimits | None = None,
    torso_lims: JointLimits | None = None,
    side: Side = "right",
    free_samples: int = DEFAULT_FREE_SAMPLES,
    weights: ArrayLike | None = None,
    torso_weights: ArrayLike = (1.0, 1.0),
    yaw_step: float = TORSO_YAW_STEP,
    pitch_step: float = TORSO_PITCH_STEP,
) -> WholeBodyIKSolution:
    """IK of torso and arm: the arm alone first, then the smallest torso motion that reaches.

    Thesis 2.2.2: "the torso would bend and rotate around to reach the desired position if the
    object is not reachable at the current state".

    T_world_tool: (4, 4) target tool pose in the world (floor) frame [m].
    q_torso_current: (2,) torso yaw, pitch [rad]; q_arm_current: (7,) [rad].
    torso_lims: torso limits (default ``torso_limits()``); torso_weights: (2,) weights of the
    torso-motion distance. The search tries torso grid poses (yaw_step, pitch_step [rad]) in
    order of torso motion, skipping those whose wrist centre is out of the arm's reach, then
    bisects between the current pose and the first feasible one to shorten the motion.
    """
    side = _check_side(side)
    geo = _geometry(side)
    T_w = _as_pose(T_world_tool)
    qt0 = np.asarray(q_torso_current, dtype=float)
    if qt0.shape != (2,) or not np.all(np.isfinite(qt0)):
        raise ConfigError(f"q_torso_current must be 2 finite angles [rad], got {qt0!r}")
    tl = torso_limits() if torso_lims is None else torso_lims
    tw = np.asarray(torso_weights, dtype=float)
    if yaw_step <= 0 or pitch_step <= 0:
        raise ConfigError("yaw_step and pitch_step must be positive [rad]")

    def attempt(qt: FloatArray) -> IKSolution | None:
        T_a = np.linalg.solve(fk_chest_batch(qt)[0], T_w)
        try:
            return solve_arm(T_a, q_arm_current, limits, side, free_samples, weights=weights)
        except IKInfeasible:
            return None

    def motion(qt: FloatArray) -> float:
        d = qt - qt0
        return float(math.sqrt(float(tw @ (d * d))))

    def result(qt: FloatArray, sol: IKSolution) -> WholeBodyIKSolution:
        return WholeBodyIKSolution(qt.copy(), sol.q, sol, motion(qt))

    qt_start = tl.clip(qt0)
    first_error = ""
    try:
        T_a = np.linalg.solve(fk_chest_batch(qt_start)[0], T_w)
        sol = solve_arm(T_a, q_arm_current, limits, side, free_samples, weights=weights)
        return result(qt_start, sol)
    except IKInfeasible as exc:
        first_error = str(exc)

    # Torso grid, filtered by the wrist centre's distance from the shoulder.
    n_yaw = int(round((tl.upper[0] - tl.lower[0]) / yaw_step)) + 1
    n_pitch = int(round((tl.upper[1] - tl.lower[1]) / pitch_step)) + 1
    yaws = np.linspace(tl.lower[0], tl.upper[0], max(n_yaw, 2))
    pitches = np.linspace(tl.lower[1], tl.upper[1], max(n_pitch, 2))
    grid = np.stack(np.meshgrid(yaws, pitches, indexing="ij"), axis=-1).reshape(-1, 2)
    T_wa = fk_chest_batch(grid)  # (K, 4, 4)
    p_wc = T_w[:3, 3] - geo.d_tool * T_w[:3, 2]
    shoulder = T_wa[:, :3, 3] + T_wa[:, :3, 1] * (-geo.d0)  # S = (0, -d0, 0) in the arm base
    r = np.linalg.norm(p_wc - shoulder, axis=1)
    margin = 1e-3
    reachable = (r >= geo.r_min - margin) & (r <= geo.r_max + margin)
    d = grid - qt_start
    order = np.argsort((d * d) @ tw)
    found: tuple[FloatArray, IKSolution] | None = None
    for k in order:
        if not reachable[k]:
            continue
        sol = attempt(grid[k])
        if sol is not None:
            found = (grid[k], sol)
            break
    if found is None:
        raise IKInfeasible(
            f"no torso yaw/pitch within the limits lets the {side} arm reach the target "
            f"(tool at {np.round(T_w[:3, 3], 3).tolist()} m in the world); the arm alone: "
            f"{first_error}"
        )
    # Shorten the motion: bisect on the segment from the current torso pose to the found one.
    end, (qt_best, sol_best) = found[0], found
    lo_s, hi_s = 0.0, 1.0
    for _ in range(TORSO_BISECTIONS):
        s = 0.5 * (lo_s + hi_s)
        qt = qt_start + s * (end - qt_start)
        sol = attempt(qt)
        if sol is None:
            lo_s = s
        else:
            hi_s, qt_best, sol_best = s, qt, sol
    return result(qt_best, sol_best)
