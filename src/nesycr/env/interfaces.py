"""The contract between the scene (what is on the table) and the world (the running physics).

`scene.py` builds a `Scene`: a MuJoCo model specification with the table, the task objects,
the cameras and the robot, plus one `SceneObject` per named object in the reference's
insertion order. `world.py` runs it and implements `WorldView`, which the state observer,
the success checks, the primitive API and the expert read. Nothing outside `env` sees
MuJoCo types.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol

import numpy as np

from nesycr.embodiment import Embodiment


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
