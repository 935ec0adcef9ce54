"""Our own generator of the paper's scenario grid (Table 2), in the reference's file format.

Fifteen files `{axis}_{density}.json`: the single axes obst, affo, grip and vacu hold
15/15/10 episodes (low/medium/high), comb holds 20/20/20; 220 configurations, and with
two seeds each the 440 scenarios of Table 2. A density fixes the number of subtasks
(2/3/4) and their `multi_level` (0/1/2); high always uses all four subtasks. What each
axis changes from source to target:

* obst: no obstacles in the source, obstacles (level 1 or 2) in the target;
* affo: the reverse, so the adapted plan must drop steps;
* grip: a gripper source and a suction target; vacu: the reverse; no obstacles;
* comb: obstacle changes in either direction per subtask, and an end-effector swap in
  7/8/11 of the 20 low/medium/high episodes, as in the reference files.

Source and target share subtasks, order and variants. Everything is drawn from one
`random.Random(seed)`, so a seed gives the same files on every machine.
"""

from __future__ import annotations

import random
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from nesycr.embodiment import Embodiment
from nesycr.env.config import ConfigFile, EpisodeConfig, SubtaskConfig, dump_config
from nesycr.errors import BenchError
from nesycr.vocabulary import (
    AXES,
    DENSITIES,
    MULTI_LEVEL_PER_DENSITY,
    SUBTASKS_PER_DENSITY,
    TASK_NAMES,
    Cell,
    TaskName,
)

EPISODES_PER_FILE: Mapping[str, Mapping[str, int]] = {
    **{axis: {"low": 15, "medium": 15, "high": 10} for axis in ("obst", "affo", "grip", "vacu")},
    "comb": {"low": 20, "medium": 20, "high": 20},
}
COMB_EE_SWAPS: Mapping[str, int] = {"low": 7, "medium": 8, "high": 11}
VARIANTS = range(4)
SEEDS: tuple[int, ...] = (0, 1)


@dataclass(frozen=True)
class Scenario:
    """One evaluation scenario: an episode of a config file under one seed."""

    config: ConfigFile
    episode: EpisodeConfig
    seed: int

    @property
    def key(self) -> tuple[str, int, int]:
        return (self.config.name, self.episode.episode_id, self.seed)


def draw_pair(rng: random.Random, axis: str, ee_swap: bool) -> tuple[int, int]:
    """(source, target) obst_level of one subtask."""
    level = rng.choice((1, 2))
    if axis == "obst":
        return (0, rng.choice((0, level)))
    if axis == "affo":
        return (rng.choice((0, level)), 0)
    if axis == "comb":
        pick = rng.choice(("same", "add", "remove") if not ee_swap else ("same", "same", "add", "remove"))
        return {"same": (0, 0), "add": (0, level), "remove": (level, 0)}[pick]
    return (0, 0)


def draw_subtasks(rng: random.Random, density: str, variants: Sequence[int]) -> tuple[list[TaskName], list[int]]:
    """The subtasks of one episode in their order, and a variant for each drawn from `variants`."""
    tasks = rng.sample(TASK_NAMES, SUBTASKS_PER_DENSITY[density])
    return tasks, [rng.choice(variants) for _ in tasks]


def ensure_change(
    rng: random.Random,
    axis: str,
    ee_swap: bool,
    levels: list[tuple[int, int]],
    positions: Sequence[int] | None = None,
) -> None:
    """Make one subtask change its obstacles where the episode would otherwise change nothing.

    obst and affo episodes always change obstacles, comb episodes unless they swap end
    effectors. The changed subtask is drawn from `positions` (default: all of them).
    """
    needs_change = axis in ("obst", "affo") or (axis == "comb" and not ee_swap)
    if needs_change and all(s == t for s, t in levels):
        where = range(len(levels)) if positions is None else positions
        i = where[rng.randrange(len(where))]
        level = rng.choice((1, 2))
        add = axis == "obst" or (axis == "comb" and rng.random() < 0.5)
        levels[i] = (0, level) if add else (level, 0)


AXIS_EE: Mapping[str, Embodiment] = {"grip": Embodiment.GRIPPER, "vacu": Embodiment.SUCTION}
"""The source end effector of every episode on a single embodiment axis."""


def comb_swap_episodes(rng: random.Random, axis: str, density: str, count: int, swaps: int | None = None) -> set[int]:
    """Which of a file's `count` episodes swap end effectors: `swaps` of them (default the reference's) in comb."""
    if axis != "comb":
        return set()
    return set(rng.sample(range(count), COMB_EE_SWAPS[density] if swaps is None else swaps))


def assemble_episode(
    episode_id: int,
    density: str,
    tasks: Sequence[TaskName],
    variants: Sequence[int],
    levels: Sequence[tuple[int, int]],
    ee: Embodiment | None,
) -> EpisodeConfig:
    """An episode whose source and target share subtasks, order and variants; `levels` are (source, target)."""
    multi = MULTI_LEVEL_PER_DENSITY[density]

    def side(k: int) -> tuple[SubtaskConfig, ...]:
        return tuple(
            SubtaskConfig(task=t, variant=v, obst_level=lv[k], multi_level=multi)
            for t, v, lv in zip(tasks, variants, levels, strict=True)
        )

    return EpisodeConfig(episode_id=episode_id, source_subtasks=side(0), target_subtasks=side(1), ee_type=ee)


def _episode(rng: random.Random, axis: str, density: str, episode_id: int, ee_swap: bool) -> EpisodeConfig:
    tasks, variants = draw_subtasks(rng, density, VARIANTS)
    levels = [draw_pair(rng, axis, ee_swap) for _ in tasks]
    ensure_change(rng, axis, ee_swap, levels)
    ee = AXIS_EE.get(axis)
    if ee is None and ee_swap:
        ee = rng.choice((Embodiment.GRIPPER, Embodiment.SUCTION))
    return assemble_episode(episode_id, density, tasks, variants, levels, ee)


def generate_grid(seed: int = 0) -> tuple[ConfigFile, ...]:
    """All fifteen files, in axis then density order; deterministic in `seed`."""
    rng = random.Random(seed)
    files: list[ConfigFile] = []
    for axis in AXES:
        for density in DENSITIES:
            count = EPISODES_PER_FILE[axis][density]
            swaps = comb_swap_episodes(rng, axis, density, count)
            episodes = tuple(_episode(rng, axis, density, i, i in swaps) for i in range(count))
            files.append(ConfigFile(name=f"{axis}_{density}", cell=Cell(axis, density), episodes=episodes))
    return tuple(files)


def write_grid(folder: str | Path, seed: int = 0, *, overwrite: bool = False) -> tuple[Path, ...]:
    """Write the generated files into `folder`; refuses to replace existing files unless told to."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for config in generate_grid(seed):
        path = out / f"{config.name}.json"
        if path.exists() and not overwrite:
            raise BenchError(f"{path} exists; pass overwrite=True (or choose another folder) to replace it")
        path.write_text(dump_config(config.episodes), encoding="utf-8")
        written.append(path)
    return tuple(written)


def scenario_grid(configs: Iterable[ConfigFile], seeds: Sequence[int] = SEEDS) -> tuple[Scenario, ...]:
    """Every (file, episode, seed): 440 for the full grid with the two default seeds."""
    if not seeds:
        raise BenchError("scenario_grid needs at least one seed")
    return tuple(Scenario(c, ep, s) for c in configs for ep in c.episodes for s in seeds)
