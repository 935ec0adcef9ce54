"""The primitive API's rules of the benchmark, read off the world as a `WorldView`.

Which objects a motion may target (the reference's feasibility rules), where a free table
spot is, and how many neighbours the open fingers would land on: decisions of the
benchmark, the same whichever simulator runs the world.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from nesycr.env.geometry import overlaps_xy
from nesycr.env.interfaces import ObjectKind, WorldView
from nesycr.env.robot.kinematics import tool_rotation
from nesycr.env.rules import STACK_TOLERANCE
from nesycr.errors import NoFreeSpaceError

FLOOR_AABB = np.array([[0.11, -0.60, -0.01], [0.73, 0.61, 0.50]])
"""The usable table area: objects outside it in x or y are refused."""
OVERLAP_TOLERANCE = 0.005
FLOOR_PAD = 0.02
FINGER_REACH = (0.036, 0.048, 0.058)
"""Distances from the tool axis along the finger slide axis that the open fingers occupy (m)."""
FINGER_HALF_WIDTH = 0.009
FINGER_HEIGHTS = (0.005, 0.02, 0.04)
"""Heights above the tool point where the open fingers are tested for neighbours (the pads end
at the tool point, the finger bodies reach about 6 cm up) (m)."""


def empty_floor_xy(
    world: WorldView, obj_name: str, box: np.ndarray, reachable: Callable[[np.ndarray], bool] | None = None
) -> list[float]:
    """A free table spot for the object: where it is if that is free, else the nearest free grid point.

    With `reachable`, a spot counts as free only where it says the robot can set the object down.
    """
    half = (box[1, :2] - box[0, :2]) / 2.0
    here = box.mean(axis=0)[:2]
    x_lo, x_hi = FLOOR_AABB[0, 0] + half[0], FLOOR_AABB[1, 0] - half[0] - 0.2
    for name in ("hinge_body", "drawer_body"):
        if name in world.object_names:
            x_hi = min(x_hi, float(world.aabb(name)[0, 0]))
    y_lo, y_hi = -0.30 + half[1] + 0.15, 0.31 - half[1] - 0.15
    obstacles = [
        world.aabb(name)
        for name in world.object_names
        if name != obj_name and world.scene_object(name).kind is not ObjectKind.FLOOR
    ]
    for obstacle in obstacles:
        obstacle[0, :2] -= FLOOR_PAD
        obstacle[1, :2] += FLOOR_PAD

    def free(xy: np.ndarray) -> bool:
        spot = np.array([[*(xy - half), 0.0], [*(xy + half), 0.0]])
        if any(overlaps_xy(spot, obstacle, 0.0) for obstacle in obstacles):
            return False
        return reachable is None or reachable(xy)

    if x_lo <= here[0] <= x_hi and y_lo <= here[1] <= y_hi and free(here):
        return [float(v) for v in here]
    step = 0.6 * float(2.0 * half.max())
    if x_lo <= x_hi and y_lo <= y_hi and step > 0.0:
        xs = np.arange(x_lo, x_hi + 1e-9, step)
        ys = np.arange(y_lo, y_hi + 1e-9, step)
        grid = np.array([(x, y) for x in xs for y in ys])
        for xy in grid[np.argsort(np.linalg.norm(grid - here, axis=1), kind="stable")]:
            if free(xy):
                return [float(v) for v in xy]
    raise NoFreeSpaceError(
        f"no free spot on the table for {obj_name!r} (size {np.round(2 * half, 3).tolist()}) in x "
        f"[{x_lo:.2f}, {x_hi:.2f}], y [{y_lo:.2f}, {y_hi:.2f}] that the robot can reach; clear some space first"
    )


def finger_hits(world: WorldView, obj_name: str, target: np.ndarray, yaw: float) -> int:
    """How many points of the two open fingers, with the tool at `target`, lie in other objects."""
    slide = tool_rotation("down", yaw)[:, 1]
    side = np.array([-slide[1], slide[0], 0.0])
    offsets = [
        sign * reach * slide + across * side
        for sign in (-1.0, 1.0)
        for reach in FINGER_REACH
        for across in (-FINGER_HALF_WIDTH, 0.0, FINGER_HALF_WIDTH)
    ]
    points = np.array([target + offset + [0.0, 0.0, dz] for offset in offsets for dz in FINGER_HEIGHTS])
    count = 0
    for name in world.object_names:
        other = world.scene_object(name)
        if name == obj_name or other.kind is ObjectKind.FLOOR or world.in_hand(name):
            continue
        other_box = world.aabb(name)
        count += int(np.sum(np.all((points >= other_box[0]) & (points <= other_box[1]), axis=1)))
    return count


def refusal(world: WorldView, obj_name: str, box: np.ndarray) -> str | None:
    """The reference's feasibility rules; the reason when the target is refused."""
    kind = world.scene_object(obj_name).kind
    if kind in (ObjectKind.CUBE, ObjectKind.CYLINDER, ObjectKind.FRUIT) and (
        np.any(box[0, :2] < FLOOR_AABB[0, :2]) or np.any(box[1, :2] > FLOOR_AABB[1, :2])
    ):
        return (
            f"{obj_name!r} lies outside the workspace x {FLOOR_AABB[:, 0].tolist()}, "
            f"y {FLOOR_AABB[:, 1].tolist()}"
        )
    if kind in (ObjectKind.CUBE, ObjectKind.CYLINDER):
        for other in world.object_names:
            if other == obj_name or world.scene_object(other).kind not in (ObjectKind.CUBE,
                                                                                 ObjectKind.CYLINDER):
                continue
            above = world.aabb(other)
            if (
                overlaps_xy(box, above, OVERLAP_TOLERANCE)
                and above[0, 2] >= box[1, 2] - STACK_TOLERANCE
                and above[0, 2] > box[0, 2] + STACK_TOLERANCE
            ):
                return f"{other!r} is stacked on {obj_name!r}; move {other!r} away first"
    if kind is ObjectKind.DRAWER_HANDLE:
        group = world.scene_object(obj_name).group
        own = world.scene_object(obj_name).joint
        for other in world.object_names:
            drawer = world.scene_object(other)
            if drawer.kind is not ObjectKind.DRAWER or drawer.group != group or drawer.joint == own:
                continue
            cover = world.aabb(other)
            if cover[1, 2] > box[1, 2] and overlaps_xy(box, cover, OVERLAP_TOLERANCE):
                return f"{other!r} overhangs {obj_name!r}; close {other!r} first"
    return None
