"""Expert for pick_place (facts §3.1): clear the stack on each cube, then drop the cubes into the box."""

from __future__ import annotations

from nesycr.env.experts.hand import Hand
from nesycr.env.rules import STACK_TOLERANCE
from nesycr.env.tasks.pick_place import PickPlaceTask

PLACE_ABOVE = 0.03
"""Release height above the box rim, in addition to the cube's own height."""


def slot_offsets(box_size: list[float]) -> tuple[tuple[float, float], ...]:
    """The box's four quarter points (facts §3.1's 2x2 grid); a fifth cube goes onto the first.

    Four cubes fill the box floor: a fifth one between them would not fit, so, as in the
    reference, it is dropped on top of the first, still inside the box's region.
    """
    qx, qy = box_size[0] / 4.0, box_size[1] / 4.0
    return ((-qx, -qy), (-qx, qy), (qx, -qy), (qx, qy))


def cubes_above(hand: Hand, cube: str, cubes: tuple[str, ...]) -> list[str]:
    """The cubes stacked on `cube` now, top first, as seen through the API's boxes."""
    low, high = hand.api.get_obj_bbox(cube)
    above = []
    for other in cubes:
        if other == cube:
            continue
        o_low, o_high = hand.api.get_obj_bbox(other)
        overlaps = all(min(high[i], o_high[i]) - max(low[i], o_low[i]) > STACK_TOLERANCE for i in (0, 1))
        if overlaps and o_low[2] > low[2] + STACK_TOLERANCE:
            above.append((o_low[2], other))
    return [name for _, name in sorted(above, reverse=True)]


def solve_pick_place(hand: Hand, task: PickPlaceTask) -> None:
    api = hand.api
    slots = slot_offsets(api.get_obj_size(task.container))
    for index, cube in enumerate(task.goal_objects):
        for above in cubes_above(hand, cube, task.goal_objects):
            hand.clear_to_floor(above)
        hand.pick_clear_of_neighbours(cube)
        centre = api.get_obj_pos(task.container)
        dx, dy = slots[index % len(slots)]
        layer = index // len(slots)
        height = hand.top(task.container) + (1 + layer) * hand.height(cube) + PLACE_ABOVE
        hand.move_to_position([centre[0] + dx, centre[1] + dy, height])
        hand.let_go()
