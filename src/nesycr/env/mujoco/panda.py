"""The Franka Emika Panda built into a `mujoco.MjSpec` from its modified-DH table.

Two end effectors: the 9-DoF arm with the two-finger hand, and the 7-DoF arm with a
suction cup. Collision geometry is primitive (capsules along the links, boxes for hand and
fingertips, cylinders for the cup); robot geoms collide with the scene but not with each
other, which keeps contacts few and the simulation fast.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.robot.kinematics import (
    DH_TABLE,
    FINGERTIP_DEPTH,
    FLANGE_D,
    HAND_YAW,
    JOINT_LIMITS,
    dh_link_pose,
    tool_depth_from_flange,
)

PREFIX = "panda_"
KP = (4500.0, 4500.0, 3500.0, 3500.0, 2000.0, 2000.0, 2000.0, 100.0, 100.0)
KV = (450.0, 450.0, 350.0, 350.0, 200.0, 200.0, 200.0, 10.0, 10.0)
FORCE_LIMITS = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0, 100.0, 100.0)
FINGER_RANGE = (0.0, 0.04)
FINGER_BASE = 0.0584
"""Finger bodies start 0.0584 m beyond the flange, as on the real hand."""
ARMATURE = 0.5
"""Reflected rotor inertia per arm joint (kg m^2). With 0.1, the arm's lightest joint-space
modes (about 0.1 kg m^2: shoulder against upper arm when joint 2 is near 0, the wrist) chatter
between their force limits at the 4 ms step once a target runs ahead; 0.5 keeps them stable and
costs little, since the planned motions need a few N m to accelerate."""
ROBOT_CONTYPE = 2
ROBOT_CONAFFINITY = 1
"""Robot geoms touch scene geoms (contype 1) but never each other."""

_LINK_CAPSULES: tuple[tuple[tuple[tuple[float, float, float], tuple[float, float, float], float], ...], ...] = (
    # per link 1..7: (from, to, radius) in the link's own frame
    (((0.0, 0.0, -0.19), (0.0, 0.0, -0.02), 0.06),),
    (((0.0, 0.0, 0.0), (0.0, -0.2, 0.0), 0.06),),
    (((0.0, 0.0, -0.15), (0.0, 0.0, 0.0), 0.06), ((0.0, 0.0, 0.0), (0.0825, 0.0, 0.0), 0.055)),
    (((0.0, 0.0, 0.0), (-0.0825, 0.12, 0.0), 0.055),),
    (((0.0, 0.0, -0.26), (0.0, 0.0, -0.03), 0.05),),
    (((0.0, 0.0, 0.0), (0.088, 0.0, 0.0), 0.05),),
    (((0.0, 0.0, 0.0), (0.0, 0.0, 0.07), 0.045),),
)
_ROBOT_RGBA = (0.92, 0.92, 0.95, 1.0)
_DARK_RGBA = (0.25, 0.25, 0.28, 1.0)


@dataclass(frozen=True)
class RobotHandles:
    """Names of the robot's parts in the compiled model, for the world to look them up."""

    embodiment: Embodiment
    base_body: str
    link_bodies: tuple[str, ...]
    arm_joints: tuple[str, ...]
    arm_actuators: tuple[str, ...]
    finger_joints: tuple[str, ...]
    finger_actuators: tuple[str, ...]
    tool_body: str
    """The body an attached object is welded to: the hand, or the suction cup."""
    tool_site: str
    finger_pad_geoms: tuple[str, ...]
    """Left and right fingertip pads (gripper only): the in-hand test's segment ends."""

    @property
    def link7_body(self) -> str:
        return self.link_bodies[-1]

    @property
    def bodies(self) -> tuple[str, ...]:
        fingers = tuple(f"{PREFIX}{side}_finger" for side in ("left", "right")) if self.finger_joints else ()
        return (self.base_body, *self.link_bodies, self.tool_body, *fingers)


def robot_handles(embodiment: Embodiment) -> RobotHandles:
    """The names `add_panda` gives the parts of a robot with this end effector."""
    gripper = embodiment is Embodiment.GRIPPER
    return RobotHandles(
        embodiment=embodiment,
        base_body=f"{PREFIX}link0",
        link_bodies=tuple(f"{PREFIX}link{i}" for i in range(1, 8)),
        arm_joints=tuple(f"{PREFIX}joint{i}" for i in range(1, 8)),
        arm_actuators=tuple(f"{PREFIX}actuator{i}" for i in range(1, 8)),
        finger_joints=(f"{PREFIX}finger_joint1", f"{PREFIX}finger_joint2") if gripper else (),
        finger_actuators=(f"{PREFIX}finger_actuator1", f"{PREFIX}finger_actuator2") if gripper else (),
        tool_body=f"{PREFIX}hand" if gripper else f"{PREFIX}suction_cup",
        tool_site=f"{PREFIX}tool",
        finger_pad_geoms=(f"{PREFIX}left_pad", f"{PREFIX}right_pad") if gripper else (),
    )


def _quat_of(rot: np.ndarray) -> list[float]:
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rot, dtype=float).reshape(9))
    return quat.tolist()


def _robot_geom(body: mujoco.MjsBody, name: str, rgba: Sequence[float] = _ROBOT_RGBA) -> mujoco.MjsGeom:
    geom = body.add_geom(name=name)
    geom.contype = ROBOT_CONTYPE
    geom.conaffinity = ROBOT_CONAFFINITY
    geom.rgba = list(rgba)
    return geom


def _capsule(body: mujoco.MjsBody, name: str, start: Sequence[float], end: Sequence[float], radius: float) -> None:
    geom = _robot_geom(body, name)
    geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    geom.fromto = [*start, *end]
    geom.size = [radius, 0.0, 0.0]


def _box(body: mujoco.MjsBody, name: str, pos: Sequence[float], half: Sequence[float], rgba: Sequence[float]) -> None:
    geom = _robot_geom(body, name, rgba)
    geom.type = mujoco.mjtGeom.mjGEOM_BOX
    geom.pos = list(pos)
    geom.size = list(half)


def _position_actuator(
    spec: mujoco.MjSpec, name: str, joint: str, kp: float, kv: float, force: float, ctrl_range: Sequence[float]
) -> None:
    act = spec.add_actuator(name=name, target=joint)
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    act.gainprm = [kp] + [0.0] * 9
    act.biasprm = [0.0, -kp, -kv] + [0.0] * 7
    act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.ctrlrange = list(ctrl_range)
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.forcerange = [-force, force]


def _add_hand(spec: mujoco.MjSpec, flange: mujoco.MjsBody, names: RobotHandles) -> None:
    hand = flange.add_body(name=names.tool_body, pos=[0.0, 0.0, FLANGE_D], quat=_quat_of(_rot_z(HAND_YAW)))
    hand.gravcomp = 1.0
    _box(hand, f"{PREFIX}hand_box", (0.0, 0.0, 0.03), (0.025, 0.09, 0.03), _ROBOT_RGBA)
    for index, (side, sign) in enumerate((("left", 1.0), ("right", -1.0))):
        finger = hand.add_body(name=f"{PREFIX}{side}_finger", pos=[0.0, 0.0, FINGER_BASE])
        finger.gravcomp = 1.0
        joint = finger.add_joint(name=names.finger_joints[index], type=mujoco.mjtJoint.mjJNT_SLIDE)
        joint.axis = [0.0, sign, 0.0]
        joint.range = list(FINGER_RANGE)
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.armature = 0.01
        _box(finger, f"{PREFIX}{side}_finger_box", (0.0, sign * 0.01, 0.018), (0.01, 0.01, 0.018), _DARK_RGBA)
        pad_z = FINGERTIP_DEPTH - FINGER_BASE
        _box(finger, names.finger_pad_geoms[index], (0.0, sign * 0.004, pad_z), (0.009, 0.004, 0.01), _DARK_RGBA)
        _position_actuator(spec, names.finger_actuators[index], names.finger_joints[index], KP[7 + index],
                           KV[7 + index], FORCE_LIMITS[7 + index], FINGER_RANGE)
    hand.add_site(name=names.tool_site, pos=[0.0, 0.0, tool_depth_from_flange(Embodiment.GRIPPER)])


def _add_suction(flange: mujoco.MjsBody, names: RobotHandles) -> None:
    cup = flange.add_body(name=names.tool_body, pos=[0.0, 0.0, FLANGE_D], quat=_quat_of(_rot_z(HAND_YAW)))
    cup.gravcomp = 1.0
    depth = tool_depth_from_flange(Embodiment.SUCTION)
    body = _robot_geom(cup, f"{PREFIX}suction_body", _DARK_RGBA)
    body.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    body.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, 0.06]
    body.size = [0.03, 0.0, 0.0]
    tip = _robot_geom(cup, f"{PREFIX}suction_tip", (0.1, 0.1, 0.1, 1.0))
    tip.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    tip.fromto = [0.0, 0.0, 0.06, 0.0, 0.0, depth]
    tip.size = [0.018, 0.0, 0.0]
    cup.add_site(name=names.tool_site, pos=[0.0, 0.0, depth])


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def add_panda(
    spec: mujoco.MjSpec, embodiment: Embodiment, base_pos: Sequence[float] = (0.0, 0.0, 0.5)
) -> RobotHandles:
    """Add the robot to `spec` with its base at `base_pos`; returns the names of its parts."""
    names = robot_handles(embodiment)
    base = spec.worldbody.add_body(name=names.base_body, pos=list(base_pos))
    link0 = _robot_geom(base, f"{PREFIX}link0_geom")
    link0.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    link0.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, 0.14]
    link0.size = [0.07, 0.0, 0.0]
    parent = base
    for i, (a, d, alpha) in enumerate(DH_TABLE):
        pos, rot = dh_link_pose(a, d, alpha)
        link = parent.add_body(name=names.link_bodies[i], pos=pos.tolist(), quat=_quat_of(rot))
        link.gravcomp = 1.0
        joint = link.add_joint(name=names.arm_joints[i], type=mujoco.mjtJoint.mjJNT_HINGE)
        joint.axis = [0.0, 0.0, 1.0]
        # Joint ranges follow the spec's angle unit; actuator control ranges are always radians.
        joint.range = (JOINT_LIMITS[i] * (180.0 / math.pi if spec.compiler.degree else 1.0)).tolist()
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.armature = ARMATURE
        joint.damping = [1.0, 0.0, 0.0]
        for k, (start, end, radius) in enumerate(_LINK_CAPSULES[i]):
            _capsule(link, f"{PREFIX}link{i + 1}_geom{k}", start, end, radius)
        _position_actuator(spec, names.arm_actuators[i], names.arm_joints[i], KP[i], KV[i], FORCE_LIMITS[i],
                           JOINT_LIMITS[i].tolist())
        parent = link
    if embodiment is Embodiment.GRIPPER:
        _add_hand(spec, parent, names)
    else:
        _add_suction(parent, names)
    return names


def weld_name(body: str) -> str:
    """Name of the inactive weld equality that attaches `body` to the tool."""
    return f"nesycr_weld_{body}"


def add_welds(spec: mujoco.MjSpec, tool_body: str, bodies: Iterable[str]) -> tuple[str, ...]:
    """One inactive weld per attachable body; the world activates it with the current relative pose."""
    names = []
    for body in bodies:
        eq = spec.add_equality(name=weld_name(body))
        eq.type = mujoco.mjtEq.mjEQ_WELD
        eq.objtype = mujoco.mjtObj.mjOBJ_BODY
        eq.name1 = body
        eq.name2 = tool_body
        eq.active = False
        names.append(eq.name)
    return tuple(names)
