"""A whole benchmark episode in the simulator with the VLM reasoner, then replayed offline.

`nesycr run --reasoner llm` goes through the real CLI against a fake model, then again with
`--replay` and the server stopped; the same is checked on `execute_episode` directly, where
results compare field by field. The fake model behind a local HTTP server answers every
stage (labels, goal, target state, patches, code) from the request's own content, so the
episode depends on what the prompts carry and on the answers being parsed into the
pipeline's types, not on exact ids.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from nesycr.bench.defaults import DEFAULT_EPISODE
from nesycr.bench.episode import execute_episode
from nesycr.bench.jobs import EpisodeJob
from nesycr.cli.main import app
from nesycr.env.config import load_config_file
from tests.reasoning.llm_fake_server import FakeVLM, error, stage_of
from tests.reasoning.llm_testkit import cache_files, running_server

CONFIGS = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"

pytestmark = pytest.mark.skipif(not CONFIGS.is_dir(), reason="../shared/benchmark is not beside the repository")


def job(options: dict[str, Any], config: str = "obst_low") -> EpisodeJob:
    loaded = load_config_file(CONFIGS / f"{config}.json")
    return EpisodeJob.of(loaded, loaded.episodes[0], seed=0, reasoner="llm", reasoner_options=options)


@pytest.mark.slow
def test_an_episode_succeeds_through_the_vlm_reasoner_and_replays_with_the_server_stopped(tmp_path: Path) -> None:
    cache = tmp_path / "llm-cache"
    common = {"model": "fake-vlm", "cache_dir": str(cache), "reference_states": "show", "output_mode": "auto"}
    with running_server() as server:
        fake = FakeVLM().install(server)
        recorded = execute_episode(job({**common, "base_url": server.url_for("/v1")}))
        stages = {stage_of(b) for b in fake.bodies}
    result = recorded.result
    assert result is not None
    assert not result.errors, result.errors
    assert result.policy_status == "completed" and result.success, (result.subtasks, result.goal_sequence)
    assert stages == {"label_transition", "propose_goal", "translate_target", "propose_patch", "write_code"}
    with_images = [b for b in fake.bodies if isinstance(b["messages"][1]["content"], list)]
    assert {stage_of(b) for b in with_images} >= {"translate_target", "propose_patch"}
    assert all(
        part["image_url"]["url"].startswith("data:image/png;base64,")
        for b in with_images
        for part in b["messages"][1]["content"]
        if part["type"] == "image_url"
    )
    usage = result.reasoner_usage
    assert usage["label_transition"].calls >= 1 and usage["propose_patch"].calls >= 1
    assert sum(u.input_tokens for u in usage.values()) == 100 * len(fake.bodies)
    assert len(cache_files(cache)) == len(fake.bodies)

    replayed = execute_episode(job({**common, "cache_mode": "replay"}))
    assert replayed.result is not None and not replayed.result.errors, replayed.result.errors
    assert replayed.result.success
    assert replayed.specification == recorded.specification
    assert replayed.program is not None and recorded.program is not None
    assert replayed.program.source == recorded.program.source
    assert replayed.result.subtasks == result.subtasks


def test_a_server_that_fails_every_call_still_yields_a_recorded_episode(tmp_path: Path) -> None:
    with running_server() as server:
        fake = FakeVLM().install(server)
        fake.queue(*[lambda body, request: error(500, "the model crashed")] * 50)
        options = {"model": "fake-vlm", "base_url": server.url_for("/v1"), "max_retries": 1, "backoff_s": 0.0}
        run = execute_episode(job(options))
    result = run.result
    assert result is not None and not result.success
    assert result.n_subtasks == len(run.job.episode.target_subtasks)
    assert [e.stage for e in result.errors] == ["specify"]
    assert "HTTP 500: the model crashed" in result.errors[0].message
    assert result.reasoner_usage["label_transition"].failures >= 1


def test_nesycr_run_with_the_llm_reasoner_then_replay_with_the_server_stopped(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NESYCR_LLM_REFERENCE_STATES", "show")
    monkeypatch.setenv("NESYCR_LLM_OUTPUT_MODE", "auto")
    cache = tmp_path / "llm-cache"
    config = ["run", "--config", str(CONFIGS / "obst_low.json"), "--episode", "0", "--reasoner", "llm"]
    runner = CliRunner()
    with running_server() as server:
        fake = FakeVLM().install(server)
        args = [*config, "--model", "fake-vlm", "--base-url", server.url_for("/v1"), "--cache-dir", str(cache)]
        recorded = runner.invoke(app, [*args, "--out", str(tmp_path / "recorded")])
        calls = len(fake.bodies)
    assert recorded.exit_code == 0, recorded.output
    assert "SR 1" in recorded.output and calls == len(cache_files(cache))
    replay = [
        *config,
        "--model",
        "fake-vlm",
        "--cache-dir",
        str(cache),
        "--replay",
        "--out",
        str(tmp_path / "replayed"),
    ]
    replayed = runner.invoke(app, replay)
    assert replayed.exit_code == 0, replayed.output
    assert "SR 1" in replayed.output
    program = (tmp_path / "recorded" / "program.py").read_text()
    assert (tmp_path / "replayed" / "program.py").read_text() == program
    usage = json.loads((tmp_path / "replayed" / "result.json").read_text())["reasoner_usage"]
    assert sum(u["calls"] for u in usage.values()) == calls


def test_nesycr_run_replay_on_an_empty_cache_fails_fast_and_clearly(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    args = [
        "run",
        "--config",
        str(CONFIGS / "obst_low.json"),
        "--reasoner",
        "llm",
        "--replay",
        "--cache-dir",
        str(tmp_path / "empty"),
        "--out",
        str(tmp_path / "out"),
    ]
    result = CliRunner().invoke(app, args)
    assert result.exit_code != 0
    output = " ".join(result.output.split())
    assert "replay: no recorded answer for stage 'label_transition'" in output
    assert "Record it again with cache mode 'read-write'" in output


def test_table_11_several_models_in_one_command_a_run_and_a_cache_each_and_a_report_row_each(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NESYCR_LLM_REFERENCE_STATES", "show")
    config = tmp_path / "default.json"
    config.write_text(json.dumps([DEFAULT_EPISODE]))
    out, cache = tmp_path / "table11", tmp_path / "cache"
    runner = CliRunner()
    with running_server() as server:
        fake = FakeVLM().install(server)
        args = [
            "bench",
            "--configs",
            str(config),
            "--category",
            "comb_low",
            "--seeds",
            "0",
            "--workers",
            "0",
            "--reasoner",
            "llm",
            "--model",
            "fake-a,fake/b",
            "--base-url",
            server.url_for("/v1"),
            "--cache-dir",
            str(cache),
            "--out",
            str(out),
        ]
        result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert {b["model"] for b in fake.bodies} == {"fake-a", "fake/b"}
    for folder in ("fake-a", "fake_b"):
        (line,) = [json.loads(x) for x in (out / folder / "results.jsonl").read_text().splitlines()]
        assert line["reasoner"] == "llm" and line["subtasks"]
        assert cache_files(cache / folder), f"{folder} keeps its own cache"
    assert len(list((out / "demos").rglob("manifest.json"))) == 1, "one demonstration serves both models"
    report = runner.invoke(app, ["report", str(out / "fake-a"), str(out / "fake_b"), "--out", str(tmp_path / "r")])
    assert report.exit_code == 0, report.output
    text = (tmp_path / "r" / "report.md").read_text()
    assert "| Combination | fake-a |" in text and "| Combination | fake_b |" in text


@pytest.mark.slow
def test_the_standin_model_runs_an_episode_exactly_as_the_offline_reasoner_does() -> None:
    loaded = load_config_file(CONFIGS / "affo_low.json")
    offline = execute_episode(EpisodeJob.of(loaded, loaded.episodes[0], seed=0))
    through_prompts = execute_episode(
        EpisodeJob.of(loaded, loaded.episodes[0], seed=0, reasoner="llm", reasoner_options={"model": "standin"})
    )
    assert offline.result is not None and through_prompts.result is not None
    assert not through_prompts.result.errors, through_prompts.result.errors
    assert through_prompts.specification == offline.specification
    assert through_prompts.program is not None and offline.program is not None
    assert through_prompts.program.source == offline.program.source
    assert through_prompts.result.subtasks == offline.result.subtasks
    usage = through_prompts.result.reasoner_usage
    assert usage["label_transition"].input_tokens > 0 and usage["write_code"].calls == 1
