"""What every subtask shares: its layout as data, the success test, and latching trackers.

A `Task` is a frozen description (objects placed, goal objects in canonical order, what
the expert needs). A `SubtaskTracker` is the one mutable thing: it latches each goal
object the first time it is placed and the subtask's outcome the first time it resolves,
recording the simulation step of every goal, as the reference does every 30 steps.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

from nesycr.env.config import SubtaskConfig
from nesycr.env.geometry import Vec3
from nesycr.env.interfaces import WorldView
from nesycr.env.objects import Placed, root_aabb
from nesycr.env.rules import GROUND_CLEARANCE, joint_closed, placed_in
from nesycr.errors import EnvError

Offset = tuple[float, float]


class Outcome(StrEnum):
    FULL_SUCCESS = "full_success"
    PARTIAL_SUCCESS = "partial_success"
    FAIL = "fail"

    @property
    def succeeded(self) -> bool:
        """Partial success counts as success (the paper's SR), only full respects the goal order."""
        return self is not Outcome.FAIL


@dataclass(frozen=True, kw_only=True)
class Task(ABC):
    """One subtask placed at its composite offset."""

    config: SubtaskConfig
    offset: Offset
    placed: tuple[Placed, ...]
    """Objects in the reference's insertion order (assemblies expand parent first)."""
    goal_objects: tuple[str, ...]
    """Objects to place, in the canonical goal order."""
    instruction: str
    ordered: bool = True
    """Whether placing the goal objects out of order gives partial instead of full success."""

    @property
    def name(self) -> str:
        return self.config.task

    @property
    def reflected(self) -> bool:
        return False

    @abstractmethod
    def container_for(self, obj: str) -> str:
        """The container a goal object must end up in."""

    def object_placed(self, world: WorldView, obj: str) -> bool:
        return placed_in(world, obj, self.container_for(obj))

    @property
    def obstacles(self) -> tuple[str, ...]:
        """Objects in the way at the start (stacked cubes, misplaced pieces, a loaded lid, an open top drawer)."""
        return ()

    @property
    def closure(self) -> tuple[str, str] | None:
        """(goal name, joint link) that must end closed, for the put_in tasks; None otherwise."""
        return None

    def closure_holds(self, world: WorldView) -> bool:
        return self.closure is None or joint_closed(world, self.closure[1])

    @property
    def goal_label(self) -> tuple[str, ...]:
        extra = (self.closure[0],) if self.closure else ()
        return (*self.goal_objects, *extra)

    @property
    def object_names(self) -> tuple[str, ...]:
        return tuple(link.name for p in self.placed for link in p.root.walk())


GoalEvent = tuple[str, int]


class SubtaskTracker:
    """Latches per-object satisfaction and the outcome of one subtask."""

    def __init__(self, task: Task) -> None:
        self.task = task
        self._satisfied: dict[str, int] = {}
        self._closure_step: int | None = None
        self._outcome: Outcome | None = None

    @property
    def outcome(self) -> Outcome | None:
        return self._outcome

    def update(self, world: WorldView) -> Outcome | None:
        """Run the check once; returns the outcome once resolved (and forever after)."""
        if self._outcome is not None:
            return self._outcome
        step = world.step_count
        for obj in self.task.goal_objects:
            if obj not in self._satisfied and self.task.object_placed(world, obj):
                self._satisfied[obj] = step
        if len(self._satisfied) < len(self.task.goal_objects) or not self.task.closure_holds(world):
            return None
        if self.task.closure is not None:
            self._closure_step = step
        in_order = tuple(self._satisfied) == self.task.goal_objects
        full = in_order or not self.task.ordered
        self._outcome = Outcome.FULL_SUCCESS if full else Outcome.PARTIAL_SUCCESS
        return self._outcome

    def finalize(self) -> Outcome:
        """The end of an episode: a subtask still pending fails."""
        if self._outcome is None:
            self._outcome = Outcome.FAIL
        return self._outcome

    @property
    def goal_events(self) -> tuple[GoalEvent, ...]:
        """Each achieved goal with its step; the closure goal (the lid or drawer closed with every
        object inside) counts when it first holds after the last object went in."""
        events = list(self._satisfied.items())
        if self.task.closure is not None and self._closure_step is not None:
            events.append((self.task.closure[0], self._closure_step))
        return tuple(events)


def ground(placed: Placed, support_top: float, xy: tuple[float, float] | None = None) -> Placed:
    """Lift (or lower) the object so its AABB bottom sits GROUND_CLEARANCE above `support_top`;
    with `xy`, move it there first."""
    x, y, z = placed.pos
    if xy is not None:
        x, y = xy
    bottom = float(root_aabb(placed)[0, 2]) - z
    return placed.moved((x, y, support_top + GROUND_CLEARANCE - bottom))


def top_of(placed: Placed) -> float:
    return float(root_aabb(placed)[1, 2])


def reflect(pos: Vec3, offset: Offset) -> Vec3:
    """Half-turn about the vertical through the offset, for put_in tasks at oy < 0."""
    return (2 * offset[0] - pos[0], 2 * offset[1] - pos[1], pos[2])


def check_counts(config: SubtaskConfig, counts: Sequence[int]) -> int:
    if not 0 <= config.multi_level < len(counts):
        raise EnvError(f"{config.task}: multi_level {config.multi_level} outside 0..{len(counts) - 1}")
    return counts[config.multi_level]
