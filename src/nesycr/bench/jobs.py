"""An episode to run: which config, which side's seed, which method and reasoner."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from nesycr.bench.results import episode_key


class EpisodeJob(BaseModel):
    """Plain data, so a job crosses to a worker process and into a run's settings file."""

    model_config = ConfigDict(frozen=True)

    config_name: str
    episode: dict[str, Any]
    """The episode as in the reference JSON format (episode_id, source/target subtasks, ee_type)."""
    seed: int = 0
    method: str = "nesycr"
    reasoner: str = "offline"
    reasoner_options: dict[str, Any] = Field(default_factory=dict)
    demo_dir: str | None = None
    """Where source demonstrations are cached; recorded on first use."""
    rename_objects: bool = False
    """Show the method only aliases of the object names (see `nesycr.bench.renaming`)."""
    artifacts_dir: str | None = None
    """Where the episode writes its specification, program and images; None writes nothing."""

    @property
    def episode_id(self) -> int:
        return int(self.episode["episode_id"])

    @property
    def key(self) -> str:
        return episode_key(self.config_name, self.episode_id, self.seed, self.method)
