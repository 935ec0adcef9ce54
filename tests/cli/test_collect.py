"""`nesycr collect` and `nesycr render` through typer's runner, on a small config file of our own."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from nesycr.cli import collect, render
from nesycr.env.config import load_config_file
from nesycr.env.demonstration import load
from nesycr.errors import ConfigError

EPISODES = [
    {
        "episode_id": 0,
        "source_subtasks": [
            {"task": "sweep", "variant": 1, "obst_level": 0, "multi_level": 0},
            {"task": "pick_place", "variant": 2, "obst_level": 1, "multi_level": 0},
        ],
        "target_subtasks": [
            {"task": "sweep", "variant": 1, "obst_level": 1, "multi_level": 0},
            {"task": "pick_place", "variant": 2, "obst_level": 0, "multi_level": 0},
        ],
        "ee_type": "suction",
    },
    {
        "episode_id": 1,
        "source_subtasks": [{"task": "sweep", "variant": 0, "obst_level": 0, "multi_level": 0}],
        "target_subtasks": [{"task": "sweep", "variant": 0, "obst_level": 0, "multi_level": 0}],
    },
]


@pytest.fixture
def app() -> typer.Typer:
    application = typer.Typer()
    collect.register(application)
    render.register(application)
    return application


@pytest.fixture
def config_file(tmp_path: Path) -> Path:
    path = tmp_path / "comb_low.json"
    path.write_text(json.dumps(EPISODES), encoding="utf-8")
    return path


def test_collect_both_sides_then_resume(app: typer.Typer, config_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "demos"
    runner = CliRunner()
    args = ["collect", str(config_file), "--episodes", "0", "--side", "both", "--no-images", "--out", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    source = load(out / "comb_low" / "episode_0_source_seed_0")
    target = load(out / "comb_low" / "episode_0_target_seed_0")
    assert source.result.success and target.result.success
    assert source.embodiment.value == "suction" and target.embodiment.value == "gripper"
    assert source.config_name == "comb_low" and source.views == ()
    assert not (out / "comb_low" / "episode_1_source_seed_0").exists()
    manifest = out / "comb_low" / "episode_0_source_seed_0" / "manifest.json"
    written = manifest.stat().st_mtime_ns
    again = runner.invoke(app, args)
    assert again.exit_code == 0, again.output
    assert manifest.stat().st_mtime_ns == written  # already there: skipped, not recorded again


def test_collect_with_images(app: typer.Typer, config_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "demos"
    result = CliRunner().invoke(app, ["collect", str(config_file), "--episodes", "1:", "--out", str(out)])
    assert result.exit_code == 0, result.output
    demo = load(out / "comb_low" / "episode_1_source_seed_0")
    assert demo.views == ("top", "front", "back")
    assert (out / "comb_low" / "episode_1_source_seed_0" / "frames" / "back_tagged" / "0.png").is_file()
    assert demo.keyframes[-1].png("top", tagged=True).startswith(b"\x89PNG")


def test_render_writes_six_views(app: typer.Typer, config_file: Path, tmp_path: Path) -> None:
    out = tmp_path / "renders"
    result = CliRunner().invoke(
        app, ["render", str(config_file), "--episode", "0", "--side", "target", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(
        f"comb_low_ep0_target_{view}{suffix}.png" for view in ("top", "front", "back") for suffix in ("", "_tagged")
    )


def test_bad_arguments_are_clear_errors(app: typer.Typer, config_file: Path, tmp_path: Path) -> None:
    runner = CliRunner()
    result = runner.invoke(app, ["collect", str(config_file), "--episodes", "7", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "selects none" in result.output
    result = runner.invoke(app, ["collect", str(config_file), "--side", "left", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "--side 'left'" in result.output
    result = runner.invoke(app, ["collect", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "--grid" in result.output
    result = runner.invoke(app, ["render", str(config_file), "--episode", "9", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "no episode_id 9" in result.output


def test_episode_selection(config_file: Path) -> None:
    config = load_config_file(config_file)
    assert collect.parse_selection("1,4,7:9") == [(1, 2), (4, 5), (7, 9)]
    assert collect.parse_selection("2:") == [(2, None)]
    assert [e.episode_id for e in collect.select_episodes(config, ":1")] == [0]
    assert [e.episode_id for e in collect.select_episodes(config, None)] == [0, 1]
    for bad in ("x", "3:1", "-1"):
        with pytest.raises(ConfigError):
            collect.parse_selection(bad)


def test_collected_demonstrations_are_reused_by_the_bench(app: typer.Typer, config_file: Path, tmp_path: Path) -> None:
    from nesycr.bench.jobs import EpisodeJob
    from nesycr.bench.stages import demonstrate

    out = tmp_path / "demos"
    args = ["collect", str(config_file), "--episodes", "1", "--seed", "1", "--no-images", "--out", str(out)]
    assert CliRunner().invoke(app, args).exit_code == 0
    collected = load(out / "comb_low" / "episode_1_source_seed_1")
    config = load_config_file(config_file)
    job = EpisodeJob.of(config, config.episode(1), seed=1, demo_dir=str(out))
    demo, recorded = demonstrate(job, with_images=False, scratch=tmp_path / "scratch")
    assert not recorded and demo == collected
    other_seed = EpisodeJob.of(config, config.episode(1), seed=0, demo_dir=str(out))
    assert demonstrate(other_seed, with_images=False, scratch=tmp_path / "scratch")[1]
