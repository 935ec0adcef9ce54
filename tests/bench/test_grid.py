"""Our grid generator matches the reference grid's structure and counts (Table 2)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from nesycr.bench.grid import generate_grid, scenario_grid, write_grid
from nesycr.embodiment import Embodiment
from nesycr.env.config import ConfigFile, load_config_dir
from nesycr.env.tasks import build_tasks
from nesycr.errors import BenchError


def by_name(files: tuple[ConfigFile, ...]) -> dict[str, ConfigFile]:
    return {f.name: f for f in files}


def test_counts_match_table_2() -> None:
    files = generate_grid(0)
    assert len(files) == 15
    assert sum(len(f.episodes) for f in files) == 220
    by_density = Counter()
    for f in files:
        by_density[f.cell.density] += len(f.episodes)
    assert by_density == {"low": 80, "medium": 80, "high": 60}
    assert len(scenario_grid(files)) == 440
    assert len({s.key for s in scenario_grid(files)}) == 440


def test_structure_per_axis() -> None:
    for f in generate_grid(3):
        n, multi = {"low": (2, 0), "medium": (3, 1), "high": (4, 2)}[f.cell.density]
        swaps = 0
        for ep in f.episodes:
            src, tgt = ep.source_subtasks, ep.target_subtasks
            assert len(src) == n and all(s.multi_level == multi for s in src + tgt)
            assert [(s.task, s.variant) for s in src] == [(t.task, t.variant) for t in tgt]
            pairs = [(s.obst_level, t.obst_level) for s, t in zip(src, tgt, strict=True)]
            if f.cell.axis == "obst":
                assert all(s == 0 for s, _ in pairs) and any(t > 0 for _, t in pairs)
            elif f.cell.axis == "affo":
                assert all(t == 0 for _, t in pairs) and any(s > 0 for s, _ in pairs)
            elif f.cell.axis in ("grip", "vacu"):
                assert pairs == [(0, 0)] * n
                assert ep.ee_type is (Embodiment.GRIPPER if f.cell.axis == "grip" else Embodiment.SUCTION)
            else:
                assert all(s == 0 or t == 0 for s, t in pairs)
                assert ep.ee_type is not None or any(s != t for s, t in pairs)
            swaps += ep.ee_type is not None
            build_tasks(src, ep.episode_id)
        if f.cell.axis == "comb":
            assert swaps == {"low": 7, "medium": 8, "high": 11}[f.cell.density]


def test_deterministic_and_seed_dependent() -> None:
    assert generate_grid(5) == generate_grid(5)
    assert generate_grid(5) != generate_grid(6)


def test_written_files_load_back(tmp_path: Path) -> None:
    paths = write_grid(tmp_path, seed=2)
    assert len(paths) == 15
    assert by_name(load_config_dir(tmp_path)) == by_name(generate_grid(2))
    with pytest.raises(BenchError, match="exists"):
        write_grid(tmp_path, seed=2)
    write_grid(tmp_path, seed=4, overwrite=True)
    assert by_name(load_config_dir(tmp_path)) == by_name(generate_grid(4))


def test_scenario_grid_needs_seeds() -> None:
    with pytest.raises(BenchError):
        scenario_grid(generate_grid(0), seeds=())
