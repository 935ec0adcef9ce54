"""put_in_hinge (the paper's Rotate): fruits into the hinged box, lid closed over them."""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from nesycr.env.config import SubtaskConfig
from nesycr.env.objects import HINGE_CLOSED, HINGE_OPEN, Placed, assembly_aabb, fruit, hinge_box
from nesycr.env.rules import FLOOR_TOP
from nesycr.env.tasks.base import Offset, Task, check_counts, ground, reflect

FRUIT_COUNTS = (1, 2, 3)
FRUIT_POOL = ("apple", "orange", "lemon")
LID_JOINT = "hinge_lid/joint"
INSTRUCTION = "Put the fruits into the hinged box and close its lid."


@dataclass(frozen=True, kw_only=True)
class HingeTask(Task):
    body: str = "hinge_body"
    lid: str = "hinge_lid"
    handle: str = "hinge_handle"
    lid_starts_closed: bool = False
    fruit_on_lid: str | None = None
    """The fruit resting on the closed lid at obst_level 2: it must be moved before opening."""
    is_reflected: bool = False

    def container_for(self, obj: str) -> str:
        return self.body

    @property
    def reflected(self) -> bool:
        return self.is_reflected

    @property
    def obstacles(self) -> tuple[str, ...]:
        return (self.fruit_on_lid,) if self.fruit_on_lid else ()

    @property
    def closure(self) -> tuple[str, str]:
        return ("hinge", self.lid)


def build_hinge(config: SubtaskConfig, offset: Offset) -> HingeTask:
    ox, oy = offset
    n = check_counts(config, FRUIT_COUNTS)
    mirrored = oy < 0
    bx, by, _ = reflect((ox, oy - 0.02, 0.0), offset) if mirrored else (ox, oy - 0.02, 0.0)
    lid = HINGE_CLOSED if config.obst_level >= 1 else HINGE_OPEN
    box = ground(Placed(hinge_box(), (bx, by, 0.0), group="hinge", joint_values={LID_JOINT: lid}), FLOOR_TOP)
    rng = random.Random(config.variant)
    slots = [oy - 0.08, oy, oy + 0.08]
    rng.shuffle(slots)
    names = rng.sample(FRUIT_POOL, n)
    fruits = {}
    for i, name in enumerate(names):
        yaw = rng.uniform(-10.0, 10.0) + (180.0 if mirrored else 0.0)
        fruits[name] = ground(
            Placed(fruit(name), (ox - 0.14, slots[i], 0.5), math.radians(yaw), free=True), FLOOR_TOP
        )
    on_lid = None
    if config.obst_level >= 2:
        on_lid = random.Random(config.variant).choice(names)
        fruits[on_lid] = ground(fruits[on_lid], float(assembly_aabb(box)[1, 2]), xy=(bx, by))
    return HingeTask(
        config=config,
        offset=offset,
        placed=(box, *fruits.values()),
        goal_objects=tuple(names),
        instruction=INSTRUCTION,
        lid_starts_closed=config.obst_level >= 1,
        fruit_on_lid=on_lid,
        is_reflected=mirrored,
    )
