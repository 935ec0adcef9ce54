"""Expert for put_in_prismatic (facts §3.4): clear the top drawer, open the bottom one, fill it, close it."""

from __future__ import annotations

import math

import numpy as np

from nesycr.env.experts.hand import SIDE_YAW, Hand
from nesycr.env.experts.space import open_part
from nesycr.env.tasks.prismatic import PrismaticTask

TRAVEL_FRACTION = 0.85
"""A drawer is pushed or pulled by this fraction of its own depth (its y extent)."""
DROP_NOISE = 0.02
"""Half-width of the uniform xy jitter of each drop point, drawn from the expert's generator."""
LIFT_AFTER_OPEN = 0.05
SIDE_APPROACH = 0.06
"""A drawer handle held from the front is approached level with it over this distance (m)."""
CLEAR_ABOVE_CABINET = 0.09
"""Carrying height above the cabinet top: the cylinders wait there, and the usual 0.12 m rise
above them would leave the arm's reach, so the tool rises once and glides at this height."""


def slide_drawer(hand: Hand, handle: str, direction: str, travel: float, facing: str = "down") -> None:
    """Hold the handle with the tool pointing `facing` (down, or at the cabinet front) and slide it.

    The closed bottom drawer's handle sits right under the cylinders waiting on the cabinet
    top, and reached from above the forearm sweeps them off: that one is held from the front.
    An open drawer's handle stands 12 cm out, clear of them, and is reached from above, since
    from the front the arm would sweep through the task beside the cabinet.
    """
    hand.hold_handle(handle, pointing=facing)
    hand.slide(direction, travel, pointing=facing)
    hand.release_handle()


def face_the_drawer(hand: Hand, handle: str, facing: str, safe: float) -> None:
    """Bring the tool level with the handle, a little in front of it, pointing at the cabinet.

    The tool turns from down to sideways high above that spot, not on the way there: turning
    while it crosses the task beside the cabinet, the hand swept fruit off the hinged lid.
    """
    stand = hand.front_of(handle, facing, back=SIDE_APPROACH)
    hand.rise_to(safe)
    hand.move_to_position([stand[0], stand[1], safe], clearance=0.0 if hand.tool_z is not None else 0.12)
    hand.move_to_position([stand[0], stand[1], safe], pointing=facing, angle=SIDE_YAW, clearance=0.0)
    hand.move_to_position(stand, pointing=facing, angle=SIDE_YAW, clearance=0.0)


def solve_prismatic(hand: Hand, task: PrismaticTask, rng: np.random.Generator) -> None:
    api = hand.api
    travel = TRAVEL_FRACTION * api.get_obj_size(task.drawer)[1]
    if task.top_starts_open:
        slide_drawer(hand, task.top_handle, task.close_direction, travel)
    safe = hand.top(task.body) + CLEAR_ABOVE_CABINET
    if task.config.obst_level >= 1:
        face_the_drawer(hand, task.handle, task.close_direction, safe)
        slide_drawer(hand, task.handle, task.open_direction, travel, task.close_direction)
        hand.slide("up", LIFT_AFTER_OPEN)
    for cylinder in task.goal_objects:
        hand.rise_to(safe)
        x, y, _ = api.get_obj_pos(cylinder)
        hand.glide_to([x, y, safe])
        hand.glide_to([x, y, hand.top(cylinder) - hand.height(cylinder) / 2.0])
        hand.take()
        hand.rise_to(safe)
        low, high = open_part(api, task.drawer, cylinder)
        nx, ny = rng.uniform(-DROP_NOISE, DROP_NOISE, size=2)
        drop_x, drop_y = (low[0] + high[0]) / 2.0 + nx, (low[1] + high[1]) / 2.0 + ny
        drop_z = api.get_obj_pos(task.drawer)[2] + api.get_obj_size(task.drawer)[2] + hand.height(cylinder)
        # Hand along x, so its long side stays clear of the cabinet face above the open drawer.
        hand.glide_to([drop_x, drop_y, safe], angle=math.pi / 2)
        hand.glide_to([drop_x, drop_y, drop_z], angle=math.pi / 2)
        hand.let_go()
    slide_drawer(hand, task.handle, task.close_direction, travel)
