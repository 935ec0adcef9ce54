"""Which episodes a bench run covers: reference config files or our generated grid."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from nesycr.bench.grid import generate_grid, scenario_grid
from nesycr.bench.jobs import EpisodeJob, Video
from nesycr.env.config import ConfigFile, load_config_dir, load_config_file
from nesycr.errors import ConfigError
from nesycr.vocabulary import Cell


def load_configs(source: Path | None, *, grid_seed: int = 0, cell: Cell | None = None) -> tuple[ConfigFile, ...]:
    """A folder of `*.json` files, one file (in `cell` if given), or (None) our own grid."""
    if cell is not None and (source is None or source.is_dir()):
        raise ConfigError(f"a category ({cell.name}) applies to one config file, not to a folder or the grid")
    if source is None:
        return generate_grid(grid_seed)
    if source.is_dir():
        return load_config_dir(source)
    return (load_config_file(source, cell=cell),)


def episode_page_folder(root: Path, config: str, episode_id: int, seed: int, method: str) -> Path:
    """Where a bench run keeps the page of one failing episode (`nesycr report --html` links it)."""
    return root / config / f"episode_{episode_id}_seed_{seed}_{method}"


def plan_jobs(
    configs: Sequence[ConfigFile],
    *,
    seeds: Sequence[int],
    method: str,
    reasoner: str = "offline",
    reasoner_options: dict[str, Any] | None = None,
    demo_dir: Path | None = None,
    pages_dir: Path | None = None,
    video: Video = Video.OFF,
    perturbation: str | None = None,
    episodes: Sequence[int] | None = None,
) -> list[EpisodeJob]:
    """One job per (file, episode, seed), optionally only the given episode ids.

    With `pages_dir`, every episode that fails writes its page and files (and, with
    `video`, its films) into its own folder there: `episode_page_folder` names it.
    """
    wanted = set(episodes) if episodes is not None else None
    jobs: list[EpisodeJob] = []
    for scenario in scenario_grid(configs, seeds):
        if wanted is not None and scenario.episode.episode_id not in wanted:
            continue
        pages = None
        if pages_dir is not None:
            pages = episode_page_folder(
                pages_dir, scenario.config.name, scenario.episode.episode_id, scenario.seed, method
            )
        jobs.append(
            EpisodeJob(
                config_name=scenario.config.name,
                cell=scenario.config.cell,
                episode=scenario.episode,
                seed=scenario.seed,
                method=method,
                reasoner=reasoner,
                reasoner_options=dict(reasoner_options or {}),
                demo_dir=str(demo_dir) if demo_dir else None,
                artifacts_dir=str(pages) if pages is not None else None,
                failures_only=True,
                video=video,
                perturbation=perturbation,
            )
        )
    return jobs
