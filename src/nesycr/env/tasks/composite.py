"""The composite episode: subtask offsets, the joined instruction, and latched results.

Offsets come from `Random(episode_id)`: the two near ("low") slots are shuffled, then the
two far ("high") ones; put_in tasks take the next far slot, the others the next near slot
or, once those are used, a far one. The composite result lists subtask outcomes in the
order they resolved; goals are ordered by the step at which each was achieved.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType

from nesycr.env.config import SubtaskConfig
from nesycr.env.interfaces import WorldView
from nesycr.env.tasks.base import GoalEvent, Offset, Outcome, SubtaskTracker, Task
from nesycr.env.tasks.hinge import build_hinge
from nesycr.env.tasks.pick_place import build_pick_place
from nesycr.env.tasks.prismatic import build_prismatic
from nesycr.env.tasks.sweep import build_sweep
from nesycr.errors import ConfigError

LOW_OFFSETS: tuple[Offset, ...] = ((0.35, 0.2), (0.35, -0.2))
HIGH_OFFSETS: tuple[Offset, ...] = ((0.65, 0.2), (0.65, -0.2))
FAR_TASKS = frozenset({"put_in_hinge", "put_in_prismatic"})

TASK_BUILDERS: Mapping[str, Callable[[SubtaskConfig, Offset], Task]] = MappingProxyType(
    {
        "pick_place": build_pick_place,
        "sweep": build_sweep,
        "put_in_hinge": build_hinge,
        "put_in_prismatic": build_prismatic,
    }
)


def composite_offsets(subtasks: Sequence[SubtaskConfig], episode_id: int) -> tuple[Offset, ...]:
    """One offset per subtask, in config order."""
    rng = random.Random(episode_id)
    low, high = list(LOW_OFFSETS), list(HIGH_OFFSETS)
    rng.shuffle(low)
    rng.shuffle(high)
    out: list[Offset] = []
    for sub in subtasks:
        pool = high if sub.task in FAR_TASKS or not low else low
        if not pool:
            raise ConfigError(
                f"episode {episode_id}: no table slot left for {sub.task}; at most two put_in tasks "
                f"and four subtasks fit ({[s.task for s in subtasks]})"
            )
        out.append(pool.pop(0))
    return tuple(out)


def build_tasks(subtasks: Sequence[SubtaskConfig], episode_id: int) -> tuple[Task, ...]:
    names = [s.task for s in subtasks]
    if len(set(names)) != len(names):
        raise ConfigError(f"episode {episode_id}: subtask types repeat in {names}; each may appear once")
    offsets = composite_offsets(subtasks, episode_id)
    return tuple(TASK_BUILDERS[s.task](s, off) for s, off in zip(subtasks, offsets, strict=True))


def composite_instruction(tasks: Sequence[Task]) -> str:
    return " ".join(t.instruction for t in tasks)


def goal_label(tasks: Sequence[Task]) -> tuple[str, ...]:
    """The canonical goal order: each subtask's label, in config order."""
    return tuple(g for t in tasks for g in t.goal_label)


class CompositeTracker:
    """Runs every subtask's check; call `update` every CHECK_INTERVAL steps and `finalize` at the end."""

    def __init__(self, tasks: Sequence[Task]) -> None:
        self.tasks = tuple(tasks)
        self._trackers = tuple(SubtaskTracker(t) for t in self.tasks)
        self._resolved: list[tuple[str, Outcome]] = []

    def update(self, world: WorldView) -> bool:
        """One check of every pending subtask; True once all have resolved."""
        for task, tracker in zip(self.tasks, self._trackers, strict=True):
            if tracker.outcome is None:
                outcome = tracker.update(world)
                if outcome is not None:
                    self._resolved.append((task.name, outcome))
        return self.done

    @property
    def done(self) -> bool:
        return len(self._resolved) == len(self.tasks)

    def finalize(self) -> tuple[tuple[str, Outcome], ...]:
        """Pending subtasks fail, appended in config order after those that resolved."""
        for task, tracker in zip(self.tasks, self._trackers, strict=True):
            if tracker.outcome is None:
                self._resolved.append((task.name, tracker.finalize()))
        return self.resolved

    @property
    def resolved(self) -> tuple[tuple[str, Outcome], ...]:
        """(subtask, outcome) in the order the subtasks resolved."""
        return tuple(self._resolved)

    @property
    def results(self) -> tuple[Outcome, ...]:
        return tuple(o for _, o in self._resolved)

    @property
    def goal_events(self) -> tuple[GoalEvent, ...]:
        """Achieved goals with their steps, sorted by step; ties keep config order."""
        events = [e for tr in self._trackers for e in tr.goal_events]
        return tuple(sorted(events, key=lambda e: e[1]))

    @property
    def goal_sequence(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.goal_events)

    @property
    def goal_label(self) -> tuple[str, ...]:
        return goal_label(self.tasks)
