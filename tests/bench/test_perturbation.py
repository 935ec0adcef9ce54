"""Scene-graph perturbation: the share it says, only relations, wrong ones only, the same per seed."""

from __future__ import annotations

import pytest

from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.perturbation import RELATIONS, Perturbation, parse_perturbation
from nesycr.bench.report import RunSummary, markdown_table
from nesycr.bench.stages import transfer_problem
from nesycr.errors import ConfigError
from nesycr.symbolic.atoms import Atom, State
from tests.bench.test_stages import JOB, demonstration

OBJECTS = tuple(f"o{i}" for i in range(12))
STATE: State = frozenset(
    {Atom("OnTopOf", (o, "floor")) for o in OBJECTS} | {Atom("GripperOpen", ()), Atom("Open", ("o1",))}
)
STATES = (STATE,) * 40


def _apply(p: Perturbation, seed: int = 0) -> tuple[State, ...]:
    return p.apply(STATES, ("floor", *OBJECTS), seed=seed, config="comb_low", episode_id=3)


def test_drop_removes_about_the_share_of_relations_and_nothing_else() -> None:
    out = _apply(Perturbation("drop", 0.1))
    removed = [STATE - s for s in out]
    assert all(s <= STATE for s in out)
    assert all(a.predicate in RELATIONS for r in removed for a in r)
    assert sum(len(r) for r in removed) == pytest.approx(0.1 * 12 * 40, rel=0.25)
    assert all(len(r) in (1, 2) for r in removed)  # 1.2 a keyframe, rounded at random


def test_noise_adds_about_the_share_of_wrong_relations() -> None:
    out = _apply(Perturbation("noise", 0.1))
    added = [s - STATE for s in out]
    assert all(s >= STATE for s in out)
    assert all(a.predicate in RELATIONS and a.args[0] != a.args[1] and a.args[0] != "floor" for r in added for a in r)
    assert sum(len(r) for r in added) == pytest.approx(0.1 * 12 * 40, rel=0.25)


def test_the_same_seed_gives_the_same_perturbation_and_another_seed_another() -> None:
    p = Perturbation("drop", 0.1)
    assert _apply(p) == _apply(p)
    assert _apply(p) != _apply(p, seed=1)
    assert _apply(Perturbation("drop", 0.0)) == STATES


def test_bad_perturbations_are_refused_with_what_to_write() -> None:
    assert str(parse_perturbation(" noise = 0.10 ")) == "noise=0.1"
    for bad, words in (("drop", "drop=R or noise=R"), ("shuffle=0.1", "drop=R"), ("drop=1.5", "between 0 and 1")):
        with pytest.raises(ConfigError, match=words):
            parse_perturbation(bad)
    with pytest.raises(ConfigError):
        EpisodeJob.model_validate({**JOB.model_dump(), "perturbation": "drop=2"})


def test_the_method_sees_the_perturbed_demonstration_and_the_line_says_so() -> None:
    job = JOB.model_copy(update={"perturbation": "drop=1"})
    demo = demonstration()
    problem = transfer_problem(job, demo, demo.states[0], demo.objects, {}, {})
    assert all(not any(a.predicate in RELATIONS for a in s) for s in problem.demo_states)
    plain = transfer_problem(JOB, demo, demo.states[0], demo.objects, {}, {})
    assert plain.demo_states == demo.states
    result = job.result(errors=(), timings={})
    assert result.perturbation == "drop=1"
    table = markdown_table([RunSummary("r", (result, JOB.result(errors=(), timings={})))])
    assert "| r | drop=1 |" in table and "| r | as observed |" in table
