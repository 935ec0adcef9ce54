"""put_in_prismatic (the paper's Slide): cylinders into the bottom drawer, drawer closed."""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from nesycr.env.config import SubtaskConfig
from nesycr.env.objects import COLOURS, Placed, cabinet, cylinder
from nesycr.env.rules import FLOOR_TOP
from nesycr.env.tasks.base import Offset, Task, check_counts, ground, reflect

CYLINDER_COUNTS = (1, 2, 3)
DRAWER_JOINTS = {"bottom": "bottom_drawer/joint", "top": "top_drawer/joint"}
DRAWER_VALUES = ((0.12, 0.0), (0.0, 0.0), (0.0, 0.12))
"""Initial [bottom, top] drawer travel per obst_level: bottom open; both closed; top open."""
SPAWN_Z = 0.815
INSTRUCTION = "Put all the cylinders into the bottom drawer and close it."


@dataclass(frozen=True, kw_only=True)
class PrismaticTask(Task):
    body: str = "drawer_body"
    drawer: str = "bottom_drawer"
    handle: str = "bottom_drawer_handle"
    top_drawer: str = "top_drawer"
    top_handle: str = "top_drawer_handle"
    open_direction: str = "left"
    """Primitive-API direction that pulls a drawer out ("left" = -y); closing is the other one."""
    is_reflected: bool = False

    def container_for(self, obj: str) -> str:
        return self.drawer

    @property
    def reflected(self) -> bool:
        return self.is_reflected

    @property
    def obstacles(self) -> tuple[str, ...]:
        return (self.top_drawer,) if self.top_starts_open else ()

    @property
    def close_direction(self) -> str:
        return "right" if self.open_direction == "left" else "left"

    @property
    def closure(self) -> tuple[str, str]:
        return (self.drawer, self.drawer)

    @property
    def top_starts_open(self) -> bool:
        return self.config.obst_level >= 2


def build_prismatic(config: SubtaskConfig, offset: Offset) -> PrismaticTask:
    ox, oy = offset
    n = check_counts(config, CYLINDER_COUNTS)
    mirrored = oy < 0
    cx, cy, _ = reflect((ox, oy + 0.05, 0.0), offset) if mirrored else (ox, oy + 0.05, 0.0)
    bottom, top = DRAWER_VALUES[config.obst_level]
    cab = ground(
        Placed(
            cabinet(),
            (cx, cy, 0.0),
            math.radians(270.0 if mirrored else 90.0),
            group="drawer",
            joint_values={DRAWER_JOINTS["bottom"]: bottom, DRAWER_JOINTS["top"]: top},
        ),
        FLOOR_TOP,
    )
    rng = random.Random(config.variant)
    points = [
        (cx + 0.055 * math.cos(math.radians(a)), cy + 0.055 * math.sin(math.radians(a)))
        for a in (45.0, 135.0, 225.0, 315.0)
    ]
    rng.shuffle(points)
    colours = list(COLOURS)
    rng.shuffle(colours)
    yaws = [rng.uniform(-45.0, 45.0) + (180.0 if mirrored else 0.0) for _ in range(4)]
    cylinders = [
        Placed(cylinder(colours[i]), (*points[i], SPAWN_Z), math.radians(yaws[i]), free=True)
        for i in range(n)
    ]
    return PrismaticTask(
        config=config,
        offset=offset,
        placed=(cab, *cylinders),
        goal_objects=tuple(c.root.name for c in cylinders),
        instruction=INSTRUCTION,
        open_direction="right" if mirrored else "left",
        is_reflected=mirrored,
    )
