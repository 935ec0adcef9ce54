"""What a demonstration is: keyframes with object states and symbolic states, and the expert's outcome.

A demonstration is what the scripted expert leaves behind in one side (source or target)
of one episode: a keyframe at reset and one after every successful primitive call, each
with the object states, the observer's symbolic state and (optionally) the three views
plus their name-tagged copies. The expert's outcome travels with it: a run that raised or
left a subtask short is marked failed, with the reason, and can never pass for a good one.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide
from nesycr.env.film import FilmTrack
from nesycr.errors import DemonstrationError
from nesycr.symbolic.atoms import State

RESET_ACTION = "reset"

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class ObjectState:
    """Where one object is: its AABB centre and box, and its joint value for lids and drawers."""

    pos: Vec3
    bbox: tuple[Vec3, Vec3]
    joint: float | None = None


@dataclass(frozen=True)
class Keyframe:
    """The world right after one primitive call (or at reset, index 0)."""

    index: int
    action: str
    """The call as Python text, e.g. "move_gripper_to('red_cube', depth=0.015)"; "reset" for index 0."""
    sim_step: int
    objects: Mapping[str, ObjectState]
    state: State
    images: Mapping[str, Path] = field(default_factory=dict)
    """View name ("top", "top_tagged", ...) to the PNG file; empty when recorded without images."""

    def png(self, view: str, *, tagged: bool = False) -> bytes:
        key = f"{view}_tagged" if tagged else view
        if key not in self.images:
            raise DemonstrationError(
                f"keyframe {self.index} has no {key!r} image (it has {sorted(self.images)}): "
                "record the demonstration with images (render=True)"
            )
        return self.images[key].read_bytes()


@dataclass(frozen=True)
class ExpertResult:
    """How the expert's run ended, as the success checks saw it."""

    success: bool
    """Every subtask full_success and no error: only then is the demonstration a good one."""
    subtask_results: tuple[tuple[str, str], ...]
    """(task, outcome) in the order the subtasks resolved; outcome full_success/partial_success/fail."""
    goal_label: tuple[str, ...]
    goal_sequence: tuple[str, ...]
    error: str | None
    sim_steps: int
    sim_seconds: float
    wall_seconds: float


@dataclass(frozen=True)
class Demonstration:
    """The expert's run in one side of one episode: keyframes, outcome and where it came from."""

    instruction: str
    objects: tuple[str, ...]
    keyframes: tuple[Keyframe, ...]
    result: ExpertResult
    config: ScenarioSide
    config_name: str | None = None
    """The config file the episode came from (e.g. "obst_low"), None for a hand-made side."""
    views: tuple[str, ...] = ()
    film: FilmTrack | None = field(default=None, repr=False, compare=False)
    """The run's states at the film rate, with one mark per keyframe, when it was recorded for a film."""

    @property
    def embodiment(self) -> Embodiment:
        return self.config.embodiment

    @property
    def states(self) -> tuple[State, ...]:
        return tuple(k.state for k in self.keyframes)

    @property
    def actions(self) -> tuple[str, ...]:
        """The primitive calls, one per transition between consecutive keyframes."""
        return tuple(k.action for k in self.keyframes[1:])
