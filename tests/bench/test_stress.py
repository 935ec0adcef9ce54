"""The stress grid: the paper grid's structure, with wide variants, new ids, every obstruction pair and swap."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest

from nesycr.bench.grid import EPISODES_PER_FILE, generate_grid
from nesycr.bench.stress import (
    ALL_PAIRS,
    STRESS_RECORD,
    stress_grid,
    stress_grid_from_record,
    write_stress_grid,
)
from nesycr.embodiment import Embodiment
from nesycr.env.config import ConfigFile, load_config_dir, load_config_file
from nesycr.env.tasks import build_tasks
from nesycr.errors import BenchError
from tests.bench.grid_checks import assert_file_structure, pairs

WIDE = range(1000)


def file_pairs(config: ConfigFile) -> set[tuple[int, int]]:
    return {p for ep in config.episodes for p in pairs(ep)}


@pytest.fixture(scope="module")
def grid() -> tuple[ConfigFile, ...]:
    return stress_grid(11, WIDE)


def test_same_files_and_counts_as_the_paper_grid(grid: tuple[ConfigFile, ...]) -> None:
    reference = generate_grid(0)
    assert [f.name for f in grid] == [f.name for f in reference]
    assert [f.cell for f in grid] == [f.cell for f in reference]
    assert [len(f.episodes) for f in grid] == [len(f.episodes) for f in reference]
    assert sum(len(f.episodes) for f in grid) == 220
    for f in grid:
        assert len(f.episodes) == EPISODES_PER_FILE[f.cell.axis][f.cell.density]


def test_deterministic_and_seed_dependent() -> None:
    assert stress_grid(5, WIDE) == stress_grid(5, WIDE)
    assert stress_grid(5, WIDE) != stress_grid(6, WIDE)
    assert stress_grid(5, WIDE) != stress_grid(5, range(2000, 3000))


def test_variants_inside_the_range_and_spread(grid: tuple[ConfigFile, ...]) -> None:
    variants = [s.variant for f in grid for ep in f.episodes for s in ep.source_subtasks]
    assert all(v in WIDE for v in variants)
    assert len(set(variants)) >= 100
    narrow = stress_grid(1, range(500, 503))
    assert {s.variant for f in narrow for ep in f.episodes for s in ep.target_subtasks} == {500, 501, 502}


def test_episode_ids_outside_the_reference(grid: tuple[ConfigFile, ...]) -> None:
    for f in grid:
        ids = [ep.episode_id for ep in f.episodes]
        assert len(set(ids)) == len(ids)
        assert min(ids) == 1000 and not set(ids) & set(range(20))
    assert [ep.episode_id for ep in stress_grid(0, WIDE, first_episode_id=50)[0].episodes][:2] == [50, 51]


def test_structure_per_axis(grid: tuple[ConfigFile, ...]) -> None:
    for f in grid:
        assert_file_structure(f, comb_one_sided=False)


def test_every_obstruction_pair(grid: tuple[ConfigFile, ...]) -> None:
    files = {f.name: f for f in grid}
    for density in ("low", "medium", "high"):
        assert file_pairs(files[f"obst_{density}"]) >= {(0, 1), (0, 2)}
        assert file_pairs(files[f"affo_{density}"]) >= {(1, 0), (2, 0)}
        assert file_pairs(files[f"comb_{density}"]) == set(ALL_PAIRS)
    for seed in range(20):
        for f in stress_grid(seed, range(10)):
            if f.cell.axis == "comb":
                assert file_pairs(f) == set(ALL_PAIRS), (seed, f.name)


def test_swaps_in_both_directions_in_the_reference_share() -> None:
    for seed in range(20):
        for f in stress_grid(seed, range(10)):
            if f.cell.axis != "comb":
                continue
            swaps = Counter(ep.ee_type for ep in f.episodes if ep.ee_type is not None)
            assert set(swaps) == {Embodiment.GRIPPER, Embodiment.SUCTION}, (seed, f.name)
            assert sum(swaps.values()) == {"low": 7, "medium": 8, "high": 11}[f.cell.density]


def test_small_files() -> None:
    counts = {axis: {"low": 3, "medium": 2, "high": 1} for axis in ("obst", "affo", "grip", "vacu", "comb")}
    files = {f.name: f for f in stress_grid(3, WIDE, episodes_per_file=counts)}
    assert [len(files[f"comb_{d}"].episodes) for d in ("low", "medium", "high")] == [3, 2, 1]
    assert file_pairs(files["obst_low"]) >= {(0, 1), (0, 2)}
    assert {ep.ee_type for ep in files["comb_medium"].episodes} == {Embodiment.GRIPPER, Embodiment.SUCTION}
    with pytest.raises(BenchError, match="obst_medium"):
        stress_grid(3, WIDE, episodes_per_file={"obst": {"low": 1}})


@pytest.mark.parametrize("variants", [range(0), range(-5, 5), range(0, 10, 2)])
def test_bad_variants_are_refused(variants: range) -> None:
    with pytest.raises(BenchError, match="variants"):
        stress_grid(0, variants)


def test_written_files_load_back_and_validate(tmp_path: Path) -> None:
    paths = write_stress_grid(tmp_path, 4, range(100, 900))
    assert len(paths) == 15
    configs = stress_grid(4, range(100, 900))
    for path, config in zip(paths, configs, strict=True):
        loaded = load_config_file(path)
        assert loaded == config
        assert loaded.cell.name == path.stem
        for ep in loaded.episodes:
            build_tasks(ep.source_subtasks, ep.episode_id)
            build_tasks(ep.target_subtasks, ep.episode_id)
    assert {f.name: f for f in load_config_dir(tmp_path)} == {f.name: f for f in configs}
    record = json.loads((tmp_path / STRESS_RECORD).read_text())
    assert record == {"seed": 4, "variants": [100, 900], "first_episode_id": 1000}
    assert stress_grid_from_record(tmp_path) == configs


def test_refuses_to_overwrite(tmp_path: Path) -> None:
    write_stress_grid(tmp_path, 2, WIDE)
    before = (tmp_path / "comb_low.json").read_text()
    with pytest.raises(BenchError, match="exists"):
        write_stress_grid(tmp_path, 3, WIDE)
    assert (tmp_path / "comb_low.json").read_text() == before
    write_stress_grid(tmp_path, 3, WIDE, overwrite=True)
    assert load_config_file(tmp_path / "comb_low.json") == stress_grid(3, WIDE)[12]
    assert json.loads((tmp_path / STRESS_RECORD).read_text())["seed"] == 3


def test_a_missing_record_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(BenchError, match="stress record"):
        stress_grid_from_record(tmp_path)
