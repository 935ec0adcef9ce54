"""An episode to run: which episode of which grid cell, which seed, which method and reasoner."""

from __future__ import annotations

from enum import StrEnum
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator

from nesycr.bench.perturbation import parse_perturbation
from nesycr.bench.results import EpisodeResult, ErrorRecord, episode_key
from nesycr.env.config import ConfigFile, EpisodeConfig, ScenarioSide, Side
from nesycr.vocabulary import Cell


class Video(StrEnum):
    """Which episodes are filmed: none, every one (`nesycr run`), or those that fail (`bench --video failures`)."""

    OFF = "off"
    ON = "on"
    FAILURES = "failures"


class EpisodeJob(BaseModel):
    """Validated once where it is made; it crosses to a worker process as it is."""

    model_config = ConfigDict(frozen=True)

    config_name: str
    """The config file's name; with the episode id, seed and method it keys the result line."""
    cell: Cell
    """The grid cell (axis, density) the episode is judged and budgeted in."""
    episode: EpisodeConfig
    seed: int = 0
    method: str = "nesycr"
    reasoner: str = "offline"
    reasoner_options: dict[str, Any] = Field(default_factory=dict)
    demo_dir: str | None = None
    """Where source demonstrations are cached; recorded on first use."""
    rename_objects: bool = False
    """Show the method only aliases of the object names (see `nesycr.bench.renaming`)."""
    artifacts_dir: str | None = None
    """Where the episode writes its specification, program, images, films and page; None writes nothing."""
    failures_only: bool = False
    """Write to `artifacts_dir` only when the episode fails (the bench keeps a page per failure)."""
    video: Video = Video.OFF
    perturbation: str | None = None
    """`drop=R` or `noise=R`: the demonstration's scene graphs as the method sees them (Table 12)."""

    @field_validator("perturbation")
    @classmethod
    def _perturbation(cls, value: str | None) -> str | None:
        return None if value is None else str(parse_perturbation(value))

    @classmethod
    def of(cls, config: ConfigFile, episode: EpisodeConfig, **options: Any) -> EpisodeJob:
        """A job for one episode of a loaded config file; `options` are the other fields."""
        return cls(config_name=config.name, cell=config.cell, episode=episode, **options)

    @property
    def episode_id(self) -> int:
        return self.episode.episode_id

    @property
    def key(self) -> str:
        return episode_key(self.config_name, self.episode_id, self.seed, self.method)

    def side(self, side: Side) -> ScenarioSide:
        """The source or target scenario of this job's episode under its seed."""
        return self.episode.scenario(side, self.seed, self.cell)

    def result(self, **outcome: Any) -> EpisodeResult:
        """The episode's result line: this job's header plus `outcome`'s fields."""
        return EpisodeResult(
            config=self.config_name,
            episode_id=self.episode_id,
            seed=self.seed,
            method=self.method,
            reasoner=self.reasoner,
            axis=self.cell.axis,
            density=self.cell.density,
            n_subtasks=len(self.episode.target_subtasks),
            perturbation=self.perturbation or "",
            **outcome,
        )

    def failure(self, stage: str, kind: str, message: str, seconds: float = 0.0) -> EpisodeResult:
        """The line of an episode that ended in `stage` before it could produce its own."""
        return self.result(errors=(ErrorRecord(stage=stage, kind=kind, message=message),), timings={"total": seconds})
