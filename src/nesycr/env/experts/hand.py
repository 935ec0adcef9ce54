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
from nesycr.env.experts.space import free_spot

NEIGHBOUR_RANGE = 0.06
"""A neighbour's footprint this close to the object's centre may meet an open finger (m)."""
FINGER_REACH = 0.05
"""Distance from the tool axis to the middle of an open finger (m)."""
FINGER_DIRECTIONS = 8
FRONT_GAP = 0.03
"""A closed drawer's handle is held pointing down this far in front of its bar (m): well within
the leash, with the fingers clear of the bar."""
DROP_CLEARANCE = 0.01
"""How far above its support an object is let go (facts §3: support top + h/2 + 0.01)."""


class Primitives(Protocol):
    """The part of the primitive API the expert calls (names and signatures of paper Tables 3-4)."""

    @property
    def embodiment(self) -> Embodiment: ...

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
    """Pick, place, hold a handle and let go, with the calls that fit the robot.

    It also remembers the height it last sent the tool to, so a script can rise straight up
    before a sideways move that must pass above something (`rise_to`); None means the arm
    is still at its home pose, above everything on the table.
    """

    def __init__(self, api: Primitives) -> None:
        self.api = api
        self.embodiment = api.embodiment
        self.tool_z: float | None = None

    @property
    def suction(self) -> bool:
        return self.embodiment is Embodiment.SUCTION

    # --- motions, with the tool height kept up to date -------------------------------------

    def move_to(self, name: str, depth: float) -> None:
        """move_gripper_to pointing down: the tool ends `depth` below the object's top."""
        self.api.move_gripper_to(name, depth=depth)
        self.tool_z = self.top(name) - depth

    def move_to_position(
        self, pos: Sequence[float], *, clearance: float = 0.12, angle: float = 0.0, pointing: str = "down"
    ) -> None:
        self.api.move_to_position([float(v) for v in pos], pointing_to=pointing, lift_clearance=clearance, angle=angle)
        self.tool_z = float(pos[2])

    def glide_to(self, pos: Sequence[float], angle: float = 0.0) -> None:
        """A straight tool path with no rise and no approach from above."""
        self.move_to_position(pos, clearance=0.0, angle=angle)

    def slide(self, direction: str, offset: float, pointing: str = "down") -> None:
        self.api.move_parallel(direction, offset, pointing_to=pointing)
        if direction == "up" and self.tool_z is not None:
            self.tool_z += offset

    def rise_to(self, z: float) -> None:
        """Straight up to height z, unless the tool is already that high."""
        if self.tool_z is not None and self.tool_z < z:
            self.slide("up", z - self.tool_z)

    # --- end effector ----------------------------------------------------------------------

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

    def hold_handle(self, handle: str, facing: str | None = None) -> None:
        """Bring the tool onto the handle pointing down, hand along the bar, and take hold of it.

        With the hand across the bar its long side reaches into the cabinet face or the lid
        and blocks the push, so the tool yaw is chosen here rather than by move_gripper_to.
        With `facing` (the direction from the tool to the cabinet face) the tool comes straight
        down in front of the bar (`front_of`) instead of onto its top.
        """
        if facing is None:
            centre = self.api.get_obj_pos(handle)
            self.move_to_position([centre[0], centre[1], self.top(handle)], angle=self.bar_yaw(handle))
        else:
            self.move_to_position(self.front_of(handle, facing), angle=self.bar_yaw(handle), clearance=0.0)
        if self.suction:
            self.api.attach_vacuum_handle(handle)
        else:
            self.api.grasp_handle(handle)

    def release_handle(self) -> None:
        if self.suction:
            self.api.detach_vacuum_handle()
        else:
            self.api.release_handle()

    def front_of(self, handle: str, facing: str) -> list[float]:
        """The point FRONT_GAP before the handle's face on the side the tool faces it from, level with the bar."""
        low, high = self.api.get_obj_bbox(handle)
        face = low[1] - FRONT_GAP if facing == "right" else high[1] + FRONT_GAP
        return [(low[0] + high[0]) / 2.0, face, (low[2] + high[2]) / 2.0]

    def bar_yaw(self, handle: str) -> float:
        """The tool yaw, pointing down, that lays the hand's long side along the handle's bar."""
        size = self.api.get_obj_size(handle)
        return math.pi / 2 if size[0] >= size[1] else 0.0

    # --- perception helpers ----------------------------------------------------------------

    def height(self, name: str) -> float:
        return float(self.api.get_obj_size(name)[2])

    def top(self, name: str) -> float:
        return float(self.api.get_obj_bbox(name)[1][2])

    # --- compound steps --------------------------------------------------------------------

    def pick(self, name: str, depth_fraction: float = 0.5) -> None:
        """Tool to a fraction of the object's height below its top, then take hold (facts §3: h/2)."""
        self.move_to(name, self.height(name) * depth_fraction)
        self.take()

    def pick_clear_of_neighbours(self, name: str, depth_fraction: float = 0.5) -> None:
        """As `pick`, but with a neighbour close by, close the fingers along the freest direction.

        Open, the fingers reach about 6 cm from the tool axis; five cubes on a 5 cm circle
        stand 6 cm apart, so closing along the cube's own faces (what move_gripper_to does)
        often lands a finger on a neighbour and knocks it askew. Then the fingers go along
        whichever of eight directions keeps them farthest from everything else; the weld
        takes the object at any angle once the pads touch it. Suction: plain `pick`.
        """
        x, y, _ = self.api.get_obj_pos(name)
        others = [self.api.get_obj_bbox(o) for o in self.api.get_obj_names() if o not in (name, "floor")]
        nearest = min((_distance_xy((x, y), box) for box in others), default=math.inf)
        if self.suction or nearest > NEIGHBOUR_RANGE:
            self.pick(name, depth_fraction)
            return
        best_angle, best_gap = 0.0, -1.0
        for k in range(FINGER_DIRECTIONS):
            angle = k * math.pi / FINGER_DIRECTIONS
            axis = (-math.sin(angle), math.cos(angle))
            gap = min(
                _distance_xy((x + s * FINGER_REACH * axis[0], y + s * FINGER_REACH * axis[1]), box)
                for s in (-1.0, 1.0)
                for box in others
            )
            if gap > best_gap + 1e-3:
                best_angle, best_gap = angle, gap
        self.pick_at_angle(name, best_angle, depth_fraction)

    def pick_at_angle(self, name: str, angle: float, depth_fraction: float = 0.5) -> None:
        """As `pick`, with the tool yaw given: at 0 the fingers close along y, at pi/2 along x."""
        x, y, _ = self.api.get_obj_pos(name)
        self.move_to_position([x, y, self.top(name) - depth_fraction * self.height(name)], angle=angle)
        self.take()

    def place(self, name: str, xy: Sequence[float], support_top: float, extra: float = DROP_CLEARANCE) -> None:
        """Carry the held object so its centre is at xy, `extra` above the support, and let go."""
        half = self.height(name) / 2.0
        self.move_to_position([float(xy[0]), float(xy[1]), support_top + half + extra])
        self.let_go()

    def clear_to_floor(self, name: str, depth_fraction: float = 0.5) -> None:
        """Move an object out of the way to a free spot on the table."""
        xy = free_spot(self.api, name)
        self.pick(name, depth_fraction)
        self.place(name, xy, self.top("floor"))


def _distance_xy(point: tuple[float, float], box: list[list[float]]) -> float:
    """Distance in the table plane from a point to a box's footprint (0 inside it)."""
    dx = max(box[0][0] - point[0], 0.0, point[0] - box[1][0])
    dy = max(box[0][1] - point[1], 0.0, point[1] - box[1][1])
    return math.hypot(dx, dy)
