"""What a scenario seed varies, so that every seed is a scenario of its own.

Seed 0 is the reference layout exactly. Every other seed, on both sides of an episode:

* moves each subtask's whole layout by up to `TASK_SHIFT` in x and y (all its objects
  together, so what rests on or in what stays so);
* moves each free object by up to `OBJECT_SHIFT` more in x and y (a stack of cubes as one,
  so the stack stays a stack) and turns it by up to `OBJECT_TURN` about the vertical;
* scales each free object's sliding friction and mass by a factor in `FRICTION_SCALE` and
  `MASS_SCALE`.

Every draw is uniform and comes from a generator keyed by (seed, episode id, object name),
so an object that appears in the source and the target moves the same way in both, and a
seed reruns bit for bit. A varied layout that breaks a layout rule is drawn again, up to
`ATTEMPTS` times, then the seed falls back to the reference layout of that subtask: the
layout checker decides, so a seed never yields an invalid scene.
"""

from __future__ import annotations

import dataclasses
import math
import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from nesycr.env.objects import Placed
from nesycr.env.tasks.base import Task
from nesycr.env.tasks.pick_place import PickPlaceTask

TASK_SHIFT = 0.004
"""Metres: how far a whole subtask may move in x and in y."""
OBJECT_SHIFT = 0.002
"""Metres: how far each free object may move further in x and in y."""
OBJECT_TURN = math.radians(4.0)
"""How far each free object may turn about the vertical."""
FRICTION_SCALE = (0.85, 1.15)
MASS_SCALE = (0.85, 1.15)
ATTEMPTS = 8

REFERENCE_SEED = 0


@dataclass(frozen=True)
class PhysicsScales:
    """Per free object: factors on its sliding friction and its mass (absent: 1)."""

    friction: Mapping[str, float]
    mass: Mapping[str, float]


NO_SCALES = PhysicsScales({}, {})


def _rng(seed: int, episode_id: int, key: str, attempt: int = 0) -> random.Random:
    return random.Random(f"nesycr-variation/{seed}/{episode_id}/{key}/{attempt}")


def _uniform_xy(rng: random.Random, half: float) -> tuple[float, float]:
    return rng.uniform(-half, half), rng.uniform(-half, half)


def _stack_roots(task: Task) -> dict[str, str]:
    """For each free object, the object whose shift it follows: the bottom of its stack, or itself."""
    follow: dict[str, str] = {}
    if isinstance(task, PickPlaceTask) and task.stack:
        follow.update({name: task.stack[0] for name in task.stack})
    return follow


def _varied(task: Task, seed: int, episode_id: int, attempt: int) -> Task:
    shift = _uniform_xy(_rng(seed, episode_id, f"task:{task.name}", attempt), TASK_SHIFT)
    follow = _stack_roots(task)
    own: dict[str, tuple[float, float, float]] = {}
    for placed in task.placed:
        name = placed.root.name
        if placed.free:
            rng = _rng(seed, episode_id, name, attempt)
            dx, dy = _uniform_xy(rng, OBJECT_SHIFT)
            own[name] = (dx, dy, rng.uniform(-OBJECT_TURN, OBJECT_TURN))
    moved: list[Placed] = []
    for placed in task.placed:
        name = placed.root.name
        x, y, z = placed.pos
        dx, dy, turn = shift[0], shift[1], 0.0
        if placed.free:
            lead = own[follow.get(name, name)]
            dx, dy, turn = dx + lead[0], dy + lead[1], own[name][2]
        moved.append(dataclasses.replace(placed, pos=(x + dx, y + dy, z), yaw=placed.yaw + turn))
    return dataclasses.replace(task, placed=tuple(moved))


def vary_tasks(
    tasks: Sequence[Task], seed: int, episode_id: int, valid: Callable[[Sequence[Task]], bool]
) -> tuple[Task, ...]:
    """The subtasks as seed `seed` places them; `valid` is the layout checker's verdict on a layout."""
    if seed == REFERENCE_SEED:
        return tuple(tasks)
    chosen = list(tasks)
    for index, task in enumerate(tasks):
        for attempt in range(ATTEMPTS):
            candidate = _varied(task, seed, episode_id, attempt)
            trial = [*chosen[:index], candidate, *chosen[index + 1 :]]
            if valid(trial):
                chosen[index] = candidate
                break
    return tuple(chosen)


def physics_scales(tasks: Sequence[Task], seed: int, episode_id: int) -> PhysicsScales:
    """Friction and mass factors of every free object under `seed` (none for the reference seed)."""
    if seed == REFERENCE_SEED:
        return NO_SCALES
    friction: dict[str, float] = {}
    mass: dict[str, float] = {}
    for task in tasks:
        for placed in task.placed:
            if placed.free:
                rng = _rng(seed, episode_id, f"physics:{placed.root.name}")
                friction[placed.root.name] = rng.uniform(*FRICTION_SCALE)
                mass[placed.root.name] = rng.uniform(*MASS_SCALE)
    return PhysicsScales(friction, mass)


def describe() -> str:
    """One line for reports: what a seed other than 0 varies, with the tolerances."""
    return (
        f"seed 0 is the reference layout; other seeds move each subtask by up to {1000 * TASK_SHIFT:.0f} mm "
        f"and each free object by up to {1000 * OBJECT_SHIFT:.0f} mm more in x and y, turn it by up to "
        f"{math.degrees(OBJECT_TURN):.0f} deg, and scale its friction by {FRICTION_SCALE[0]}-{FRICTION_SCALE[1]} "
        f"and its mass by {MASS_SCALE[0]}-{MASS_SCALE[1]}"
    )
