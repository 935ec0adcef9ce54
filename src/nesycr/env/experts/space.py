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

SEARCHES = (
    ((0.30, 0.56), (-0.36, 0.36), 0.05),
    ((0.30, 0.56), (-0.36, 0.36), 0.03),
    ((0.22, 0.60), (-0.40, 0.40), 0.03),
)
"""(x range, y range, margin) tried in turn: the arm's best band with room for the open
fingers (they reach about 5 cm from the tool axis) first, then tighter and wider ones for a
crowded table."""
GRID_STEP = 0.01


def free_spot(api: Primitives, name: str) -> list[float]:
    """The free xy nearest to the object, with room for its footprint (see SEARCHES)."""
    box = np.array(api.get_obj_bbox(name))
    half = (box[1, :2] - box[0, :2]) / 2.0
    here = box.mean(axis=0)[:2]
    obstacles = np.array(
        [api.get_obj_bbox(other) for other in api.get_obj_names() if other not in (name, "floor")]
    ).reshape(-1, 2, 3)[:, :, :2]
    for x_range, y_range, pad in SEARCHES:
        low = obstacles[:, 0] - pad - half
        high = obstacles[:, 1] + pad + half
        xs = np.arange(x_range[0] + half[0], x_range[1] - half[0] + 1e-9, GRID_STEP)
        ys = np.arange(y_range[0] + half[1], y_range[1] - half[1] + 1e-9, GRID_STEP)
        grid = np.array([(x, y) for x in xs for y in ys])
        inside = (grid[:, None, :] > low[None]) & (grid[:, None, :] < high[None])
        free = grid[~np.any(np.all(inside, axis=2), axis=1)]
        if free.size:
            best = free[int(np.argmin(np.linalg.norm(free - here, axis=1)))]
            return [float(best[0]), float(best[1])]
    raise NoFreeSpaceError(f"no free spot for {name!r} on the table (searched {SEARCHES}); it is too crowded")


def open_part(api: Primitives, container: str, held: str) -> tuple[list[float], list[float]]:
    """The container's xy footprint less the sides covered by something above its rim.

    Behind an open drawer's front the cabinet and the drawer above overhang it (and the upper
    drawer's handle sticks out there at the height a drop passes): a cylinder dropped under
    them lands on the rim or bounces off the handle.
    """
    box = np.array(api.get_obj_bbox(container))
    low, high = box[0, :2].copy(), box[1, :2].copy()
    above = []
    for name in api.get_obj_names():
        if name in (container, held, "floor"):
            continue
        other = np.array(api.get_obj_bbox(name))
        if other[1, 2] > box[1, 2] + 0.002:
            above.append(other[:, :2])
    changed = True
    while changed:
        changed = False
        for other in above:
            if np.any(other[1] <= low) or np.any(other[0] >= high):
                continue
            for a in range(2):
                if other[0, a] <= low[a] < other[1, a] < high[a]:
                    low[a], changed = other[1, a], True
                elif low[a] < other[0, a] < high[a] <= other[1, a]:
                    high[a], changed = other[0, a], True
    return low.tolist(), high.tolist()
