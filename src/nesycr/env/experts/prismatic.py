"""Expert for put_in_prismatic (facts §3.4): clear the top drawer, open the bottom one, fill it, close it."""

from __future__ import annotations

import math

import numpy as np

from nesycr.env.experts.hand import Hand
from nesycr.env.experts.space import open_part
from nesycr.env.tasks.prismatic import PrismaticTask

TRAVEL_FRACTION = 0.85
"""A drawer is pushed or pulled by this fraction of its own depth (its y extent)."""
DROP_NOISE = 0.02
"""Half-width of the uniform xy jitter of each drop point, drawn from the expert's generator."""
LIFT_AFTER_OPEN = 0.05
CLEAR_ABOVE_CABINET = 0.09
"""Carrying height above the cabinet top: the cylinders wait there, and the usual 0.12 m rise
above them would leave the arm's reach, so the tool rises once and glides at this height."""


def slide_drawer(hand: Hand, handle: str, direction: str, travel: float, facing: str | None = None) -> None:
    """Hold the handle pointing down and slide it; with `facing`, held in front of the bar.

    The closed bottom drawer's handle sits right under the cylinders waiting on the cabinet
    top, and reached onto its top the wrist sweeps them off: that one is held in front of its
    bar. Held pointing at the cabinet face instead, the hand reached 0.22 m behind the tool,
    into the hinged box beside the cabinet, and knocked the fruit on its lid or in it (stress
    grid 24601's comb_medium 1007; the reference's obst_high 6 was blocked by it). An open
    drawer's handle stands 12 cm out, clear of the cylinders, and is taken onto its top.
    """
    hand.hold_handle(handle, facing)
    hand.slide(direction, travel)
    hand.release_handle()


def above_the_front(hand: Hand, handle: str, facing: str, safe: float) -> None:
    """Bring the tool, pointing down and along the bar, to `safe` height over the spot before the
    handle, rising there first: from there it comes straight down in front of the cabinet."""
    stand = hand.front_of(handle, facing)
    hand.rise_to(safe)
    hand.move_to_position(
        [stand[0], stand[1], safe], angle=hand.bar_yaw(handle), clearance=0.0 if hand.tool_z is not None else 0.12
    )


def solve_prismatic(hand: Hand, task: PrismaticTask, rng: np.random.Generator) -> None:
    api = hand.api
    travel = TRAVEL_FRACTION * api.get_obj_size(task.drawer)[1]
    if task.top_starts_open:
        slide_drawer(hand, task.top_handle, task.close_direction, travel)
    safe = hand.top(task.body) + CLEAR_ABOVE_CABINET
    if task.config.obst_level >= 1:
        above_the_front(hand, task.handle, task.close_direction, safe)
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
