"""The benchmark's vocabulary, shared by every layer: tasks, axes, densities, categories, budgets.

An episode belongs to one cell of the paper's grid (Table 2): a domain-gap axis and a task
density. The axis decides the table's row (its category) and, with the density, the
exploration budget of Table 5; the density fixes how many subtasks an episode has and how
many objects each holds. A config file `<axis>_<density>.json` names its cell; `Cell.parse`
reads such a name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

from nesycr.errors import ConfigError

TaskName = Literal["pick_place", "sweep", "put_in_hinge", "put_in_prismatic"]
TASK_NAMES: tuple[TaskName, ...] = ("pick_place", "sweep", "put_in_hinge", "put_in_prismatic")

SINGLE_AXES: tuple[str, ...] = ("obst", "affo", "grip", "vacu")
"""obst: obstacles added in the target; affo: removed; grip: gripper to suction; vacu: the reverse."""
COMBINATION = "comb"
AXES: tuple[str, ...] = (*SINGLE_AXES, COMBINATION)
DENSITIES: tuple[str, ...] = ("low", "medium", "high")
DENSITY_LABEL: Mapping[str, str] = {"low": "Low", "medium": "Medium", "high": "High"}

SUBTASKS_PER_DENSITY: Mapping[str, int] = {"low": 2, "medium": 3, "high": 4}
MULTI_LEVEL_PER_DENSITY: Mapping[str, int] = {"low": 0, "medium": 1, "high": 2}

AXIS_CATEGORY: Mapping[str, str] = {
    "obst": "Obstruction & Affordance",
    "affo": "Obstruction & Affordance",
    "grip": "Kinematic & Gripper",
    "vacu": "Kinematic & Gripper",
    "comb": "Combination",
}
CATEGORIES: tuple[str, ...] = ("Obstruction & Affordance", "Kinematic & Gripper", "Combination")

_BASE_BUDGET: Mapping[str, int] = {COMBINATION: 15, **{axis: 10 for axis in SINGLE_AXES}}


@dataclass(frozen=True)
class Cell:
    """One cell of the grid: a domain-gap axis and a task density, both checked on construction."""

    axis: str
    density: str

    def __post_init__(self) -> None:
        if self.axis not in AXES:
            raise ConfigError(f"unknown axis {self.axis!r}: use one of {', '.join(AXES)}")
        if self.density not in DENSITIES:
            raise ConfigError(f"unknown density {self.density!r}: use one of {', '.join(DENSITIES)}")

    @classmethod
    def parse(cls, name: str) -> Cell:
        """`obst_low` -> Cell("obst", "low"); any other form is an error that shows the expected one."""
        axis, _, density = name.partition("_")
        if axis not in AXES or density not in DENSITIES:
            raise ConfigError(
                f"{name!r} is not '<axis>_<density>' with axis in {', '.join(AXES)} "
                f"and density in {', '.join(DENSITIES)}"
            )
        return cls(axis, density)

    @property
    def name(self) -> str:
        return f"{self.axis}_{self.density}"

    @property
    def category(self) -> str:
        """The row of the paper's Table 1 this cell is reported in."""
        return AXIS_CATEGORY[self.axis]

    @property
    def exploration_budget(self) -> int:
        """Table 5: 10 (low/medium) and 20 (high) on a single axis; 15 and 30 for the combination axis."""
        base = _BASE_BUDGET[self.axis]
        return 2 * base if self.density == "high" else base
