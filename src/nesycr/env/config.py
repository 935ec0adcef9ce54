"""Episode configurations in the reference's JSON format, validated at the edge.

A config file is a list of episodes; each names its source and target subtasks and,
optionally, `ee_type`: the SOURCE robot's end effector. The target robot has the other one;
without `ee_type` both sides use the gripper. The file's grid cell (axis and density) is
given by the caller, or read from a name `<axis>_<density>.json`, or else inferred from
what its episodes change between source and target.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from nesycr.embodiment import Embodiment
from nesycr.errors import ConfigError
from nesycr.vocabulary import COMBINATION, SUBTASKS_PER_DENSITY, Cell, TaskName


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
        reference appends it to the source states then); pass `embodiment_atom` to decide
        otherwise, or use `scenario` for the benchmark's rule.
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

    def scenario(self, side: Side, seed: int, cell: Cell) -> ScenarioSide:
        """`side` with the reference's rule for the embodiment atom: a combination target always shows it."""
        atom = self.embodiment_changes or (side is Side.TARGET and cell.axis == COMBINATION)
        return self.side(side, seed, embodiment_atom=atom)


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
    cell: Cell
    episodes: tuple[EpisodeConfig, ...]

    def episode(self, episode_id: int) -> EpisodeConfig:
        for ep in self.episodes:
            if ep.episode_id == episode_id:
                return ep
        ids = [e.episode_id for e in self.episodes]
        raise ConfigError(f"{self.name}: no episode_id {episode_id}; the file has {ids}")

    def scenario(self, episode_id: int, side: Side, seed: int = 0) -> ScenarioSide:
        return self.episode(episode_id).scenario(side, seed, self.cell)


def _episode_axis(episode: EpisodeConfig) -> str | None:
    """The axis one episode's changes point to; None when it changes nothing."""
    pairs = list(zip(episode.source_subtasks, episode.target_subtasks, strict=False))
    added = any(t.obst_level > s.obst_level for s, t in pairs)
    removed = any(t.obst_level < s.obst_level for s, t in pairs)
    if episode.ee_type is not None:
        if added or removed:
            return COMBINATION
        return "grip" if episode.ee_type is Embodiment.GRIPPER else "vacu"
    if added and removed:
        return COMBINATION
    return "obst" if added else "affo" if removed else None


def infer_cell(episodes: tuple[EpisodeConfig, ...], *, source: str) -> Cell:
    """The grid cell a file's episodes belong to: density from the subtask count, axis from what changes.

    Episodes that point to different axes make a combination file, as the reference's
    comb files mix obstacle changes and end-effector swaps.
    """
    by_count = {count: density for density, count in SUBTASKS_PER_DENSITY.items()}
    counts = {len(ep.target_subtasks) for ep in episodes}
    axes = {axis for axis in map(_episode_axis, episodes) if axis is not None}
    hint = "name the file <axis>_<density>.json or pass its category (e.g. --category obst_low)"
    if len(counts) != 1 or next(iter(counts)) not in by_count:
        raise ConfigError(
            f"{source}: cannot tell the density: episodes have {sorted(counts)} target subtasks "
            f"(low/medium/high have 2/3/4); {hint}"
        )
    if not axes:
        raise ConfigError(f"{source}: cannot tell the axis: no episode changes anything from source to target; {hint}")
    axis = next(iter(axes)) if len(axes) == 1 else COMBINATION
    return Cell(axis, by_count[next(iter(counts))])


def _location(loc: tuple[int | str, ...]) -> str:
    return ".".join(str(p) for p in loc) or "<root>"


def parse_config(data: object, *, name: str, source: str, cell: Cell | None = None) -> ConfigFile:
    """Validate decoded JSON; every error names the file, the episode (index and id) and the field.

    The grid cell is `cell` if given, else read from `name` if it has the form
    `<axis>_<density>`, else inferred from the episodes.
    """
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
    if not episodes:
        raise ConfigError(f"{source}: the file holds no episodes; a config file is a non-empty JSON list")
    if cell is None:
        try:
            cell = Cell.parse(name)
        except ConfigError:
            cell = infer_cell(tuple(episodes), source=source)
    return ConfigFile(name=name, cell=cell, episodes=tuple(episodes))


MAX_CONFIG_BYTES = 64 << 20
"""A config file larger than this is refused before it is read (the reference's largest is 60 kB)."""


def load_config_file(path: str | Path, *, cell: Cell | None = None) -> ConfigFile:
    p = Path(path)
    try:
        if p.is_file() and p.stat().st_size > MAX_CONFIG_BYTES:
            raise ConfigError(f"{p}: the config file is over {MAX_CONFIG_BYTES >> 20} MB; is it the right file?")
        text = p.read_text(encoding="utf-8")
    except OSError as err:
        raise ConfigError(f"{p}: cannot read the config file ({err.strerror}); check the path") from None
    except UnicodeDecodeError as err:
        raise ConfigError(
            f"{p}: the config file is not UTF-8 text (byte {err.start} is 0x{err.object[err.start]:02x}); "
            "save it as UTF-8 JSON"
        ) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise ConfigError(
            f"{p}: not valid JSON at line {err.lineno}, column {err.colno}: {err.msg}"
        ) from None
    except RecursionError:
        raise ConfigError(f"{p}: the JSON is nested too deeply to be a config file (a list of episodes)") from None
    except ValueError as err:
        raise ConfigError(f"{p}: the JSON cannot be read: {str(err).split(';')[0]}") from None
    return parse_config(data, name=p.stem, source=str(p), cell=cell)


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
