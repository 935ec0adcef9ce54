"""Episode configs: the reference's 15 files load, and bad input names file, episode and field."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.config import (
    EpisodeConfig,
    Side,
    dump_config,
    load_config_dir,
    load_config_file,
    parse_config,
)
from nesycr.errors import ConfigError
from nesycr.vocabulary import Cell

OFFICIAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"
needs_official = pytest.mark.skipif(not OFFICIAL.is_dir(), reason="../shared/benchmark/official-configs missing")

EPISODE = {
    "episode_id": 4,
    "source_subtasks": [{"task": "pick_place", "variant": 1, "obst_level": 0, "multi_level": 0}],
    "target_subtasks": [{"task": "pick_place", "variant": 1, "obst_level": 2, "multi_level": 0}],
}


@needs_official
def test_all_official_files_load() -> None:
    files = load_config_dir(OFFICIAL)
    assert len(files) == 15
    assert sum(len(f.episodes) for f in files) == 220
    counts = {f.name: len(f.episodes) for f in files}
    assert counts["comb_high"] == 20 and counts["obst_low"] == 15 and counts["grip_high"] == 10
    for f in files:
        sizes = {len(e.source_subtasks) for e in f.episodes}
        assert sizes == {{"low": 2, "medium": 3, "high": 4}[f.cell.density]}
        if f.cell.axis == "grip":
            assert all(e.source_embodiment is Embodiment.GRIPPER for e in f.episodes)
            assert all(e.target_embodiment is Embodiment.SUCTION for e in f.episodes)


@needs_official
def test_official_files_round_trip(tmp_path: Path) -> None:
    for path in sorted(OFFICIAL.glob("*.json")):
        loaded = load_config_file(path)
        assert json.loads(dump_config(loaded.episodes)) == json.loads(path.read_text())


def test_ee_type_names_the_source() -> None:
    ep = EpisodeConfig.model_validate({**EPISODE, "ee_type": "suction"})
    assert ep.source_embodiment is Embodiment.SUCTION
    assert ep.target_embodiment is Embodiment.GRIPPER
    target = ep.side(Side.TARGET, seed=1)
    assert target.embodiment is Embodiment.GRIPPER and target.seed == 1 and target.embodiment_atom
    plain = EpisodeConfig.model_validate(EPISODE)
    assert plain.source_embodiment is plain.target_embodiment is Embodiment.GRIPPER
    assert not plain.side(Side.SOURCE).embodiment_atom


def test_comb_targets_show_the_embodiment_atom() -> None:
    comb = parse_config([EPISODE], name="comb_low", source="comb_low.json")
    assert comb.scenario(4, Side.TARGET).embodiment_atom
    assert not comb.scenario(4, Side.SOURCE).embodiment_atom
    obst = parse_config([EPISODE], name="obst_low", source="obst_low.json")
    assert not obst.scenario(4, Side.TARGET).embodiment_atom
    with pytest.raises(ConfigError, match="no episode_id 9"):
        obst.episode(9)


@pytest.mark.parametrize(
    ("mutate", "field"),
    [
        (lambda e: e["target_subtasks"][0].update(obst_level=3), "target_subtasks.0.obst_level"),
        (lambda e: e["source_subtasks"][0].update(task="stack"), "source_subtasks.0.task"),
        (lambda e: e.update(ee_type="magnet"), "ee_type"),
        (lambda e: e["source_subtasks"][0].pop("variant"), "source_subtasks.0.variant"),
        (lambda e: e.update(extra=1), "extra"),
    ],
)
def test_bad_episode_names_file_episode_and_field(mutate, field: str, tmp_path: Path) -> None:
    bad = json.loads(json.dumps(EPISODE))
    mutate(bad)
    path = tmp_path / "obst_low.json"
    path.write_text(json.dumps([EPISODE, bad]))
    with pytest.raises(ConfigError) as err:
        load_config_file(path)
    text = str(err.value)
    assert str(path) in text and "episode #1 (episode_id 4)" in text and f"field {field}" in text


def test_file_level_errors(tmp_path: Path) -> None:
    empty = tmp_path / "obst_low.json"
    empty.write_text("[]")
    with pytest.raises(ConfigError, match="holds no episodes"):
        load_config_file(empty)
    broken = tmp_path / "obst_low.json"
    broken.write_text("[{")
    with pytest.raises(ConfigError, match="not valid JSON at line 1"):
        load_config_file(broken)
    with pytest.raises(ConfigError, match="cannot read"):
        load_config_file(tmp_path / "affo_low_missing.json")
    broken.write_text(json.dumps([EPISODE, EPISODE]))
    with pytest.raises(ConfigError, match="repeats episode #0"):
        load_config_file(broken)
    broken.write_text(json.dumps({"episodes": []}))
    with pytest.raises(ConfigError, match="JSON list"):
        load_config_file(broken)


def test_duplicate_subtask_types_are_refused() -> None:
    twice = {**EPISODE, "source_subtasks": EPISODE["source_subtasks"] * 2}
    with pytest.raises(ConfigError, match="names a subtask twice"):
        parse_config([twice], name="obst_low", source="x.json")


def _subtask(task: str, obst_level: int) -> dict[str, object]:
    return {"task": task, "variant": 0, "obst_level": obst_level, "multi_level": 0}


def _two_subtasks(ee_type: str | None, levels: tuple[tuple[int, int], ...]) -> dict[str, object]:
    tasks = ("pick_place", "sweep")
    episode: dict[str, object] = {
        "episode_id": 0,
        "source_subtasks": [_subtask(t, s) for t, (s, _) in zip(tasks, levels, strict=True)],
        "target_subtasks": [_subtask(t, g) for t, (_, g) in zip(tasks, levels, strict=True)],
    }
    if ee_type is not None:
        episode["ee_type"] = ee_type
    return episode


@pytest.mark.parametrize(
    ("ee_type", "levels", "cell"),
    [
        (None, ((0, 1), (0, 0)), "obst_low"),
        (None, ((2, 0), (0, 0)), "affo_low"),
        (None, ((0, 1), (1, 0)), "comb_low"),
        ("gripper", ((0, 0), (0, 0)), "grip_low"),
        ("suction", ((0, 0), (0, 0)), "vacu_low"),
        ("suction", ((0, 2), (0, 0)), "comb_low"),
    ],
)
def test_a_file_of_any_name_gets_its_cell_from_its_content(
    tmp_path: Path, ee_type: str | None, levels: tuple[tuple[int, int], ...], cell: str
) -> None:
    path = tmp_path / "my_tasks.json"
    path.write_text(json.dumps([_two_subtasks(ee_type, levels)]))
    loaded = load_config_file(path)
    assert loaded.name == "my_tasks" and loaded.cell == Cell.parse(cell)


def test_episodes_of_different_axes_make_a_combination_file(tmp_path: Path) -> None:
    path = tmp_path / "mixed.json"
    obst = _two_subtasks(None, ((0, 1), (0, 0)))
    grip = {**_two_subtasks("gripper", ((0, 0), (0, 0))), "episode_id": 1}
    path.write_text(json.dumps([obst, grip]))
    assert load_config_file(path).cell == Cell("comb", "low")


def test_the_cell_given_wins_over_name_and_content(tmp_path: Path) -> None:
    path = tmp_path / "obst_low.json"
    path.write_text(json.dumps([_two_subtasks(None, ((0, 1), (0, 0)))]))
    assert load_config_file(path).cell == Cell("obst", "low")
    assert load_config_file(path, cell=Cell("comb", "high")).cell == Cell("comb", "high")


def test_a_file_whose_cell_cannot_be_told_says_how_to_name_it(tmp_path: Path) -> None:
    path = tmp_path / "same.json"
    path.write_text(json.dumps([_two_subtasks(None, ((0, 0), (0, 0)))]))
    with pytest.raises(ConfigError, match=r"cannot tell the axis.*--category"):
        load_config_file(path)


@pytest.mark.parametrize(
    ("axis", "density", "budget"),
    [
        ("affo", "low", 10),
        ("obst", "medium", 10),
        ("grip", "high", 20),
        ("vacu", "high", 20),
        ("comb", "low", 15),
        ("comb", "medium", 15),
        ("comb", "high", 30),
    ],
)
def test_table_5_budgets(axis: str, density: str, budget: int) -> None:
    assert Cell(axis, density).exploration_budget == budget


def test_unknown_axis_or_density_is_refused() -> None:
    with pytest.raises(ConfigError, match="unknown axis 'kine'"):
        Cell("kine", "low")
    with pytest.raises(ConfigError, match="unknown density 'med'"):
        Cell("obst", "med")
    with pytest.raises(ConfigError, match="is not '<axis>_<density>'"):
        Cell.parse("my_tasks")
