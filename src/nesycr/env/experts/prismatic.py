"""Expert for put_in_prismatic (facts §3.4): clear the top drawer, open the bottom one, fill it, close it."""

from __future__ import annotations

import numpy as np

from nesycr.env.experts.hand import Hand
from nesycr.env.tasks.prismatic import PrismaticTask

TRAVEL_FRACTION = 0.85
"""A drawer is pushed or pulled by this fraction of its own depth (its y extent)."""
DROP_NOISE = 0.02
"""Half-width of the uniform xy jitter of each drop point, drawn from the expert's generator."""
LIFT_AFTER_OPEN = 0.05
HIGH_PICK_CLEARANCE = 0.05
"""The cylinders start on the cabinet top, too high for the usual 0.12 m approach from above."""


def slide(hand: Hand, handle: str, direction: str, travel: float) -> None:
    hand.hold_handle(handle)
    hand.api.move_parallel(direction, travel)
    hand.release_handle()


def solve_prismatic(hand: Hand, task: PrismaticTask, rng: np.random.Generator) -> None:
    api = hand.api
    travel = TRAVEL_FRACTION * api.get_obj_size(task.drawer)[1]
    if task.top_starts_open:
        slide(hand, task.top_handle, task.close_direction, travel)
    if task.config.obst_level >= 1:
        slide(hand, task.handle, task.open_direction, travel)
        api.move_parallel("up", LIFT_AFTER_OPEN)
    for cylinder in task.goal_objects:
        hand.pick_from_above(cylinder, HIGH_PICK_CLEARANCE)
        centre = api.get_obj_pos(task.drawer)
        height = api.get_obj_size(task.drawer)[2]
        nx, ny = rng.uniform(-DROP_NOISE, DROP_NOISE, size=2)
        api.move_to_position([centre[0] + nx, centre[1] + ny, centre[2] + height + hand.height(cylinder)])
        hand.let_go()
    slide(hand, task.handle, task.close_direction, travel)
