"""The benchmark's objects as MuJoCo bodies, geoms and joints, and the world box of compiled geoms.

An articulated link is placed at its *initial* joint value and that value is the joint's
`ref`, so a MuJoCo reset (qpos0) starts the lid or drawer where the task put it.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from nesycr.env.geometry import quat_of, yaw_matrix
from nesycr.env.interfaces import ObjectKind, SceneObject
from nesycr.env.objects import Link, Placed, link_frames
from nesycr.env.variation import NO_SCALES, PhysicsScales

ROLLING_FRICTION = (1.0, 0.005, 0.02)
"""Round fruits get rolling resistance (and condim 6): with MuJoCo's default (condim 3) a sphere
resting on the closed lid, which sags a few milliradians, rolls off by itself within two seconds."""

DEFAULT_FRICTION = (1.0, 0.005, 0.0001)
"""MuJoCo's default geom friction: sliding, torsional, rolling."""


def _contact(link: Link, scale: float) -> dict[str, object]:
    """The contact settings of a link's geoms, its sliding friction scaled by `scale` (1: unchanged)."""
    if link.kind is ObjectKind.FRUIT:
        return {"condim": 6, "friction": [ROLLING_FRICTION[0] * scale, *ROLLING_FRICTION[1:]]}
    if scale == 1.0:
        return {}
    return {"friction": [DEFAULT_FRICTION[0] * scale, *DEFAULT_FRICTION[1:]]}


GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
}


def add_to_spec(spec: mujoco.MjSpec, placed: Placed, physics: PhysicsScales = NO_SCALES) -> tuple[SceneObject, ...]:
    """Add the placed tree to the spec's world body; one SceneObject per link, parent first.

    `physics` scales each free link's density (so its mass) and sliding friction.
    """
    root = placed.root
    frames = {
        link.name: (o, r)
        for link, o, r in link_frames(
            root, np.asarray(placed.pos, dtype=float), yaw_matrix(placed.yaw), placed, None
        )
    }
    out: list[SceneObject] = []

    def add(
        link: Link, parent: mujoco.MjsBody, parent_o: np.ndarray, parent_r: np.ndarray, joint_name: str | None
    ) -> None:
        o, r = frames[link.name]
        local_pos = parent_r.T @ (o - parent_o)
        local_rot = parent_r.T @ r
        body = parent.add_body(name=link.name, pos=local_pos.tolist(), quat=list(quat_of(local_rot)))
        if link is root and placed.free:
            body.add_freejoint(name=f"{link.name}/free")
        own_joint = joint_name
        if link.joint is not None:
            j = link.joint
            value = placed.joint_value(j)
            jtype = mujoco.mjtJoint.mjJNT_HINGE if j.kind == "hinge" else mujoco.mjtJoint.mjJNT_SLIDE
            body.add_joint(
                name=j.name,
                type=jtype,
                axis=list(j.axis),
                range=list(j.range),
                damping=j.damping,
                ref=value,
                limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            )
            own_joint = j.name
        names = []
        for i, part in enumerate(link.parts):
            gname = f"{link.name}/{i}"
            body.add_geom(
                name=gname,
                type=GEOM_TYPES[part.shape],
                size=[*part.size, 0, 0][:3],
                pos=list(part.pos),
                rgba=list(part.rgba),
                density=link.density * physics.mass.get(link.name, 1.0),
                **_contact(link, physics.friction.get(link.name, 1.0)),
            )
            names.append(gname)
        out.append(
            SceneObject(link.name, link.kind, link.name, tuple(names), own_joint, placed.group, link.colour)
        )
        for child in link.children:
            add(child, body, o, r, own_joint)

    add(root, spec.worldbody, np.zeros(3), np.eye(3), None)
    return tuple(out)


class GeomBox:
    """World AABB of a set of compiled geoms, from their local boxes; round geoms get their exact extent.

    What does not move (local boxes, which geoms are round) is read once: the success checks ask
    for a box at nearly every physics step.
    """

    def __init__(self, model: mujoco.MjModel, geoms: np.ndarray) -> None:
        self._geoms = geoms
        local = model.geom_aabb[geoms]
        self._centre = local[:, None, :3].copy()
        self._half = local[:, None, 3:].copy()
        kinds, sizes = model.geom_type[geoms], model.geom_size[geoms]
        # A turned sphere's rotated local box would grow up to sqrt(3) times: its radius is exact.
        self._spheres = np.flatnonzero(kinds == mujoco.mjtGeom.mjGEOM_SPHERE)
        self._radii = sizes[self._spheres, :1].copy()
        self._ellipsoids = np.flatnonzero(kinds == mujoco.mjtGeom.mjGEOM_ELLIPSOID)
        self._axes_squared = (sizes[self._ellipsoids] ** 2)[:, None, :]

    def __call__(self, data: mujoco.MjData) -> np.ndarray:
        rot = data.geom_xmat[self._geoms].reshape(-1, 3, 3)
        centre = data.geom_xpos[self._geoms] + (rot * self._centre).sum(axis=2)
        half = (np.abs(rot) * self._half).sum(axis=2)
        if self._spheres.size:
            half[self._spheres] = self._radii
        if self._ellipsoids.size:
            half[self._ellipsoids] = np.sqrt((rot[self._ellipsoids] ** 2 * self._axes_squared).sum(axis=2))
        return np.array([(centre - half).min(axis=0), (centre + half).max(axis=0)])


FURNITURE_CONTYPE = 4
"""Fixed and articulated objects (boxes, trays, board, lid, drawers, handles) get this contact bit:
free objects and the table still touch them, the robot does not. Lids and drawers move through
their handles (the world's handle drag), and without a collision-aware planner a hand brushing
a cabinet would only block motions."""


def set_furniture_contacts(model: mujoco.MjModel, objects: Sequence[SceneObject]) -> None:
    """Give every colliding geom of a fixed or articulated object the furniture contact class."""
    for obj in objects:
        if obj.kind.movable or obj.kind is ObjectKind.FLOOR:
            continue
        for geom in obj.geoms:
            g = model.geom(geom).id
            if model.geom_contype[g] or model.geom_conaffinity[g]:
                model.geom_contype[g] = FURNITURE_CONTYPE
                model.geom_conaffinity[g] = 1


def weld_frame(data: mujoco.MjData, tool_body: int, body: int) -> tuple[np.ndarray, np.ndarray]:
    """The weld's anchor (in the tool frame) and relative orientation that hold `body` where it is now.

    The weld point is the object's origin, so a small orientation error turns the object about
    itself instead of swinging it about the hand.
    """
    tool_inverse = np.empty(4)
    mujoco.mju_negQuat(tool_inverse, data.xquat[tool_body])
    anchor = np.empty(3)
    mujoco.mju_rotVecQuat(anchor, data.xpos[body] - data.xpos[tool_body], tool_inverse)
    inverse = np.empty(4)
    mujoco.mju_negQuat(inverse, data.xquat[body])
    rel_quat = np.empty(4)
    mujoco.mju_mulQuat(rel_quat, inverse, data.xquat[tool_body])
    return anchor, rel_quat
