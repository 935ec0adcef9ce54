"""The scripted expert: completes every subtask of a scene through the primitive API alone.

It plays the role of the demonstrator of the paper's benchmark (facts §3, "Expert demo"):
each subtask's script reads positions and sizes through the API's perception calls, takes
from the task only what a person would be told (which objects go where, what starts in the
way), and acts with the calls that fit the robot. A refused or impossible call raises, and
the expert stops there: the recorder marks such a run failed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from nesycr.env.experts.hand import Hand, Primitives
from nesycr.env.experts.hinge import solve_hinge
from nesycr.env.experts.pick_place import solve_pick_place
from nesycr.env.experts.prismatic import solve_prismatic
from nesycr.env.experts.sweep import solve_sweep
from nesycr.env.tasks.base import Task
from nesycr.env.tasks.hinge import HingeTask
from nesycr.env.tasks.pick_place import PickPlaceTask
from nesycr.env.tasks.prismatic import PrismaticTask
from nesycr.env.tasks.sweep import SweepTask
from nesycr.errors import EnvError


def run_expert(api: Primitives, tasks: Sequence[Task], rng: np.random.Generator) -> None:
    """Solve the subtasks in config order; `rng` draws the only random choices (drop jitter)."""
    hand = Hand(api)
    for task in tasks:
        solve_task(hand, task, rng)


def solve_task(hand: Hand, task: Task, rng: np.random.Generator) -> None:
    if isinstance(task, PickPlaceTask):
        solve_pick_place(hand, task)
    elif isinstance(task, SweepTask):
        solve_sweep(hand, task)
    elif isinstance(task, HingeTask):
        solve_hinge(hand, task)
    elif isinstance(task, PrismaticTask):
        solve_prismatic(hand, task, rng)
    else:
        raise EnvError(f"the expert has no script for subtask {task.name!r} ({type(task).__name__})")
