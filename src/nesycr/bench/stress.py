"""A stress grid: the paper's fifteen files in the reference format, pushed past the reference's values.

Same names `<axis>_<density>`, same episode counts and subtask densities as `bench.grid`
(220 configurations, 440 scenarios with two seeds), drawn the same way, but:

* every subtask's `variant` is drawn uniformly from a wide range (e.g. 0-999), independently;
* episode ids start at `first_episode_id` (the reference uses 0-19);
* obstruction pairs (source, target obst_level): an obst file holds both (0, 1) and (0, 2),
  an affo file both (1, 0) and (2, 0), and a comb file draws from all nine pairs of
  {0, 1, 2}², including the (1, 2), (2, 1), (1, 1) and (2, 2) the reference never uses. The
  required pairs are handed out first, in a fixed order, to the file's first subtasks, so
  every one is present wherever a file has enough subtasks; the rest are random;
* embodiment swaps: grip files gripper to suction, vacu files the reverse, and comb files
  swap in both directions (at least one episode each way) in the reference's share
  (7/8/11 of 20 low/medium/high episodes).

Every draw comes from one `random.Random(seed)`. `write_stress_grid` also writes
`stress.manifest` (JSON: seed, variants as [start, stop), first_episode_id) beside the
files, so the grid can be regenerated; it is not named `*.json`, so the folder still loads
with `load_config_dir` (and `nesycr bench DIR`).
"""

from __future__ import annotations

import json
import random
from collections.abc import Mapping
from pathlib import Path

from nesycr.bench.grid import (
    AXIS_EE,
    COMB_EE_SWAPS,
    EPISODES_PER_FILE,
    assemble_episode,
    comb_swap_episodes,
    draw_pair,
    draw_subtasks,
    ensure_change,
)
from nesycr.embodiment import Embodiment
from nesycr.env.config import ConfigFile, EpisodeConfig, dump_config
from nesycr.errors import BenchError
from nesycr.vocabulary import AXES, COMBINATION, DENSITIES, Cell

STRESS_RECORD = "stress.manifest"
DEFAULT_VARIANTS = range(1000)
DEFAULT_FIRST_EPISODE_ID = 1000

ALL_PAIRS: tuple[tuple[int, int], ...] = tuple((s, t) for s in range(3) for t in range(3))
REQUIRED_PAIRS: Mapping[str, tuple[tuple[int, int], ...]] = {
    "obst": ((0, 1), (0, 2)),
    "affo": ((1, 0), (2, 0)),
    # All nine pairs; the three unchanged ones sit at odd places only, so the first subtasks of
    # every episode (two or more in a row) always include a changed pair.
    COMBINATION: ((0, 1), (1, 1), (1, 0), (2, 2), (0, 2), (0, 0), (2, 0), (1, 2), (2, 1)),
}


def _check_variants(variants: range) -> None:
    if not isinstance(variants, range) or variants.step != 1:
        raise BenchError(f"variants must be a contiguous range (step 1), got {variants!r}")
    if len(variants) == 0:
        raise BenchError(f"variants {variants!r} is empty; give a range such as range(0, 1000)")
    if variants.start < 0:
        raise BenchError(f"variants {variants!r} starts below 0; a variant is a non-negative integer")


def _episode_count(episodes_per_file: Mapping[str, Mapping[str, int]], axis: str, density: str) -> int:
    try:
        count = episodes_per_file[axis][density]
    except KeyError:
        raise BenchError(f"episodes_per_file has no count for {axis}_{density}; give one for every file") from None
    if count < 1:
        raise BenchError(f"episodes_per_file[{axis!r}][{density!r}] is {count}; every file needs an episode")
    return count


def _swap_count(density: str, count: int) -> int:
    """The reference's share of swapping comb episodes, scaled to `count`, with one each way where possible."""
    share = round(count * COMB_EE_SWAPS[density] / EPISODES_PER_FILE[COMBINATION][density])
    return min(count, max(2, share))


def _swap_directions(rng: random.Random, swaps: int) -> list[Embodiment]:
    """Source end effectors of a comb file's swapping episodes: both directions, then random, shuffled."""
    both = [Embodiment.GRIPPER, Embodiment.SUCTION][:swaps]
    directions = both + [rng.choice((Embodiment.GRIPPER, Embodiment.SUCTION)) for _ in range(swaps - len(both))]
    rng.shuffle(directions)
    return directions


def _stress_file(
    rng: random.Random, axis: str, density: str, count: int, variants: range, first_episode_id: int
) -> ConfigFile:
    swaps = comb_swap_episodes(rng, axis, density, count, _swap_count(density, count))
    directions = iter(_swap_directions(rng, len(swaps)))
    pending = list(REQUIRED_PAIRS.get(axis, ()))
    episodes: list[EpisodeConfig] = []
    for i in range(count):
        ee_swap = i in swaps
        tasks, chosen = draw_subtasks(rng, density, variants)
        levels: list[tuple[int, int]] = []
        free: list[int] = []
        for k in range(len(tasks)):
            if pending:
                levels.append(pending.pop(0))
                continue
            free.append(k)
            levels.append(rng.choice(ALL_PAIRS) if axis == COMBINATION else draw_pair(rng, axis, ee_swap))
        # Change a randomly drawn subtask, never a required one (unreachable by REQUIRED_PAIRS' order).
        ensure_change(rng, axis, ee_swap, levels, free or None)
        ee = AXIS_EE.get(axis) or (next(directions) if ee_swap else None)
        episodes.append(assemble_episode(first_episode_id + i, density, tasks, chosen, levels, ee))
    return ConfigFile(name=f"{axis}_{density}", cell=Cell(axis, density), episodes=tuple(episodes))


def stress_grid(
    seed: int,
    variants: range,
    episodes_per_file: Mapping[str, Mapping[str, int]] | None = None,
    first_episode_id: int = DEFAULT_FIRST_EPISODE_ID,
) -> tuple[ConfigFile, ...]:
    """The fifteen stress files, in axis then density order; deterministic in its arguments."""
    _check_variants(variants)
    if first_episode_id < 0:
        raise BenchError(f"first_episode_id is {first_episode_id}; episode ids are non-negative")
    counts = EPISODES_PER_FILE if episodes_per_file is None else episodes_per_file
    rng = random.Random(seed)
    return tuple(
        _stress_file(rng, axis, density, _episode_count(counts, axis, density), variants, first_episode_id)
        for axis in AXES
        for density in DENSITIES
    )


def write_stress_grid(
    folder: str | Path,
    seed: int,
    variants: range,
    *,
    overwrite: bool = False,
    first_episode_id: int = DEFAULT_FIRST_EPISODE_ID,
) -> tuple[Path, ...]:
    """Write the stress files and `stress.manifest` into `folder`; existing files are kept unless told.

    Nothing is written when any target file exists and `overwrite` is False.
    """
    configs = stress_grid(seed, variants, first_episode_id=first_episode_id)
    out = Path(folder)
    paths = [out / f"{config.name}.json" for config in configs]
    record = out / STRESS_RECORD
    existing = [p for p in (*paths, record) if p.exists()]
    if existing and not overwrite:
        raise BenchError(
            f"{existing[0]} exists ({len(existing)} of the grid's files do); "
            "pass overwrite=True (--overwrite) or choose another folder to replace them"
        )
    data = {"seed": seed, "variants": [variants.start, variants.stop], "first_episode_id": first_episode_id}
    try:
        out.mkdir(parents=True, exist_ok=True)
        for config, path in zip(configs, paths, strict=True):
            path.write_text(dump_config(config.episodes), encoding="utf-8")
        record.write_text(json.dumps(data, indent=4) + "\n", encoding="utf-8")
    except OSError as err:
        raise BenchError(
            f"{err.filename or out}: cannot write the stress grid ({err.strerror}); check the folder"
        ) from None
    return tuple(paths)


def stress_grid_from_record(folder: str | Path) -> tuple[ConfigFile, ...]:
    """The grid a folder's `stress.manifest` describes, generated again."""
    path = Path(folder) / STRESS_RECORD
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        seed, (start, stop), first = data["seed"], data["variants"], data["first_episode_id"]
        return stress_grid(int(seed), range(int(start), int(stop)), first_episode_id=int(first))
    except OSError as err:
        raise BenchError(f"{path}: cannot read the stress record ({err.strerror})") from None
    except (ValueError, KeyError, TypeError) as err:
        raise BenchError(
            f"{path}: not a stress record ({err}); expected JSON with seed, variants [start, stop], first_episode_id"
        ) from None
