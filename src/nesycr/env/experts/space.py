"""Where the expert puts an object it has to move out of the way.

The API's `get_empty_floor_xy` searches the reference's narrow strip between the subtasks,
and when the toy box fills the near part of it the spot it returns lies close to the robot
base, where a grasp from above is poor. The expert looks for a spot itself, from the
objects' boxes, in the band of the table the arm works best in.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nesycr.errors import NoFreeSpaceError

if TYPE_CHECKING:
    from nesycr.env.experts.hand import Primitives

COMFORT_X = (0.30, 0.56)
COMFORT_Y = (-0.36, 0.36)
PAD = 0.05
"""Free margin kept around every other object: the open fingers reach about 5 cm from the
tool axis, so a smaller margin lets them land on a neighbour when the object is picked again."""
GRID_STEP = 0.01


def free_spot(api: Primitives, name: str) -> list[float]:
    """The free xy in the comfortable band nearest to the object, with room for its footprint."""
    box = np.array(api.get_obj_bbox(name))
    half = (box[1, :2] - box[0, :2]) / 2.0
    here = box.mean(axis=0)[:2]
    obstacles = np.array(
        [api.get_obj_bbox(other) for other in api.get_obj_names() if other not in (name, "floor")]
    ).reshape(-1, 2, 3)[:, :, :2]
    low = obstacles[:, 0] - PAD - half
    high = obstacles[:, 1] + PAD + half
    xs = np.arange(COMFORT_X[0] + half[0], COMFORT_X[1] - half[0] + 1e-9, GRID_STEP)
    ys = np.arange(COMFORT_Y[0] + half[1], COMFORT_Y[1] - half[1] + 1e-9, GRID_STEP)
    grid = np.array([(x, y) for x in xs for y in ys])
    blocked = np.any(np.all((grid[:, None, :] > low[None]) & (grid[:, None, :] < high[None]), axis=2), axis=1)
    free = grid[~blocked]
    if free.size == 0:
        raise NoFreeSpaceError(f"no free spot for {name!r} in x {COMFORT_X}, y {COMFORT_Y}; the table is too crowded")
    best = free[int(np.argmin(np.linalg.norm(free - here, axis=1)))]
    return [float(best[0]), float(best[1])]
