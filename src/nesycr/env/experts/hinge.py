"""Expert for put_in_hinge (facts §3.3): free and open the lid, drop the fruits in, close the lid.

The reference drops every fruit at the box centre, where they pile up above the rim and the
lid cannot close; here each fruit gets its own quarter of the box (four fit side by side).
"""

from __future__ import annotations

import math

from nesycr.env.experts.hand import Hand
from nesycr.env.experts.space import free_spot
from nesycr.env.tasks.hinge import HingeTask

DROP_ABOVE = 0.03
FRUIT_DEPTH = 0.25
"""Fruits are taken a quarter of their height below the top: at half height the fingers, barely
wider than a fruit, push it away (off the lid at obst_level 2) before they close."""
MIN_FINGER_DEPTH = 0.02
"""...but never shallower than this: the fingertip pads' centres sit 12.5 mm above the tool point
and the grasp takes only what lies between them, so a small fruit taken a quarter of its height
down slips below that line as the fingers squeeze it, and the fingers close on nothing."""


def pick_fruit(hand: Hand, fruit: str) -> None:
    """Take a fruit with the fingers closing along its narrow side, along x for a round one.

    The fruits wait in a row along y, 8 cm apart: fingers closing along y would land on the
    neighbours. The tool yaw is chosen here (the suction cup does not care).
    """
    api = hand.api
    x, y, _ = api.get_obj_pos(fruit)
    size = api.get_obj_size(fruit)
    across_y = size[0] > 1.15 * size[1]
    depth = FRUIT_DEPTH * hand.height(fruit)
    if not hand.suction:
        depth = max(depth, MIN_FINGER_DEPTH)
    grasp_z = hand.top(fruit) - depth
    hand.move_to_position([x, y, grasp_z], angle=0.0 if across_y else math.pi / 2)
    hand.take()


def open_lid(hand: Hand, task: HingeTask) -> None:
    """Pull the handle up and over the hinge until the lid stands upright."""
    api = hand.api
    hand.hold_handle(task.handle)
    lid = api.get_obj_pos(task.lid)
    reach = api.get_obj_size(task.lid)[0]
    hand.glide_to([lid[0] + 0.5 * reach, lid[1], lid[2] + reach])
    hand.release_handle()


def close_lid(hand: Hand, task: HingeTask) -> None:
    """Bring the handle down onto the body's near rim."""
    api = hand.api
    hand.hold_handle(task.handle)
    body = api.get_obj_pos(task.body)
    size = api.get_obj_size(task.body)
    hand.glide_to([body[0] - 0.5 * size[0], body[1], body[2] + 0.5 * size[2]])
    hand.release_handle()


def solve_hinge(hand: Hand, task: HingeTask) -> None:
    api = hand.api
    if task.fruit_on_lid is not None:
        spot = free_spot(api, task.fruit_on_lid)
        pick_fruit(hand, task.fruit_on_lid)
        hand.place(task.fruit_on_lid, spot, hand.top("floor"))
    if task.lid_starts_closed:
        open_lid(hand, task)
    size = api.get_obj_size(task.body)
    quarters = [(sx * size[0] / 4.0, sy * size[1] / 4.0) for sx in (-1, 1) for sy in (-1, 1)]
    for index, fruit in enumerate(task.goal_objects):
        pick_fruit(hand, fruit)
        body = api.get_obj_pos(task.body)
        dx, dy = quarters[index % len(quarters)]
        hand.place(fruit, (body[0] + dx, body[1] + dy), hand.top(task.body), extra=DROP_ABOVE)
    close_lid(hand, task)
