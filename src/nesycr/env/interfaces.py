"""The contracts between the benchmark and the simulator that realises it.

A backend (today `nesycr.env.mujoco`) builds a scene with one `SceneObject` per named
object in the reference's insertion order and runs it as a world. The state observer and
the success checks read it as a `WorldView`; the primitive API drives it as a
`RobotWorld`, which also plans and executes the arm's motions and renders the views.
Nothing on the benchmark side sees a simulator type.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol

import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.film import Take
from nesycr.env.robot.kinematics import PandaChain


class ObjectKind(StrEnum):
    FLOOR = "floor"
    CUBE = "cube"
    CYLINDER = "cylinder"
    PIECE = "piece"
    FRUIT = "fruit"
    TOY_BOX = "toy_box"
    CHESS_BOX = "chess_box"
    BOARD = "board"
    HINGE_BODY = "hinge_body"
    HINGE_LID = "hinge_lid"
    HINGE_HANDLE = "hinge_handle"
    DRAWER_BODY = "drawer_body"
    DRAWER = "drawer"
    DRAWER_HANDLE = "drawer_handle"

    @property
    def movable(self) -> bool:
        """Free bodies that a grasp or suction may weld to the tool."""
        return self in (ObjectKind.CUBE, ObjectKind.CYLINDER, ObjectKind.PIECE, ObjectKind.FRUIT)

    @property
    def is_handle(self) -> bool:
        return self in (ObjectKind.HINGE_HANDLE, ObjectKind.DRAWER_HANDLE)


@dataclass(frozen=True)
class SceneObject:
    """One named object: the MuJoCo body and geoms that make it, and its articulation."""

    name: str
    kind: ObjectKind
    body: str
    geoms: tuple[str, ...]
    joint: str | None = None
    """The revolute or prismatic joint that moves this link (lids, drawers; handles name their link's)."""
    group: str | None = None
    """Objects of one articulated assembly share a group; relations within a group are not observed."""
    colour: str | None = None


class WorldView(Protocol):
    """What observer, success checks, API and expert may read from the running world."""

    @property
    def embodiment(self) -> Embodiment: ...

    @property
    def object_names(self) -> tuple[str, ...]:
        """Scene objects in insertion order (floor first), without the robot."""
        ...

    def scene_object(self, name: str) -> SceneObject: ...

    def aabb(self, name: str) -> np.ndarray:
        """World axis-aligned box of the object's collision geoms, shape (2, 3): [min, max]."""
        ...

    def linear_speed(self, name: str) -> float: ...

    def joint_position(self, name: str) -> float:
        """Position of the object's joint (lid angle in rad, drawer travel in m)."""
        ...

    def joint_range(self, name: str) -> tuple[float, float]: ...

    def joint_frame(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World point and unit direction of the joint axis: a hinge's line, a slide's direction of travel."""
        ...

    def in_hand(self, name: str) -> bool:
        """The in-hand test: between the fingertips (gripper) or at the cup (suction)."""
        ...

    @property
    def gripper_closed(self) -> bool: ...

    @property
    def held(self) -> str | None:
        """The welded object, or the grasped handle, or None."""
        ...

    @property
    def welded(self) -> str | None: ...

    @property
    def grasped_handle(self) -> str | None: ...

    @property
    def step_count(self) -> int: ...


@dataclass(frozen=True)
class MotionTiming:
    """Speeds and pauses of the motions (simulated seconds)."""

    min_duration: float = 0.4
    speed_fraction: float = 0.5
    """Share of the joint velocity limits a motion may use."""
    tool_speed: float = 0.3
    """Top tool speed in m/s."""
    handle_slowdown: float = 2.0
    """Motions dragging a handle run this many times slower, so the lid or drawer keeps up."""
    pause: float = 0.04
    settle: float = 0.2
    path_step: float = 0.03
    """Distance between IK points along a straight segment (m)."""
    control_every: int = 4
    """Physics steps between two updates of the joint targets."""
    blocked_tolerance: float = 0.03
    """A tool further than this from its goal after settling was blocked (m)."""
    settled_tolerance: float = 0.003
    """After a motion the arm keeps settling until the tool is this close to its goal (m)..."""
    max_extra_settle: float = 1.0
    """...or this many more simulated seconds have passed: a big wrist turn can still be catching
    up when the profile ends, and closing the fingers then pushes the object away."""


@dataclass(frozen=True)
class Segment:
    """A planned straight tool path as joint waypoints, with the tool goal for the final check."""

    joints: tuple[np.ndarray, ...]
    goal_pos: np.ndarray
    tool_length: float
    straight: bool = True
    """False when the straight tool path was not feasible and the joints move directly instead
    (the tool then sweeps a curve that may pass through what lies near the path)."""


class ViewRenderer(Protocol):
    """The three views of a world as it is now, plain and name-tagged; close it when done."""

    def pngs(self, names: Sequence[str]) -> dict[str, bytes]:
        """`{view: PNG, view_tagged: PNG}`, with a tag on each named object where a view shows it."""
        ...

    def close(self) -> None: ...


class RobotWorld(WorldView, Protocol):
    """What the primitive API needs to act: the arm, the tool, the weld, handles, time and motion."""

    @property
    def chain(self) -> PandaChain: ...

    @property
    def arm_target(self) -> np.ndarray:
        """The arm's current joint targets (where a new motion starts from)."""
        ...

    @property
    def timestep(self) -> float: ...

    def body_yaw(self, name: str) -> float: ...

    def touching_tool(self, name: str) -> bool: ...

    def set_gripper_closed(self, closed: bool) -> None: ...

    def attach(self, name: str) -> None: ...

    def detach(self) -> None: ...

    def grasp_handle(self, name: str) -> None: ...

    def release_handle(self) -> None: ...

    def step(self, n: int = 1) -> None: ...

    def add_check_hook(self, hook: Callable[[WorldView], None]) -> None: ...

    def plan_path(self, poses: Sequence[tuple[np.ndarray, np.ndarray]], timing: MotionTiming) -> list[Segment]:
        """Plan straight tool paths through `poses` without moving; an unreachable pose raises MotionError."""
        ...

    def execute(self, segments: Sequence[Segment], timing: MotionTiming) -> None: ...

    def views(self) -> ViewRenderer: ...

    def film(self, fps: float) -> Take:
        """Start keeping the state at `fps` frames per simulated second, for a film rendered later."""
        ...
