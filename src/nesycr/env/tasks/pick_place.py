"""pick_place: put the cubes into the toy box (3/4/5 cubes; obstacles stack 2 or 3 of them)."""

from __future__ import annotations

import itertools
import math
import random
from dataclasses import dataclass

from nesycr.env.config import SubtaskConfig
from nesycr.env.objects import COLOURS, Placed, cube, toy_box
from nesycr.env.rules import FLOOR_TOP
from nesycr.env.tasks.base import Offset, Task, check_counts, ground, top_of

CUBE_COUNTS = (3, 4, 5)
STACK_HEIGHTS = (0, 2, 3)
INSTRUCTION = "Put every cube into the toy box."


@dataclass(frozen=True, kw_only=True)
class PickPlaceTask(Task):
    container: str = "toy_box"
    stack: tuple[str, ...] = ()
    """Cubes stacked at the start, bottom first (empty at obst_level 0)."""

    def container_for(self, obj: str) -> str:
        return self.container

    @property
    def obstacles(self) -> tuple[str, ...]:
        return self.stack[1:]

    def covering(self, obj: str) -> tuple[str, ...]:
        """Cubes stacked on `obj` at the start, top first: what must be cleared before picking it."""
        if obj not in self.stack:
            return ()
        return tuple(reversed(self.stack[self.stack.index(obj) + 1 :]))


def build_pick_place(config: SubtaskConfig, offset: Offset) -> PickPlaceTask:
    """The reference's layout: the draws happen in this order from `Random(variant)`."""
    ox, oy = offset
    n = check_counts(config, CUBE_COUNTS)
    rng = random.Random(config.variant)
    box = ground(Placed(toy_box(), (ox + 0.05, oy + 0.1, 0.0)), FLOOR_TOP)
    cx, cy = ox + 0.05, oy - 0.1
    points = [
        (cx + 0.05 * math.cos(2 * math.pi * i / 5), cy + 0.05 * math.sin(2 * math.pi * i / 5))
        for i in range(5)
    ]
    rng.shuffle(points)
    colours = list(COLOURS)
    rng.shuffle(colours)
    yaws = [rng.uniform(-45.0, 45.0) for _ in range(5)]
    cubes = [
        ground(Placed(cube(colours[i]), (*points[i], 0.515), math.radians(yaws[i]), free=True), FLOOR_TOP)
        for i in range(n)
    ]
    height = min(STACK_HEIGHTS[config.obst_level], n)
    stack: tuple[str, ...] = ()
    if height >= 2:
        chosen = sorted(random.Random(config.variant).sample(range(n), height))
        for below, above in itertools.pairwise(chosen):
            support = cubes[below]
            cubes[above] = ground(cubes[above], top_of(support), xy=(support.pos[0], support.pos[1]))
        stack = tuple(cubes[i].root.name for i in chosen)
    return PickPlaceTask(
        config=config,
        offset=offset,
        placed=(box, *cubes),
        goal_objects=tuple(c.root.name for c in cubes),
        instruction=INSTRUCTION,
        stack=stack,
    )
