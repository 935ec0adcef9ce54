"""NeSyCR end to end in the simulator: reference episodes through the whole pipeline."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from nesycr.bench.episode import execute_episode
from nesycr.bench.jobs import EpisodeJob
from nesycr.env.config import load_config_file, parse_config

CONFIGS = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"

# Only the tests that read the reference episodes need ../shared; the rest use the built-in defaults.
needs_shared = pytest.mark.skipif(not CONFIGS.is_dir(), reason="../shared/benchmark is not beside the repository")


def reference_job(config: str, index: int, **options: object) -> EpisodeJob:
    loaded = load_config_file(CONFIGS / f"{config}.json")
    return EpisodeJob.of(loaded, loaded.episodes[index], seed=0, **options)


def assert_full_pipeline_success(job: EpisodeJob) -> None:
    run = execute_episode(job)
    result = run.result
    assert result is not None
    assert run.demonstration is not None and run.demonstration.result.success, run.errors
    assert run.specification is not None and run.specification.converged, run.specification
    assert result.policy_status == "completed", (result.errors, run.program.source if run.program else None)
    assert not result.errors, result.errors
    assert result.success, (result.subtasks, result.goal_sequence)
    assert len(result.subtasks) == result.n_subtasks == len(job.episode.target_subtasks)


@needs_shared
@pytest.mark.parametrize("config", ["obst_low", "affo_low", "grip_low", "vacu_low", "comb_low"])
def test_reference_episode_succeeds_through_the_whole_pipeline(config: str) -> None:
    assert_full_pipeline_success(reference_job(config, 0))


@needs_shared
def test_renamed_objects_variant_succeeds() -> None:
    assert_full_pipeline_success(reference_job("comb_low", 0, rename_objects=True))


@needs_shared
def test_no_adaptation_control_fails_where_adaptation_is_needed() -> None:
    run = execute_episode(reference_job("obst_low", 0, method="no_adaptation"))
    assert run.result is not None and not run.result.success


def test_artifacts_are_written(tmp_path: Path) -> None:
    from nesycr.bench.defaults import DEFAULT_CONFIG_NAME, DEFAULT_EPISODE
    from nesycr.methods.specification import TaskSpecification

    out = tmp_path / "run"
    default = parse_config([DEFAULT_EPISODE], name=DEFAULT_CONFIG_NAME, source="built-in")
    job = EpisodeJob.of(default, default.episodes[0], artifacts_dir=str(out))
    run = execute_episode(job, render=True)
    assert run.result is not None and run.result.success, run.result
    spec = TaskSpecification.from_json((out / "specification.json").read_text())
    assert spec.procedure == run.specification.procedure
    assert spec.demonstrated == run.specification.demonstrated and spec.demonstrated
    assert (out / "program.py").read_text().strip() == run.program.source.strip()
    assert json.loads((out / "result.json").read_text())["subtasks"]
    for view in ("top", "front", "back"):
        assert (out / f"before_{view}.png").stat().st_size > 2000
        assert (out / f"after_{view}_tagged.png").stat().st_size > 2000
