"""The four benchmark subtasks, their composite, and success tracking."""

from nesycr.env.tasks.base import Outcome, SubtaskTracker, Task
from nesycr.env.tasks.composite import CompositeTracker, build_tasks, composite_instruction, goal_label
from nesycr.env.tasks.hinge import HingeTask
from nesycr.env.tasks.pick_place import PickPlaceTask
from nesycr.env.tasks.prismatic import PrismaticTask
from nesycr.env.tasks.sweep import SweepTask

__all__ = [
    "CompositeTracker",
    "HingeTask",
    "Outcome",
    "PickPlaceTask",
    "PrismaticTask",
    "SubtaskTracker",
    "SweepTask",
    "Task",
    "build_tasks",
    "composite_instruction",
    "goal_label",
]
