"""Our grid generator matches the reference grid's structure and counts (Table 2)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from nesycr.bench.grid import generate_grid, scenario_grid, write_grid
from nesycr.env.config import ConfigFile, load_config_dir
from nesycr.env.tasks import build_tasks
from nesycr.errors import BenchError
from tests.bench.grid_checks import assert_file_structure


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
        assert_file_structure(f, comb_one_sided=True)
        for ep in f.episodes:
            build_tasks(ep.source_subtasks, ep.episode_id)
        if f.cell.axis == "comb":
            swaps = sum(ep.ee_type is not None for ep in f.episodes)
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
