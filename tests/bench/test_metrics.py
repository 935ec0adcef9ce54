import math

import pytest

from nesycr.bench.metrics import compute_metrics, edit_distance, estimate, normalised_edit_distance
from nesycr.bench.results import EpisodeResult, ErrorRecord, SubtaskResult


def result(outcomes, *, label=(), seq=(), demo=(), n=None, errors=(), episode_id=0, seed=0):
    return EpisodeResult(
        config="obst_low",
        episode_id=episode_id,
        seed=seed,
        method="m",
        reasoner="offline",
        axis="obst",
        density="low",
        subtasks=tuple(SubtaskResult(task=f"t{i}", outcome=o) for i, o in enumerate(outcomes)),
        n_subtasks=len(outcomes) if n is None else n,
        goal_label=tuple(label),
        goal_sequence=tuple(seq),
        demo_goal_sequence=tuple(demo),
        errors=tuple(errors),
    )


def test_edit_distance_by_hand():
    assert edit_distance([], []) == 0
    assert edit_distance(["a", "b", "c"], ["a", "c", "b"]) == 2
    assert edit_distance(["red", "blue"], ["red", "blue", "hinge"]) == 1
    assert edit_distance(["x"], []) == 1
    assert normalised_edit_distance(["a", "b", "c", "d"], ["b", "a", "c", "d"]) == pytest.approx(0.5)
    assert normalised_edit_distance([], []) == 0.0


def test_partial_success_counts_for_sr_and_gc():
    r = result(["partial_success", "full_success"])
    assert r.success and r.goal_condition == 1.0


def test_gc_counts_missing_subtasks_as_failures():
    r = result(["full_success"], n=3)
    assert not r.success
    assert r.goal_condition == pytest.approx(1 / 3)


def test_metrics_hand_computed():
    rs = [
        result(["full_success", "full_success"], label=["a", "b"], seq=["a", "b"], demo=["a", "b"]),
        result(["full_success", "fail"], label=["a", "b"], seq=["a"], episode_id=1),
        result(
            ["partial_success", "full_success"],
            label=["a", "b", "c"],
            seq=["b", "a", "c"],
            demo=["a", "b", "c"],
            episode_id=2,
        ),
        result([], n=2, errors=[ErrorRecord(stage="policy", kind="PolicyTimeout", message="x")], episode_id=3),
    ]
    m = compute_metrics(rs)
    assert m.n == 4 and m.errors == 1
    assert m.sr.mean == pytest.approx(0.5)
    assert m.sr.stderr == pytest.approx(math.sqrt(1 / 3) / 2)
    assert m.gc.mean == pytest.approx((1 + 0.5 + 1 + 0) / 4)
    # PD over the two successes only: 0 and 2/3.
    assert m.pd.n == 2
    assert m.pd.mean == pytest.approx(1 / 3)
    # The reference variant covers all four against the label: 0, 1/2, 2/3, 1 (empty vs 0-length label).
    assert m.pd_reference.n == 4


def test_empty_and_single_episode():
    m = compute_metrics([])
    assert m.n == 0 and m.sr.mean is None and m.sr.percent() == "n/a"
    one = compute_metrics([result(["full_success"])])
    assert one.sr.mean == 1.0 and one.sr.stderr is None
    assert one.sr.percent() == "100.00 ± n/a"
    assert estimate([0.0, 1.0]).stderr == pytest.approx(0.5)


def test_the_seeds_of_one_episode_count_as_one_scenario_for_the_standard_error():
    ok, bad = ["full_success"], ["fail"]
    twice = [result(o, episode_id=i, seed=s) for i, o in enumerate([ok, bad]) for s in (0, 1)]
    m = compute_metrics(twice)
    assert m.sr.mean == pytest.approx(0.5) and m.sr.n == 2 and m.n == 4
    assert m.sr.stderr == pytest.approx(estimate([1.0, 0.0]).stderr)
    split = compute_metrics([result(ok, seed=0), result(bad, seed=1)])
    assert split.sr.mean == pytest.approx(0.5) and split.sr.n == 1 and split.sr.stderr is None


def test_the_report_shows_sr_per_seed_and_what_varies():
    from nesycr.bench.report import RunSummary, markdown_table

    runs = [RunSummary("r", (result(["full_success"], seed=0), result(["fail"], seed=1)))]
    text = markdown_table(runs)
    assert "| r | 0 | 100.00 ± n/a | 1 |" in text and "| r | 1 | 0.00 ± n/a | 1 |" in text
    assert "What varies: seed 0 is the reference layout" in text


def test_the_report_shows_tokens_per_stage_per_episode_only_for_runs_that_counted_them():
    from nesycr.bench.report import RunSummary, markdown_table, token_table
    from nesycr.reasoning.protocol import StageUsage

    first = result(["full_success"]).model_copy(
        update={"reasoner_usage": {"label": StageUsage(calls=3, input_tokens=3000, output_tokens=90)}}
    )
    second = result(["fail"], episode_id=1).model_copy(
        update={"reasoner_usage": {"patch": StageUsage(calls=1, input_tokens=1000, output_tokens=10)}}
    )
    lines = token_table([RunSummary("vlm", (first, second)), RunSummary("offline", (result(["fail"]),))])
    assert "| vlm | label | 1.5 | 1,500 | 45 |" in lines
    assert "| vlm | patch | 0.5 | 500 | 5 |" in lines
    assert "| vlm | all | 2.0 | 2,000 | 50 |" in lines
    assert not any("offline" in line for line in lines)
    assert "input tokens" not in markdown_table([RunSummary("offline", (result(["fail"]),))])
