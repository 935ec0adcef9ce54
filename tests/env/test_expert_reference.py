"""The scripted expert on the reference episodes: a stratified sample in CI, all 440 sides when slow.

The sample is chosen by greedy cover, so every task at every obstruction level, every
density, every axis and both end effectors (for every task) appear at least once, then
topped up round-robin over the files to 30 sides.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from nesycr.env.config import ConfigFile, Side, load_config_dir
from nesycr.env.demonstration import record_demonstration

CONFIGS = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"
SAMPLE_SIZE = 30

Case = tuple[ConfigFile, int, Side]


def _configs() -> tuple[ConfigFile, ...]:
    if not CONFIGS.is_dir():
        return ()
    return load_config_dir(CONFIGS)


def _all_sides(configs: tuple[ConfigFile, ...]) -> Iterator[Case]:
    for config in configs:
        for episode in config.episodes:
            for side in (Side.SOURCE, Side.TARGET):
                yield config, episode.episode_id, side


def _features(case: Case) -> set[tuple[str, ...]]:
    config, episode_id, side = case
    scenario = config.scenario(episode_id, side)
    ee = scenario.embodiment.value
    found = {("density", config.cell.density), ("axis", config.cell.axis), ("embodiment", ee)}
    for sub in scenario.subtasks:
        found |= {("task-obst", sub.task, str(sub.obst_level)), ("task-ee", sub.task, ee)}
        found.add(("task-multi", sub.task, str(sub.multi_level)))
    return found


def stratified_sample(configs: tuple[ConfigFile, ...], size: int = SAMPLE_SIZE) -> list[Case]:
    candidates = list(_all_sides(configs))
    features = {case: _features(case) for case in candidates}
    wanted = set().union(*features.values()) if features else set()
    chosen: list[Case] = []
    while wanted:
        best = max(candidates, key=lambda c: len(features[c] & wanted))
        chosen.append(best)
        wanted -= features[best]
    by_file = {config.name: [c for c in candidates if c[0].name == config.name] for config in configs}
    position = 0
    while len(chosen) < size and any(by_file.values()):
        name = sorted(by_file)[position % len(by_file)]
        pool = [c for c in by_file[name] if c not in chosen]
        if pool:
            chosen.append(pool[(position // len(by_file)) * 7 % len(pool)])
        else:
            by_file.pop(name)
        position += 1
    return chosen


SAMPLE = stratified_sample(_configs())


def _case_id(case: Case) -> str:
    return f"{case[0].name}-ep{case[1]}-{case[2].value}"


def test_sample_covers_every_stratum() -> None:
    if not SAMPLE:
        pytest.skip(f"reference configs not found at {CONFIGS}")
    covered = set().union(*(_features(c) for c in SAMPLE))
    for task in ("pick_place", "sweep", "put_in_hinge", "put_in_prismatic"):
        for level in ("0", "1", "2"):
            assert ("task-obst", task, level) in covered
        assert {("task-ee", task, "gripper"), ("task-ee", task, "suction")} <= covered
    assert {("density", d) for d in ("low", "medium", "high")} <= covered
    assert len(SAMPLE) >= SAMPLE_SIZE and len(set(SAMPLE)) == len(SAMPLE)


def _failure(case: Case) -> str | None:
    """Why the expert's run in this side is not a good demonstration, or None when it is."""
    config, episode_id, side = case
    demo = record_demonstration(config.scenario(episode_id, side), config_name=config.name)
    result = demo.result
    if not result.success:
        return f"{_case_id(case)}: {result.error or result.subtask_results}"
    assert all(outcome == "full_success" for _, outcome in result.subtask_results)
    assert sorted(result.goal_sequence) == sorted(result.goal_label)
    return None


def test_expert_succeeds_on_the_stratified_sample() -> None:
    if not SAMPLE:
        pytest.skip(f"reference configs not found at {CONFIGS}")
    failures = [f for f in (_failure(case) for case in SAMPLE) if f is not None]
    assert not failures, f"the expert failed {len(failures)} of {len(SAMPLE)} sides:\n" + "\n".join(failures)


@pytest.mark.slow
@pytest.mark.parametrize("case", list(_all_sides(_configs())), ids=_case_id)
def test_expert_succeeds_on_every_reference_side(case: Case) -> None:
    failure = _failure(case)
    assert failure is None, failure
