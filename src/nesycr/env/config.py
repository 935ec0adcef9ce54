"""Episode configurations in the reference's JSON format, validated at the edge.

A config file `{axis}_{density}.json` is a list of episodes; each names its source and
target subtasks and, optionally, `ee_type`: the SOURCE robot's end effector. The target
robot has the other one; without `ee_type` both sides use the gripper.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from nesycr.embodiment import Embodiment
from nesycr.errors import ConfigError

TaskName = Literal["pick_place", "sweep", "put_in_hinge", "put_in_prismatic"]
TASK_NAMES: tuple[TaskName, ...] = ("pick_place", "sweep", "put_in_hinge", "put_in_prismatic")
AXES: tuple[str, ...] = ("obst", "affo", "grip", "vacu", "comb")
DENSITIES: tuple[str, ...] = ("low", "medium", "high")
SUBTASKS_PER_DENSITY = {"low": 2, "medium": 3, "high": 4}
MULTI_LEVEL_PER_DENSITY = {"low": 0, "medium": 1, "high": 2}


class SubtaskConfig(BaseModel):
    """One subtask: `variant` seeds its layout, `obst_level` 0-2 adds obstacles, `multi_level` 0-2 objects."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    task: TaskName
    variant: int = Field(ge=0)
    obst_level: int = Field(ge=0, le=2)
    multi_level: int = Field(ge=0, le=2)


class EpisodeConfig(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    episode_id: int = Field(ge=0)
    source_subtasks: tuple[SubtaskConfig, ...] = Field(min_length=1)
    target_subtasks: tuple[SubtaskConfig, ...] = Field(min_length=1)
    ee_type: Embodiment | None = None
    """The source robot's end effector, as in the reference; None means gripper on both sides."""

    @model_validator(mode="after")
    def _no_duplicate_tasks(self) -> EpisodeConfig:
        for side, subtasks in (
            ("source_subtasks", self.source_subtasks),
            ("target_subtasks", self.target_subtasks),
        ):
            names = [s.task for s in subtasks]
            if len(set(names)) != len(names):
                raise ValueError(f"{side} names a subtask twice ({names}); each task type may appear once")
        return self

    @property
    def source_embodiment(self) -> Embodiment:
        return self.ee_type or Embodiment.GRIPPER

    @property
    def target_embodiment(self) -> Embodiment:
        return self.ee_type.other if self.ee_type is not None else Embodiment.GRIPPER

    @property
    def embodiment_changes(self) -> bool:
        return self.ee_type is not None

    def side(self, side: Side, seed: int = 0, *, embodiment_atom: bool | None = None) -> ScenarioSide:
        """One side of the episode as a buildable scenario.

        The embodiment atom is on, by default, when the episode swaps end effectors (the
        reference appends it to the source states then, and sets it in the target for
        comb); pass `embodiment_atom` to decide otherwise.
        """
        src = side is Side.SOURCE
        return ScenarioSide(
            episode_id=self.episode_id,
            side=side,
            seed=seed,
            subtasks=self.source_subtasks if src else self.target_subtasks,
            embodiment=self.source_embodiment if src else self.target_embodiment,
            embodiment_atom=self.embodiment_changes if embodiment_atom is None else embodiment_atom,
        )


class Side(StrEnum):
    SOURCE = "source"
    TARGET = "target"


@dataclass(frozen=True)
class ScenarioSide:
    """What `build_scene` needs for one side of one episode: subtasks, robot, seed."""

    episode_id: int
    side: Side
    seed: int
    subtasks: tuple[SubtaskConfig, ...]
    embodiment: Embodiment
    embodiment_atom: bool


@dataclass(frozen=True)
class ConfigFile:
    name: str
    axis: str
    density: str
    episodes: tuple[EpisodeConfig, ...]

    def episode(self, episode_id: int) -> EpisodeConfig:
        for ep in self.episodes:
            if ep.episode_id == episode_id:
                return ep
        ids = [e.episode_id for e in self.episodes]
        raise ConfigError(f"{self.name}: no episode_id {episode_id}; the file has {ids}")

    def scenario(self, episode_id: int, side: Side, seed: int = 0) -> ScenarioSide:
        """As `EpisodeConfig.side`, plus the reference's rule: comb targets always show the ee atom."""
        ep = self.episode(episode_id)
        atom = ep.embodiment_changes or (side is Side.TARGET and self.axis == "comb")
        return ep.side(side, seed, embodiment_atom=atom)


def split_name(stem: str) -> tuple[str, str]:
    """`obst_low` -> ("obst", "low"); a name outside the grid is an error naming the choices."""
    axis, _, density = stem.partition("_")
    if axis not in AXES or density not in DENSITIES:
        raise ConfigError(
            f"config name {stem!r} is not '<axis>_<density>' with axis in {AXES} and density in {DENSITIES}"
        )
    return axis, density


def _location(loc: tuple[int | str, ...]) -> str:
    return ".".join(str(p) for p in loc) or "<root>"


def parse_config(data: object, *, name: str, source: str) -> ConfigFile:
    """Validate decoded JSON; every error names the file, the episode (index and id) and the field."""
    axis, density = split_name(name)
    if not isinstance(data, list):
        raise ConfigError(f"{source}: a config file is a JSON list of episodes, got {type(data).__name__}")
    episodes: list[EpisodeConfig] = []
    seen: dict[int, int] = {}
    for index, raw in enumerate(data):
        ident = raw.get("episode_id", "?") if isinstance(raw, dict) else "?"
        try:
            ep = EpisodeConfig.model_validate(raw)
        except ValidationError as err:
            first = err.errors()[0]
            raise ConfigError(
                f"{source}: episode #{index} (episode_id {ident}), field {_location(first['loc'])}: "
                f"{first['msg']} (got {first.get('input')!r}); fix that field and reload"
            ) from None
        if ep.episode_id in seen:
            raise ConfigError(
                f"{source}: episode #{index}, field episode_id: {ep.episode_id} repeats episode "
                f"#{seen[ep.episode_id]}; give each episode its own id"
            )
        seen[ep.episode_id] = index
        episodes.append(ep)
    return ConfigFile(name=name, axis=axis, density=density, episodes=tuple(episodes))


def load_config_file(path: str | Path) -> ConfigFile:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as err:
        raise ConfigError(f"{p}: cannot read the config file ({err.strerror}); check the path") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise ConfigError(
            f"{p}: not valid JSON at line {err.lineno}, column {err.colno}: {err.msg}"
        ) from None
    return parse_config(data, name=p.stem, source=str(p))


def load_config_dir(folder: str | Path) -> tuple[ConfigFile, ...]:
    """Every `*.json` in a folder, sorted by name; an empty folder is an error."""
    files = sorted(Path(folder).glob("*.json"))
    if not files:
        raise ConfigError(f"{folder}: no *.json config files found")
    return tuple(load_config_file(f) for f in files)


def dump_config(episodes: tuple[EpisodeConfig, ...]) -> str:
    """The reference's JSON format (4-space indent; ee_type only where set)."""
    rows = [ep.model_dump(mode="json", exclude_none=True) for ep in episodes]
    return json.dumps(rows, indent=4) + "\n"
