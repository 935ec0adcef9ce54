"""Every VLM baseline through whole benchmark episodes in the simulator, recorded, then replayed offline.

The fake model (tests/methods/baseline_fake.py) knows the plan NeSyCR's offline pipeline
adapts for the episode; each baseline's stages, its specification, the shared code writer,
the sandbox and the judge run for real. The recorded cache then answers a second run with
the server stopped, which must give the same result line, apart from timings and the
count of answers served from the cache.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from nesycr.bench.episode import EpisodeRun, execute_episode
from nesycr.bench.jobs import EpisodeJob
from nesycr.env.config import load_config_file
from nesycr.methods.specification import TaskSpecification
from tests.methods.baseline_fake import BaselineVLM, vlm_methods
from tests.reasoning.llm_testkit import cache_files, running_server

CONFIGS = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"

pytestmark = pytest.mark.skipif(not CONFIGS.is_dir(), reason="../shared/benchmark is not beside the repository")


def job(config: str, method: str, demos: Path, reasoner: str = "llm", **options: Any) -> EpisodeJob:
    loaded = load_config_file(CONFIGS / f"{config}.json")
    return EpisodeJob.of(
        loaded,
        loaded.episodes[0],
        seed=0,
        method=method,
        reasoner=reasoner,
        reasoner_options=options,
        demo_dir=str(demos),
    )


def comparable(run: EpisodeRun) -> dict[str, Any]:
    assert run.result is not None
    line = run.result.model_dump(mode="json")
    line.pop("timings")
    line["adaptation"].pop("planner_seconds", None)
    for usage in line["reasoner_usage"].values():
        usage.pop("seconds")
        usage.pop("cached")  # every replayed answer is a cached one
    return line


@dataclass(frozen=True)
class Oracle:
    demos: Path
    spec: TaskSpecification


def oracle_for(config: str, demos: Path) -> Oracle:
    """NeSyCR's offline specification of the episode, its demonstration kept for the baselines."""
    spec = execute_episode(job(config, "nesycr", demos, reasoner="offline")).specification
    assert spec is not None
    return Oracle(demos, spec)


@pytest.fixture(scope="module")
def obstacle_oracle(tmp_path_factory: pytest.TempPathFactory) -> Oracle:
    return oracle_for("obst_low", tmp_path_factory.mktemp("demos"))


def record_and_replay(config: str, method: str, oracle: Oracle, tmp_path: Path) -> tuple[EpisodeRun, BaselineVLM]:
    demos, spec = oracle.demos, oracle.spec
    cache = tmp_path / f"cache-{method}"
    common = {"model": "fake-vlm", "cache_dir": str(cache), "output_mode": "text"}
    with running_server() as server:
        fake = BaselineVLM(spec.procedure, spec.demonstrated, spec.goal).install(server)
        recorded = execute_episode(job(config, method, demos, **common, base_url=server.url_for("/v1")))
    assert len(cache_files(cache)) == len(fake.bodies)
    replayed = execute_episode(job(config, method, demos, **common, cache_mode="replay"))
    assert comparable(replayed) == comparable(recorded)
    assert replayed.program is not None and recorded.program is not None
    assert replayed.program.source == recorded.program.source
    return recorded, fake


@pytest.mark.parametrize("method", vlm_methods())
def test_a_baseline_episode_runs_end_to_end_and_replays_bit_for_bit(
    method: str, obstacle_oracle: Oracle, tmp_path: Path
) -> None:
    recorded, fake = record_and_replay("obst_low", method, obstacle_oracle, tmp_path)
    result = recorded.result
    assert result is not None and result.method == method
    assert not [e for e in result.errors if e.stage == "specify"], result.errors
    assert result.policy_status == "completed", result.errors
    assert result.success, (result.subtasks, result.errors)
    usage = result.reasoner_usage
    sent = sum(u.calls - u.cached for u in usage.values())
    assert usage["write_code"].calls == 1 and sent == len(fake.bodies), "an identical question is answered once"
    viewed = [b for b in fake.bodies if isinstance(b["messages"][1]["content"], list)]
    assert viewed, "the target's views reach the model"
    assert all(
        p["image_url"]["url"].startswith("data:image/png;base64,")
        for b in viewed
        for p in b["messages"][1]["content"]
        if p["type"] == "image_url"
    )


@pytest.mark.slow
@pytest.mark.parametrize("method", vlm_methods())
def test_a_second_episode_with_another_end_effector_replays_bit_for_bit(method: str, tmp_path: Path) -> None:
    record_and_replay("vacu_low", method, oracle_for("vacu_low", tmp_path / "demos"), tmp_path)
