"""The expert's end-effector vocabulary over the primitive API, for either robot.

The scripted expert is a policy like any other: it reads the scene through the API's
perception calls and acts through its action calls. This class maps "take hold" and
"let go" to the finger calls on the gripper robot and to the vacuum calls on the suction
robot, so each task's script is written once and never switches strict mode off.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

from nesycr.embodiment import Embodiment

DROP_CLEARANCE = 0.01
"""How far above its support an object is let go (facts §3: support top + h/2 + 0.01)."""


class Primitives(Protocol):
    """The part of the primitive API the expert calls (names and signatures of paper Tables 3-4)."""

    def get_obj_names(self) -> list[str]: ...
    def get_obj_pos(self, obj_name: str) -> list[float]: ...
    def get_obj_bbox(self, obj_name: str) -> list[list[float]]: ...
    def get_obj_size(self, obj_name: str) -> list[float]: ...
    def get_empty_floor_xy(self, obj_name: str) -> list[float]: ...
    def move_gripper_to(self, obj_name: str, depth: float = 0.01, pointing_to: str = "down") -> None: ...
    def move_to_position(
        self,
        pos: Sequence[float],
        pointing_to: str = "down",
        lift_clearance: float = 0.12,
        angle: float = 0.0,
    ) -> None: ...
    def move_parallel(self, move_dir: str, offset: float, pointing_to: str = "down") -> None: ...
    def open_gripper(self) -> None: ...
    def close_gripper(self) -> None: ...
    def grasp_handle(self, handle_name: str) -> None: ...
    def release_handle(self) -> None: ...
    def activate_vacuum(self) -> None: ...
    def deactivate_vacuum(self) -> None: ...
    def attach_vacuum_handle(self, handle_name: str) -> None: ...
    def detach_vacuum_handle(self) -> None: ...


class Hand:
    """Pick, place, hold a handle and let go, with the calls that fit the robot."""

    def __init__(self, api: Primitives, embodiment: Embodiment) -> None:
        self.api = api
        self.embodiment = embodiment

    @property
    def suction(self) -> bool:
        return self.embodiment is Embodiment.SUCTION

    def take(self) -> None:
        if self.suction:
            self.api.activate_vacuum()
        else:
            self.api.close_gripper()

    def let_go(self) -> None:
        if self.suction:
            self.api.deactivate_vacuum()
        else:
            self.api.open_gripper()

    def hold_handle(self, handle: str) -> None:
        """Bring the tool onto the handle, hand along the bar, and take hold of it.

        With the hand across the bar its long side reaches into the cabinet face or the lid
        and blocks the push, so the tool yaw is chosen here rather than by move_gripper_to.
        """
        top = self.api.get_obj_bbox(handle)[1][2]
        centre = self.api.get_obj_pos(handle)
        size = self.api.get_obj_size(handle)
        along_x = size[0] >= size[1]
        self.api.move_to_position([centre[0], centre[1], top], angle=math.pi / 2 if along_x else 0.0)
        if self.suction:
            self.api.attach_vacuum_handle(handle)
        else:
            self.api.grasp_handle(handle)

    def release_handle(self) -> None:
        if self.suction:
            self.api.detach_vacuum_handle()
        else:
            self.api.release_handle()

    def height(self, name: str) -> float:
        return float(self.api.get_obj_size(name)[2])

    def pick(self, name: str, depth_fraction: float = 0.5) -> None:
        """Tool to a fraction of the object's height below its top, then take hold (facts §3: h/2)."""
        self.api.move_gripper_to(name, depth=self.height(name) * depth_fraction)
        self.take()

    def pick_from_above(self, name: str, clearance: float) -> None:
        """As `pick` (depth h/2), descending only `clearance` from above: for objects up high,
        where the usual 0.12 m approach point lies beyond the arm's reach."""
        top = self.top(name)
        centre = self.api.get_obj_pos(name)
        self.api.move_to_position([centre[0], centre[1], top - self.height(name) / 2.0], lift_clearance=clearance)
        self.take()

    def place(self, name: str, xy: Sequence[float], support_top: float, extra: float = DROP_CLEARANCE) -> None:
        """Carry the held object so its centre is at xy, `extra` above the support, and let go."""
        half = self.height(name) / 2.0
        self.api.move_to_position([float(xy[0]), float(xy[1]), support_top + half + extra])
        self.let_go()

    def top(self, name: str) -> float:
        return float(self.api.get_obj_bbox(name)[1][2])

    def clear_to_floor(self, name: str, depth_fraction: float = 0.5) -> None:
        """Move an object out of the way to a free spot on the table."""
        self.pick(name, depth_fraction)
        xy = self.api.get_empty_floor_xy(name)
        self.place(name, xy, self.top("floor"))
