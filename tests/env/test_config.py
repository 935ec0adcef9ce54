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
        assert sizes == {{"low": 2, "medium": 3, "high": 4}[f.density]}
        if f.axis == "grip":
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
    bad_name = tmp_path / "weird.json"
    bad_name.write_text("[]")
    with pytest.raises(ConfigError, match="axis"):
        load_config_file(bad_name)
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
