"""The PyBullet world: one private DIRECT client holding the Panda, the obstacles and the objects.

A :class:`World` owns its physics client (never PyBullet's global default one), so several worlds can
live side by side. It tracks bodies by name, poses the arm with one ``resetJointStatesMultiDof`` call,
and carries a grasped object rigidly with the hand. Which contacts do not count is the world's
allowed-collision matrix (:mod:`tamp_cli.world.acm`); Bullet's filters follow it (:mod:`.filters`); the
checker lives in :mod:`.collision`.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from types import TracebackType
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pybullet
import pybullet_data

from tamp_cli.errors import InputError, UnknownNameError, did_you_mean
from tamp_cli.geometry import Primitive, Quat, Vec3, WorldSpec
from tamp_cli.world import pb, robot
from tamp_cli.world.acm import FLOOR_NAME as FLOOR_NAME
from tamp_cli.world.acm import AllowedCollisionMatrix
from tamp_cli.world.bodies import create_body
from tamp_cli.world.filters import CollisionFilters

if TYPE_CHECKING:
    from tamp_cli.scenario.model import Scenario

log = logging.getLogger(__name__)

#: The floor (:data:`FLOOR_NAME`) is a 20 m x 20 m slab under z = 0 rather than an infinite plane, whose
#: bounding box would overlap every link and cost a narrow-phase test per link and state.
_FLOOR_HALF_EXTENTS = (10.0, 10.0, 0.05)


class Attachment(NamedTuple):
    """A grasped object or tool, rigidly fixed to the hand.

    Attributes:
        name: the object's name.
        body: its PyBullet body id.
        position_in_hand_m / quat_in_hand_xyzw: the object's frame in the ``panda_hand`` frame.
    """

    name: str
    body: int
    position_in_hand_m: Vec3
    quat_in_hand_xyzw: Quat


class WorldState(NamedTuple):
    """What :meth:`World.snapshot` records: the arm [rad], each finger [m], the grasp (object, its pose in
    the hand frame) and the pose of every movable body that is not held [m]."""

    q: tuple[float, ...]
    fingers_m: float
    grasp: tuple[str, Vec3, Quat] | None
    poses: dict[str, tuple[Vec3, Quat]]


class Transaction:
    """A :meth:`World.preserved` block: the state it restores unless :meth:`keep` is called."""

    def __init__(self, state: WorldState) -> None:
        self.state = state
        self.kept = False

    def keep(self) -> None:
        """Keep the world as the block leaves it."""
        self.kept = True


class World:
    """The Panda and its surroundings in a private PyBullet DIRECT client.

    Use as a context manager, or call :meth:`close`. All poses are in the world frame [m].

    Attributes:
        spec: what the world was built from.
        client: the PyBullet physics client id; pass it as ``physicsClientId`` to every call.
        robot: the Panda's body id.
        lower / upper: inclusive arm joint bounds [rad], shape (7,).
        arm_joint_indices: PyBullet indices of the 7 arm joints.
        hand_link / ee_link: link indices of ``panda_hand`` and ``panda_grasptarget``.
        self_pairs: robot link-name pairs checked for self-collision.
        acm: the allowed-collision matrix (which contacts do not count).
        filters: the collision filter state (which pairs Bullet computes).
    """

    def __init__(self, spec: WorldSpec, *, merge_static: bool = True) -> None:
        """Build the world. ``merge_static`` joins the static parts of one owner into one body."""
        self.spec = spec
        self.client: int = pybullet.connect(pybullet.DIRECT)
        self._closed = False
        try:
            self._build(spec, merge_static)
        except BaseException:
            pybullet.disconnect(physicsClientId=self.client)
            self._closed = True
            raise

    @classmethod
    def from_spec(cls, spec: WorldSpec, *, merge_static: bool = True) -> World:
        """A world built from a :class:`~tamp_cli.geometry.WorldSpec`."""
        return cls(spec, merge_static=merge_static)

    @classmethod
    def from_scenario(cls, scenario: Scenario, *, merge_static: bool = True) -> World:
        """A world built from a validated scenario (see :func:`.scene.scenario_to_world_spec`)."""
        from tamp_cli.world.scene import scenario_to_world_spec

        world = cls(scenario_to_world_spec(scenario), merge_static=merge_static)
        world.set_joints(np.asarray(scenario.robot.home_joints_rad, dtype=float))
        return world

    # ----------------------------------------------------------------------------------------- build
    def _build(self, spec: WorldSpec, merge_static: bool) -> None:
        c = self.client
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        self.robot: int = pybullet.loadURDF(
            robot.PANDA_URDF,
            spec.base_position_m,
            spec.base_quat_xyzw,
            useFixedBase=True,
            flags=pybullet.URDF_USE_SELF_COLLISION,
            physicsClientId=c,
        )
        self.joint_infos = robot.read_joints(self.robot, c)
        by_name = {j.name: j for j in self.joint_infos}
        self.arm_joint_indices: tuple[int, ...] = tuple(by_name[n].joint_index for n in robot.ARM_JOINT_NAMES)
        self.finger_joint_indices: tuple[int, ...] = tuple(by_name[n].joint_index for n in robot.FINGER_JOINT_NAMES)
        self.link_index: dict[str, int] = {j.link_name: j.joint_index for j in self.joint_infos}
        self.link_index[robot.BASE_LINK_NAME] = pb.BASE_LINK
        self.link_names: dict[int, str] = {i: n for n, i in self.link_index.items()}
        self.hand_link = self.link_index[robot.HAND_LINK_NAME]
        self.ee_link = self.link_index[robot.EE_LINK_NAME]
        self.gripper_links: tuple[int, ...] = tuple(self.link_index[n] for n in robot.GRIPPER_LINK_NAMES)
        self.geometric_links: tuple[int, ...] = tuple(
            i for i in sorted(self.link_names) if pybullet.getCollisionShapeData(self.robot, i, physicsClientId=c)
        )
        names = [self.link_names[i] for i in self.geometric_links]
        allowed = {frozenset(p) for p in spec.allowed_pairs}
        self.self_pairs: tuple[tuple[str, str], ...] = tuple(
            p for p in robot.self_collision_pairs(self.joint_infos, names) if frozenset(p) not in allowed
        )
        self.lower, self.upper = robot.arm_bounds(spec.joint4_upper_rad)
        if not 0.0 <= spec.finger_opening_m <= robot.FINGER_MAX_M:
            raise InputError(
                f"`finger_opening_m` must be within [0, {robot.FINGER_MAX_M}] m; got {spec.finger_opening_m}"
            )
        self.finger_opening_m = spec.finger_opening_m
        for j in self.finger_joint_indices:
            pybullet.resetJointState(self.robot, j, spec.finger_opening_m, physicsClientId=c)
        self._q: list[float] = list(robot.HOME_Q)
        self._bodies: dict[str, int] = {}
        self._names: dict[int, str] = {self.robot: "robot"}
        self._inertial: dict[int, tuple[Vec3, Quat]] = {}  # base inertial frame in the body frame
        self.movable: set[str] = set()
        if spec.floor:
            shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=_FLOOR_HALF_EXTENTS, physicsClientId=c)
            floor = pybullet.createMultiBody(
                0, shape, basePosition=(0.0, 0.0, -_FLOOR_HALF_EXTENTS[2]), physicsClientId=c
            )
            self._register(FLOOR_NAME, floor)
        groups: dict[str, list[Primitive]] = {}
        for prim in spec.bodies:
            owner = prim.name.split("/", 1)[0] if merge_static and not prim.movable else prim.name
            groups.setdefault(owner, []).append(prim)
        for owner, parts in groups.items():
            self._register(owner, create_body(parts, c))
            if parts[0].movable:
                self.movable.add(owner)
        for body in (self.robot, *self._bodies.values()):
            # Sleeping bodies are skipped by Bullet's contact pass; a world must never doze off.
            pybullet.changeDynamics(
                body, pb.BASE_LINK, activationState=pybullet.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=c
            )
        self.attached: Attachment | None = None
        #: Incremented whenever an obstacle moves, appears, or is attached/detached.
        self.env_version = 0
        self.acm = AllowedCollisionMatrix(self, on_change=self._acm_changed)
        self.filters = CollisionFilters(self)
        self.set_joints(self._q)

    def _acm_changed(self) -> None:
        if hasattr(self, "filters"):  # not while the ACM is built, before the filters exist
            self.filters.refresh()

    def _register(self, name: str, body: int) -> None:
        if name in self._bodies or name in self.link_index or name == "robot":
            raise InputError(f"body name {name!r} is used twice in the world (or names a robot link)")
        self._bodies[name] = body
        self._names[body] = name
        info = pybullet.getDynamicsInfo(body, pb.BASE_LINK, physicsClientId=self.client)
        offset = (tuple(info[pb.DYNAMICS_LOCAL_INERTIAL_POSITION]), tuple(info[pb.DYNAMICS_LOCAL_INERTIAL_ORIENTATION]))
        if offset != ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)):
            self._inertial[body] = offset

    # ----------------------------------------------------------------------------------- lifecycle
    def close(self) -> None:
        """Disconnect the physics client; further calls on this world fail."""
        if not self._closed:
            pybullet.disconnect(physicsClientId=self.client)
            self._closed = True

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has run."""
        return self._closed

    def __enter__(self) -> World:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    # --------------------------------------------------------------------------------------- names
    @property
    def body_names(self) -> tuple[str, ...]:
        """Names of every body except the robot, in creation order."""
        return tuple(self._bodies)

    def body_id(self, name: str) -> int:
        """The body id of ``name``; raises :class:`UnknownNameError` listing the valid names."""
        try:
            return self._bodies[name]
        except KeyError:
            raise UnknownNameError(f"unknown body {name!r}; {did_you_mean(name, list(self._bodies))}") from None

    def name_of(self, body: int, link: int = pb.BASE_LINK) -> str:
        """Readable name of a body, or of the robot's link ``link``."""
        if body == self.robot:
            return self.link_names.get(link, f"robot_link{link}")
        return self._names.get(body, f"body{body}")

    def environment_bodies(self) -> tuple[int, ...]:
        """Ids of every obstacle: all bodies but the robot and the attached object."""
        held = self.attached.body if self.attached else None
        return tuple(b for b in self._bodies.values() if b != held)

    # --------------------------------------------------------------------------------------- joints
    def set_joints(self, q: np.ndarray | Sequence[float]) -> None:
        """Pose the arm at ``q`` [rad] (7,) in one call and carry the attached object along."""
        values = q.tolist() if isinstance(q, np.ndarray) else list(q)
        if len(values) != 7:
            raise ValueError(f"`q` must hold the 7 arm joints; got {len(values)} values")
        pybullet.resetJointStatesMultiDof(
            self.robot, self.arm_joint_indices, targetValues=[[v] for v in values], physicsClientId=self.client
        )
        self._q = values
        if self.attached is not None:
            self._carry(self.attached)

    def joints(self) -> np.ndarray:
        """The arm configuration last set [rad], shape (7,) (a new array)."""
        return np.array(self._q)

    def set_fingers(self, opening_m: float) -> None:
        """Set both finger joints to ``opening_m`` [m] (not clamped to the URDF's 0.04 m)."""
        if not 0.0 <= opening_m <= robot.FINGER_MAX_M:
            raise InputError(f"finger opening must be within [0, {robot.FINGER_MAX_M}] m; got {opening_m}")
        for j in self.finger_joint_indices:
            pybullet.resetJointState(self.robot, j, opening_m, physicsClientId=self.client)
        self.finger_opening_m = opening_m

    def link_pose(self, link: int) -> tuple[Vec3, Quat]:
        """World pose of a robot link's URDF frame at the current joints."""
        state = pybullet.getLinkState(self.robot, link, computeForwardKinematics=1, physicsClientId=self.client)
        return tuple(state[pb.LINK_FRAME_POSITION]), tuple(state[pb.LINK_FRAME_ORIENTATION])

    # -------------------------------------------------------------------------------------- objects
    def object_pose(self, name: str) -> tuple[Vec3, Quat]:
        """Pose of a body's frame: the centre for boxes and cylinders, the URDF frame for URDFs.

        (PyBullet's ``getBasePositionAndOrientation`` gives the base's *inertial* frame; for a URDF
        whose inertial origin is offset the two differ, so the offset is removed here.)
        """
        body = self.body_id(name)
        pos, quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=self.client)
        offset = self._inertial.get(body)
        if offset is not None:
            pos, quat = pybullet.multiplyTransforms(pos, quat, *pybullet.invertTransform(*offset))
        return tuple(pos), tuple(quat)

    def set_object_pose(self, name: str, position_m: Vec3, quat_xyzw: Quat) -> None:
        """Move a body's frame (as :meth:`object_pose` reports it); not the attached one."""
        body = self.body_id(name)
        if self.attached is not None and self.attached.body == body:
            raise InputError(f"{name!r} is attached to the hand; detach it before moving it")
        offset = self._inertial.get(body)
        if offset is not None:
            position_m, quat_xyzw = pybullet.multiplyTransforms(position_m, quat_xyzw, *offset)
        pybullet.resetBasePositionAndOrientation(body, position_m, quat_xyzw, physicsClientId=self.client)
        self.env_version += 1

    def obstacles_changed(self) -> None:
        """Tell checkers that bodies were moved by raw PyBullet calls (e.g. physics stepping)."""
        self.env_version += 1

    def attach(self, object_name: str, at_q: np.ndarray | Sequence[float] | None = None) -> Attachment:
        """Grasp ``object_name``: from now on it moves rigidly with the hand and counts as robot.

        Args:
            object_name: a movable body.
            at_q: arm configuration at the grasp [rad]; the current one when None. The object keeps
                its current world pose relative to the hand at this configuration.
        """
        if self.attached is not None:
            raise InputError(f"the hand already holds {self.attached.name!r}; detach it first")
        body = self.body_id(object_name)
        if object_name not in self.movable:
            raise InputError(f"{object_name!r} is static; {did_you_mean(object_name, sorted(self.movable))}")
        if at_q is not None:
            self.set_joints(np.asarray(at_q, dtype=float))
        hand_pos, hand_quat = self.link_pose(self.hand_link)
        obj_pos, obj_quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=self.client)
        inv_pos, inv_quat = pybullet.invertTransform(hand_pos, hand_quat)
        rel_pos, rel_quat = pybullet.multiplyTransforms(inv_pos, inv_quat, obj_pos, obj_quat)
        self.attached = Attachment(object_name, body, tuple(rel_pos), tuple(rel_quat))
        self.env_version += 1
        self.acm.changed()
        log.debug("attached %s at hand offset %s", object_name, rel_pos)
        return self.attached

    def detach(self) -> str | None:
        """Release the attached object where it is now; returns its name (None if nothing was held)."""
        if self.attached is None:
            return None
        name = self.attached.name
        self.attached = None
        self.env_version += 1
        self.acm.changed()
        return name

    def _carry(self, att: Attachment) -> None:
        # resetJointStatesMultiDof already updated the link transforms: no computeForwardKinematics.
        state = pybullet.getLinkState(self.robot, self.hand_link, physicsClientId=self.client)
        pos, quat = pybullet.multiplyTransforms(
            state[pb.LINK_FRAME_POSITION],
            state[pb.LINK_FRAME_ORIENTATION],
            att.position_in_hand_m,
            att.quat_in_hand_xyzw,
        )
        pybullet.resetBasePositionAndOrientation(att.body, pos, quat, physicsClientId=self.client)

    # --------------------------------------------------------------------------------- transactions
    def snapshot(self) -> WorldState:
        """The arm, the fingers, the grasp and every movable body's pose, to restore with :meth:`restore`."""
        att = self.attached
        grasp = (att.name, att.position_in_hand_m, att.quat_in_hand_xyzw) if att is not None else None
        poses = {n: self.object_pose(n) for n in sorted(self.movable) if att is None or n != att.name}
        return WorldState(tuple(self._q), self.finger_opening_m, grasp, poses)

    def restore(self, state: WorldState) -> None:
        """Put the world back into ``state`` (see :meth:`snapshot`)."""
        self.detach()
        for name, (pos, quat) in state.poses.items():
            self.set_object_pose(name, pos, quat)
        self.set_fingers(state.fingers_m)
        self.set_joints(list(state.q))
        if state.grasp is not None:
            name, rel_pos, rel_quat = state.grasp
            body = self.body_id(name)
            self.attached = Attachment(name, body, rel_pos, rel_quat)
            self._carry(self.attached)
            self.env_version += 1
            self.acm.changed()

    @contextmanager
    def preserved(self) -> Iterator[Transaction]:
        """A transaction: inside, edit the world freely; unless :meth:`Transaction.keep` was called, the
        world is restored on leaving (also on an exception), so a failed attempt cannot leave it changed.

        >>> with world.preserved() as tx:        # doctest: +SKIP
        ...     motion = plan_the_pick()          # moves the arm, attaches the object
        ...     if motion.ok:
        ...         tx.keep()                     # the planning world now holds the object
        """
        tx = Transaction(self.snapshot())
        try:
            yield tx
        finally:
            if not tx.kept:
                self.restore(tx.state)

    # -------------------------------------------------------------------------------------- physics
    @contextmanager
    def physics_mode(self) -> Iterator[World]:
        """Let every pair collide (as real bodies do) while stepping physics; restore checking after.

        Inside, call ``pybullet.setGravity`` and ``stepSimulation`` with ``physicsClientId=world.client``.
        The attached object is *not* carried by physics: hold it with a constraint or the fingers.
        """
        self.filters.set_physics(True)
        try:
            yield self
        finally:
            self.filters.set_physics(False)
            self.env_version += 1
