"""The simulated workspace: the Meka at its table, with catalog objects, stepped by MuJoCo.

:class:`World` loads ``scene_tabletop.xml`` (which includes ``meka.xml``), adds catalog
objects as free bodies at any pose, and moves objects along scripted trajectories (the
tracking experiment, thesis 3.4.6). It knows the model's indices (which qpos/dof/actuator
belongs to which joint) so that the rest of cograsp never indexes MuJoCo arrays by hand.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from cograsp.errors import ConfigError, UnknownName
from cograsp.grasping.catalog import ObjectSpec, Part, get_object
from cograsp.robot.kinematics import ARM_JOINTS, Side
from cograsp.robot.model_builder import (
    GEOM_GROUPS,
    HAND_MODELS,
    MODEL_DIR,
    TENDON_RATIO,
    meka_xml_path,
)

__all__ = [
    "SCENES",
    "ObjectMotion",
    "ObjectPlacement",
    "World",
    "WorldConfig",
    "default_hand_model",
    "part_volume",
    "scene_path",
]

FloatArray = NDArray[np.float64]

SCENES = {"tabletop": MODEL_DIR / "scene_tabletop.xml", "robot": MODEL_DIR / "meka.xml"}
"""The scenes with the default (stiff) hand; :func:`scene_path` gives another hand's."""
HAND_ENV = "COGRASP_HAND"
"""Environment variable naming the hand model (HAND_MODELS) a WorldConfig takes by default:
``COGRASP_HAND=h2_compliant cograsp reproduce table-3.5`` runs an experiment with the
compliant hand without changing its code; unset, the stiff hand of the archived results."""


def default_hand_model() -> str:
    """The hand model named by COGRASP_HAND, else "stiff"."""
    import os

    return os.environ.get(HAND_ENV, "") or "stiff"


def scene_path(scene: str, hand: str = "stiff") -> Path:
    """The MJCF file of ``scene`` (SCENES) with hand model ``hand`` (HAND_MODELS)."""
    if scene not in SCENES:
        raise UnknownName("scene", scene, list(SCENES))
    return meka_xml_path(hand, scene)

TABLE_TOP_Z = 0.70  # m, scene_tabletop.xml
HAND_ACTUATORS = ("j0", "j1", "j2", "j3", "j4")

ObjectMotion = Callable[[float], tuple[FloatArray, FloatArray]]

"""A scripted object trajectory: t [s] -> (pos (3,) [m], quat_wxyz (4,)) in the world frame."""

WAKE_SPEED_M_S = 1e-3
"""Downward speed [m/s] given to an object to wake it from MuJoCo's island sleeping (its
scripted motion starts or ends, or the person lets go of it): a velocity written into a
sleeping tree is what wakes it (MuJoCo has no wake call; writing ``tree_asleep`` does not)."""


@dataclass(frozen=True)
class ObjectPlacement:
    """A catalog object at a pose on (or above) the table: position of its footprint centre
    [m, world frame] and yaw about the vertical [rad]. ``z=None`` puts it on the table top."""

    name: str
    x: float
    y: float
    yaw: float = 0.0
    z: float | None = None
    label: str | None = None  # body name suffix; defaults to the object name
    held: bool = False
    """Held still in the air by a person (a hand-over, thesis 3.4.4 and Fig. A.3) until
    :meth:`World.release_object`: a soft weld to an invisible mocap body at the placement."""

    @property
    def body_name(self) -> str:
        return f"obj_{self.label or self.name}"

    @property
    def holder_name(self) -> str:
        """The mocap body (the person's grip) of a held object."""
        return f"person_{self.label or self.name}"


@dataclass(frozen=True)
class WorldConfig:
    """What to load: a scene name from SCENES, the objects, the physics timestep [s], the
    hand model (HAND_MODELS; default from COGRASP_HAND, else the stiff hand)."""

    scene: str = "tabletop"
    objects: tuple[ObjectPlacement, ...] = ()
    timestep: float = 0.002
    hand: str = field(default_factory=default_hand_model)

    def __post_init__(self) -> None:
        if self.scene not in SCENES:
            raise UnknownName("scene", self.scene, list(SCENES))
        if self.hand not in HAND_MODELS:
            raise UnknownName(f"hand model (WorldConfig.hand or ${HAND_ENV})", self.hand,
                              HAND_MODELS)
        if not (1e-4 <= self.timestep <= 0.01):
            raise ConfigError(f"timestep must be in [1e-4, 0.01] s, got {self.timestep}")
        labels = [o.body_name for o in self.objects]
        if len(set(labels)) != len(labels):
            raise ConfigError(f"object labels must be unique, got {labels}")


@dataclass(frozen=True)
class ArmIndex:
    """Model indices of one arm and its hand."""

    qpos: NDArray[np.int64]  # (7,) arm joint qpos addresses
    dof: NDArray[np.int64]  # (7,) arm joint dof addresses
    actuators: NDArray[np.int64]  # (7,) arm motor ids
    hand_actuators: NDArray[np.int64]  # (5,) J0..J4
    hand_dofs: tuple[NDArray[np.int64], ...]  # per hand actuator: the dofs it moves
    hand_body_ids: frozenset[int]  # hand and finger bodies
    arm_body_ids: frozenset[int]  # arm link bodies
    tool_site: int
    ir_sites: tuple[int, ...]  # right hand only: sensors 1, 2, 3


def _quat_yaw(yaw: float) -> FloatArray:
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


_GEOM_TYPE = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
}


def part_volume(part: Part) -> float:
    """Volume [m^3] of one catalog part (a mesh part: its solid's, :class:`MeshGeometry`)."""
    if part.mesh is not None:
        return part.mesh.volume
    return _part_volume(part.kind, part.size)


def _part_volume(kind: str, size: Sequence[float]) -> float:
    if kind == "box":
        return 8 * size[0] * size[1] * size[2]
    if kind == "cylinder":
        return np.pi * size[0] ** 2 * 2 * size[1]
    if kind == "sphere":
        return 4 / 3 * np.pi * size[0] ** 3
    if kind == "capsule":
        return np.pi * size[0] ** 2 * 2 * size[1] + 4 / 3 * np.pi * size[0] ** 3
    return 4 / 3 * np.pi * size[0] * size[1] * size[2]


HOLD_SOLREF = (0.05, 1.0)
"""solref (time constant [s], damping ratio) of a person's grip on a handed-over object: a
critically damped spring that settles in ~0.1-0.2 s, compliant enough that closing fingers can
shift the object by a few millimetres as they would shift an object held in a relaxed human
grip (design choice; MuJoCo scales the stiffness with the object's mass)."""


def _add_object(spec: mujoco.MjSpec, obj: ObjectSpec, place: ObjectPlacement) -> None:
    z = TABLE_TOP_Z if place.z is None else place.z
    pos, quat = [place.x, place.y, z + 0.0005], _quat_yaw(place.yaw)
    body = spec.worldbody.add_body(name=place.body_name, pos=pos, quat=quat)
    if place.held:
        spec.worldbody.add_body(name=place.holder_name, pos=pos, quat=quat, mocap=True)
        spec.add_equality(
            name=place.holder_name, type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
            name1=place.holder_name, name2=place.body_name,
            # anchor (3), relative pos (3) and quat (4) of the object in the grip, torque scale
            data=[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0], solref=list(HOLD_SOLREF),
        )
    body.add_freejoint(name=f"{place.body_name}_joint")
    volumes = [part_volume(p) for p in obj.parts]
    total = sum(volumes)
    group = GEOM_GROUPS["object"] if obj.ir_visible else GEOM_GROUPS["ir_invisible"]
    for i, (part, vol) in enumerate(zip(obj.parts, volumes, strict=True)):
        if part.mesh is not None:
            _add_mesh_part(spec, body, f"{place.body_name}_g{i}", obj, part, obj.mass * vol / total,
                           group)
            continue
        size = list(part.size) + [0.0] * (3 - len(part.size))
        body.add_geom(
            name=f"{place.body_name}_g{i}",
            type=_GEOM_TYPE[part.kind],
            size=size,
            pos=list(part.pos),
            quat=list(part.quat_wxyz),
            mass=obj.mass * vol / total,
            rgba=list(obj.rgba),
            group=group,
            contype=1,
            conaffinity=3,
            condim=4,
            friction=[obj.friction, 0.01, 0.001],
        )


def _add_mesh_part(spec: mujoco.MjSpec, body: mujoco.MjsBody, name: str, obj: ObjectSpec,
                   part: Part, mass: float, group: int) -> None:
    """A mesh part: its triangles as a visual geom in the object's group (what the cameras and
    the IR rays see; no contacts, no mass), its convex pieces as colliding geoms in group
    ``collision`` (never rendered, never seen by the rays), sharing the part's mass by volume.
    The meshes are assets of the in-memory spec: nothing is written to disk."""
    mesh = part.mesh
    assert mesh is not None
    pose = {"pos": list(part.pos), "quat": list(part.quat_wxyz)}
    spec.add_mesh(name=f"{name}_visual", uservert=mesh.vertices.ravel().tolist(),
                  userface=mesh.faces.ravel().tolist(),
                  inertia=mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL)  # any mesh, even open
    body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{name}_visual",
                  group=group, contype=0, conaffinity=0, density=0.0, rgba=list(obj.rgba), **pose)
    volumes = [max(_hull_volume(v, f), 1e-12) for v, f in mesh.hulls]
    for k, ((v, f), vol) in enumerate(zip(mesh.hulls, volumes, strict=True)):
        spec.add_mesh(name=f"{name}_hull{k}", uservert=v.ravel().tolist(),
                      userface=f.ravel().tolist())
        body.add_geom(
            name=f"{name}_hull{k}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{name}_hull{k}",
            group=GEOM_GROUPS["collision"], mass=mass * vol / sum(volumes),
            rgba=[0.5, 0.5, 0.5, 0.0], contype=1, conaffinity=3, condim=4,
            friction=[obj.friction, 0.01, 0.001], **pose,
        )


def _hull_volume(vertices: FloatArray, faces: NDArray[np.int64]) -> float:
    """Volume [m^3] of a closed triangle mesh (the divergence theorem)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return float(abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0)


class World:
    """A compiled scene with objects, its data, and the indices of the robot's parts."""

    def __init__(self, config: WorldConfig | None = None) -> None:
        self.config = config or WorldConfig()
        spec = mujoco.MjSpec.from_file(str(scene_path(self.config.scene, self.config.hand)))
        spec.option.timestep = self.config.timestep
        self.objects: dict[str, ObjectSpec] = {}
        for place in self.config.objects:
            obj = get_object(place.name)
            _add_object(spec, obj, place)
            self.objects[place.body_name] = obj
        self.model: mujoco.MjModel = spec.compile()
        self.data = mujoco.MjData(self.model)
        self._motions: dict[str, ObjectMotion] = {}
        self._sleep_policy: dict[str, int] = {}  # of objects under a scripted motion
        self.arms = {side: self._arm_index(side) for side in ("right", "left")}
        m = self.model
        self.torso_qpos = np.array([m.jnt_qposadr[m.joint(f"torso_j{i}").id] for i in range(3)])
        self.torso_dof = np.array([m.jnt_dofadr[m.joint(f"torso_j{i}").id] for i in range(3)])
        self.torso_actuators = np.array([m.actuator(f"torso_j{i}").id for i in range(2)])
        self.robot_body_ids = frozenset(
            b
            for b in range(m.nbody)
            if m.body(b).name
            and not m.body(b).name.startswith(("obj_", "person_"))
            and b != 0
            and m.body(b).name not in ("table", "kinect_post")
        )
        table = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table_top")
        self.table_geom = int(table)  # -1 in scenes without a table
        self._obj_body = {name: m.body(name).id for name in self.objects}
        self._obj_qpos = {name: m.jnt_qposadr[m.joint(f"{name}_joint").id] for name in self.objects}
        self._obj_dof = {name: m.jnt_dofadr[m.joint(f"{name}_joint").id] for name in self.objects}
        # Equality id of each held object's grip (ObjectPlacement.held).
        self._grip = {p.body_name: m.equality(p.holder_name).id
                      for p in self.config.objects if p.held}
        for body_name, eq in self._grip.items():
            # The person holds the object about its centre of mass (known once compiled): the
            # weld's point there (anchor, and the same offset in the relative pose, so the
            # object stays where it was placed). Gripped at its base, the origin, a tall light
            # object crept over under its own weight: the 18 cm cutter 21 deg in 3 s with
            # nothing touching it (round 6); about its COM gravity gives the grip no torque.
            com = m.body_ipos[self._obj_body[body_name]]
            m.eq_data[eq][0:3] = com
            m.eq_data[eq][3:6] = com
        self.reset()

    # --- structure -------------------------------------------------------------------------
    def _arm_index(self, side: Side) -> ArmIndex:
        m = self.model
        joints = [m.joint(f"{side}_arm_{j}") for j in ARM_JOINTS]
        hand_act = [m.actuator(f"{side}_hand_{a}") for a in HAND_ACTUATORS]
        dofs: list[NDArray[np.int64]] = []
        for act in hand_act:
            if act.trntype[0] == mujoco.mjtTrn.mjTRN_JOINT:
                dofs.append(np.array([m.jnt_dofadr[act.trnid[0]]]))
            else:
                t = act.trnid[0]
                adr, num = m.tendon_adr[t], m.tendon_num[t]
                dofs.append(np.array([m.jnt_dofadr[m.wrap_objid[adr + k]] for k in range(num)]))
        hand_root = m.body(f"{side}_hand").id
        hand_bodies = {b for b in range(m.nbody) if self._descends(b, hand_root)}
        link0 = m.body(f"{side}_arm_link0").id
        arm_bodies = {b for b in range(m.nbody) if self._descends(b, link0)} - hand_bodies
        ir = tuple(m.site(f"right_ir{k}").id for k in (1, 2, 3)) if side == "right" else ()
        return ArmIndex(
            qpos=np.array([m.jnt_qposadr[j.id] for j in joints]),
            dof=np.array([m.jnt_dofadr[j.id] for j in joints]),
            actuators=np.array([m.actuator(f"{side}_arm_{j}").id for j in ARM_JOINTS]),
            hand_actuators=np.array([a.id for a in hand_act]),
            hand_dofs=tuple(dofs),
            hand_body_ids=frozenset(hand_bodies),
            arm_body_ids=frozenset(arm_bodies),
            tool_site=m.site(f"{side}_tool").id,
            ir_sites=ir,
        )

    def _descends(self, body: int, root: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = int(self.model.body_parentid[body])
        return False

    # --- state ----------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, keyframe: str = "home") -> None:
        """Reset to a keyframe; objects go back to their configured placements."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        key = m.key(keyframe).id
        nq_robot = len(m.key_qpos[key]) - 7 * len(self.objects)
        d.qpos[:nq_robot] = m.key_qpos[key][:nq_robot]
        for place in self.config.objects:
            a = self._obj_qpos[place.body_name]
            z = TABLE_TOP_Z if place.z is None else place.z
            d.qpos[a : a + 3] = (place.x, place.y, z + 0.0005)
            d.qpos[a + 3 : a + 7] = _quat_yaw(place.yaw)
        mujoco.mj_forward(m, d)

    def release_object(self, body_name: str) -> None:
        """The person lets go of a held object (:attr:`ObjectPlacement.held`); no-op if free."""
        self._check_object(body_name)
        if body_name in self._grip and self.data.eq_active[self._grip[body_name]]:
            self.data.eq_active[self._grip[body_name]] = 0
            # A held object at rest falls asleep; turning the grip off does not wake it, and
            # a sleeping object would stay in the air (issue 17).
            self._wake(body_name)

    def _wake(self, body_name: str) -> None:
        """Wake an object from island sleeping with a 1 mm/s downward nudge."""
        self.data.qvel[self._obj_dof[body_name] + 2] -= WAKE_SPEED_M_S

    def object_held(self, body_name: str) -> bool:
        """Whether a person still holds the object."""
        self._check_object(body_name)
        return body_name in self._grip and bool(self.data.eq_active[self._grip[body_name]])

    def set_object_motion(self, body_name: str, motion: ObjectMotion | None) -> None:
        """Move an object kinematically along ``motion`` (None: let physics move it).

        A scripted object never sleeps: MuJoCo's island sleeping puts a body resting before
        its motion starts (or held still) to sleep, and a sleeping body whose pose is written
        from outside takes part in no contact. On release the body gets its sleep policy back
        and a 1 mm/s nudge that wakes it.
        """
        self._check_object(body_name)
        m = self.model
        tree = int(m.body_treeid[self._obj_body[body_name]])
        if motion is None:
            if self._motions.pop(body_name, None) is not None:
                m.tree_sleep_policy[tree] = self._sleep_policy.pop(body_name)
                self._wake(body_name)
        else:
            if body_name not in self._motions:
                self._sleep_policy[body_name] = int(m.tree_sleep_policy[tree])
                m.tree_sleep_policy[tree] = int(mujoco.mjtSleepPolicy.mjSLEEP_NEVER)
                self._wake(body_name)
            self._motions[body_name] = motion

    def step(self, n: int = 1) -> None:
        """Advance n physics steps, applying scripted object motions before each."""
        m, d = self.model, self.data
        if not self._motions:
            mujoco.mj_step(m, d, max(n, 0))  # MuJoCo's own loop of n steps
            return
        for _ in range(n):
            for name, motion in self._motions.items():
                t = d.time + m.opt.timestep
                pos, quat = motion(t)
                pos0, _ = motion(d.time)
                a, v = self._obj_qpos[name], self._obj_dof[name]
                d.qpos[a : a + 3] = pos
                d.qpos[a + 3 : a + 7] = quat
                d.qvel[v : v + 3] = (np.asarray(pos) - pos0) / m.opt.timestep
                d.qvel[v + 3 : v + 6] = 0.0
            mujoco.mj_step(m, d)

    def _check_object(self, body_name: str) -> None:
        if body_name not in self._obj_body:
            raise UnknownName("object in this world", body_name, list(self._obj_body))

    def object_pose(self, body_name: str) -> tuple[FloatArray, FloatArray]:
        """(pos (3,) [m], quat_wxyz (4,)) of an object's frame in the world."""
        self._check_object(body_name)
        b = self._obj_body[body_name]
        return self.data.xpos[b].copy(), self.data.xquat[b].copy()

    def object_tilt(self, body_name: str) -> float:
        """Angle [rad] between the object's z axis and the vertical."""
        self._check_object(body_name)
        zaxis = self.data.xmat[self._obj_body[body_name]].reshape(3, 3)[:, 2]
        return float(np.arccos(np.clip(zaxis[2], -1.0, 1.0)))

    def object_up(self, body_name: str) -> FloatArray:
        """The world's vertical (3,) in the object's frame (unchanged by a turn about the
        vertical; (0, 0, 1) for an upright object)."""
        self._check_object(body_name)
        return self.data.xmat[self._obj_body[body_name]].reshape(3, 3)[2, :].copy()

    def tool_pose(self, side: Side = "right") -> FloatArray:
        """T_world_tool (4, 4) from MuJoCo."""
        s = self.arms[side].tool_site
        T = np.eye(4)
        T[:3, :3] = self.data.site_xmat[s].reshape(3, 3)
        T[:3, 3] = self.data.site_xpos[s]
        return T

    # --- contacts -------------------------------------------------------------------------
    def contacts(self) -> list[tuple[int, int, float]]:
        """Active contacts as (body1, body2, normal force [N])."""
        m, d = self.model, self.data
        out = []
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            mujoco.mj_contactForce(m, d, i, f6)
            out.append((int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2]), float(f6[0])))
        return out

    def hand_object_force(self, side: Side, body_name: str) -> float:
        """Total normal force [N] between the hand (palm and fingers) and an object."""
        self._check_object(body_name)
        ob = self._obj_body[body_name]
        hand = self.arms[side].hand_body_ids
        return sum(
            f
            for b1, b2, f in self.contacts()
            if (b1 == ob and b2 in hand) or (b2 == ob and b1 in hand)
        )

    def hand_contact_count(self, side: Side, body_name: str) -> int:
        """Number of distinct hand bodies touching the object."""
        ob = self._obj_body[body_name]
        hand = self.arms[side].hand_body_ids
        touching = {b2 if b1 == ob else b1 for b1, b2, _ in self.contacts() if ob in (b1, b2)}
        return len(touching & hand)

    def hand_contact_bodies(self, side: Side, body_name: str) -> frozenset[str]:
        """Names of the hand bodies touching the object (palm, phalanges, thumb)."""
        ob = self._obj_body[body_name]
        hand = self.arms[side].hand_body_ids
        touching = {b2 if b1 == ob else b1 for b1, b2, _ in self.contacts() if ob in (b1, b2)}
        return frozenset(self.model.body(b).name for b in touching & hand)

    def robot_table_force(self) -> float:
        """Normal force [N] between any robot body and the table (0 without a table)."""
        if self.table_geom < 0:
            return 0.0
        table = int(self.model.geom_bodyid[self.table_geom])
        robot = self.robot_body_ids
        return sum(
            f
            for b1, b2, f in self.contacts()
            if (b1 == table and b2 in robot) or (b2 == table and b1 in robot)
        )

    # --- IR rays (thesis 2.3.1) --------------------------------------------------------------
    def ir_distances(self) -> FloatArray:
        """True distances [m] along the three IR sensors' axes to IR-visible geometry, -1 if none.

        Only geom groups 0 (world) and 1 (objects) are seen: not the robot, not transparent
        objects (group 4).
        """
        m, d = self.model, self.data
        out = np.empty(3)
        groups = np.zeros(6, dtype=np.uint8)
        groups[GEOM_GROUPS["world"]] = groups[GEOM_GROUPS["object"]] = 1
        gid = np.zeros(1, dtype=np.int32)
        for k, s in enumerate(self.arms["right"].ir_sites):
            out[k] = mujoco.mj_ray(
                m, d, d.site_xpos[s], d.site_xmat[s].reshape(3, 3)[:, 2].copy(), groups, 1, -1, gid
            )
        return out

    # --- robot state helpers ------------------------------------------------------------------
    def hand_actuator_state(self, side: Side) -> tuple[FloatArray, FloatArray]:
        """Positions and velocities of the five hand actuators (joint or tendon units)."""
        ids = self.arms[side].hand_actuators
        return self.data.actuator_length[ids].copy(), self.data.actuator_velocity[ids].copy()

    def hand_gravity(self, side: Side) -> FloatArray:
        """Per hand actuator, the least-squares actuator force that cancels the bias forces."""
        b = self.data.qfrc_bias
        out = np.empty(5)
        for k, dofs in enumerate(self.arms[side].hand_dofs):
            coef = 1.0 if k == 0 else TENDON_RATIO
            out[k] = float(np.sum(b[dofs])) * coef / (coef * coef * len(dofs))
        return out


def object_placement_on_slot(
    name: str, slot: str = "slot_right", yaw: float = 0.0
) -> ObjectPlacement:
    """An object on one of the scene's named table slots."""
    slots = {"slot_right": (0.45, -0.18), "slot_center": (0.50, 0.0), "slot_left": (0.45, 0.18)}
    if slot not in slots:
        raise UnknownName("table slot", slot, list(slots))
    x, y = slots[slot]
    return ObjectPlacement(name, x, y, yaw)
