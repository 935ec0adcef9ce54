"""The episode's stages one by one, with fakes for the simulator, the method and the reasoner."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import pytest

from nesycr.bench import episode as episode_module
from nesycr.bench import stages
from nesycr.bench.episode import EpisodeRun, execute_episode
from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.timing import Stopwatch
from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side
from nesycr.env.demonstration import Demonstration, ExpertResult, Keyframe, ObjectState
from nesycr.env.tasks.base import Outcome
from nesycr.errors import MotionError, OperatorRefused, ReasonerError
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.synthesis import Program
from nesycr.methods.world_model import Refusal
from nesycr.symbolic.atoms import Atom
from nesycr.vocabulary import Cell

SUB = {"task": "pick_place", "variant": 0, "obst_level": 0, "multi_level": 0}
JOB = EpisodeJob(
    config_name="mine",
    cell=Cell("comb", "high"),
    episode={"episode_id": 3, "source_subtasks": [SUB], "target_subtasks": [SUB], "ee_type": "gripper"},
)
STATE = frozenset({Atom("OnTopOf", ("red_cube", "floor"))})


def demonstration(views: tuple[str, ...] = ()) -> Demonstration:
    side = JOB.side(Side.SOURCE)
    frame = Keyframe(0, "reset", 0, {"red_cube": ObjectState((0.3, 0.0, 0.5), ((0.3, 0.0, 0.5),) * 2)}, STATE)
    result = ExpertResult(True, (("pick_place", "full_success"),), ("red_cube",), ("red_cube",), None, 1, 0.1, 0.1)
    objects = ("floor", "red_cube")
    return Demonstration("Put every cube into the toy box.", objects, (frame,), result, side, "mine", views)


def test_a_failing_stage_is_recorded_as_that_stage_and_stands_for_none() -> None:
    run = EpisodeRun(JOB)

    def fails() -> int:
        raise MotionError("the arm was blocked")

    assert run.attempt("synthesis", fails) is None
    assert run.attempt("policy", lambda: 7) == 7
    assert [(e.stage, e.kind, e.message) for e in run.errors] == [("synthesis", "MotionError", "the arm was blocked")]


def test_the_problem_carries_the_cells_budget_the_target_robot_and_views_only_when_given() -> None:
    problem = stages.transfer_problem(JOB, demonstration(), STATE, ("floor", "red_cube"), {}, {})
    assert problem.budget == 30 and problem.embodiment is Embodiment.SUCTION
    assert problem.demo_images == () and problem.target_images == ()
    names = {"floor": "object_1", "red_cube": "object_2"}
    hidden = stages.transfer_problem(JOB, demonstration(), STATE, ("floor", "red_cube"), {"top": b"png"}, names)
    assert hidden.target_objects == ("object_1", "object_2")
    assert hidden.target_state == frozenset({Atom("OnTopOf", ("object_2", "object_1"))})
    assert [i.caption for i in hidden.target_images] == ["target top"]


def test_specify_splits_the_methods_time_into_reasoner_and_symbolic() -> None:
    clock = Stopwatch()

    class SlowMethod:
        name = "slow"

        def specify(self, problem: TransferProblem) -> TaskSpecification:
            with clock.measure("reasoner"):
                time.sleep(0.05)
            time.sleep(0.02)
            return TaskSpecification(problem.instruction, problem.target_objects, problem.embodiment, ())

    problem = stages.transfer_problem(JOB, demonstration(), STATE, ("floor", "red_cube"), {}, {})
    stages.specify(SlowMethod(), problem, clock)
    assert clock.seconds["reasoner"] >= 0.05
    assert 0.015 <= clock.seconds["symbolic"] < clock.seconds["reasoner"]


def test_the_program_is_asked_for_the_targets_api_with_the_sandbox_rules() -> None:
    asked: list[Any] = []

    class Writer:
        name = "writer"
        reads_images = False

        def write_code(self, request: Any) -> str:
            asked.append(request)
            return "activate_vacuum()\n"

    spec = TaskSpecification("do it", ("floor",), Embodiment.SUCTION, ())
    program = stages.synthesise_program(spec, Writer(), {"top": b"png"}, "- lid: a lid on a hinge")
    assert program.source == "activate_vacuum()\n" and program.embodiment is Embodiment.SUCTION
    assert "def activate_vacuum" in asked[0].api_reference and "import" in asked[0].api_reference
    assert asked[0].scene == "- lid: a lid on a hinge"
    assert [(i.caption, i.png) for i in asked[0].images] == [("target top", b"png")]


@dataclass
class FakeApi:
    seen: list[str] = field(default_factory=list)

    def functions(self) -> dict[str, Any]:
        def get_obj_pos(obj_name: str) -> list[float]:
            self.seen.append(obj_name)
            return [0.0, 0.0, 0.0]

        return {"get_obj_pos": get_obj_pos}


@dataclass
class FakeLive:
    api: FakeApi = field(default_factory=FakeApi)
    side: ScenarioSide = field(default_factory=lambda: JOB.side(Side.TARGET))

    def judge(self) -> tuple[tuple[str, Outcome], ...]:
        return (("pick_place", Outcome.FULL_SUCCESS),)


def test_the_program_runs_under_the_aliases_it_was_written_with() -> None:
    live = FakeLive()
    program = Program("get_obj_pos('object_2')\n", Embodiment.SUCTION, "fake", (), "")
    outcome = stages.execute(program, live, {"red_cube": "object_2"}, None)
    assert outcome.ok and live.api.seen == ["red_cube"]
    assert stages.judge(live) == (("pick_place", Outcome.FULL_SUCCESS),)


def test_an_episode_whose_reasoner_cannot_be_made_is_still_judged(monkeypatch: pytest.MonkeyPatch) -> None:
    class Tracker:
        goal_label = ("red_cube",)
        goal_sequence = ()

    class World:
        object_names = ("floor", "red_cube")

    @dataclass
    class Target(FakeLive):
        world: World = field(default_factory=World)
        tracker: Tracker = field(default_factory=Tracker)

        def observe(self) -> frozenset[Atom]:
            return STATE

    def no_reasoner(name: str, **options: Any) -> Any:
        raise ReasonerError(f"reasoner {name!r} needs a key")

    monkeypatch.setattr(episode_module, "open_scenario", lambda side: Target())
    monkeypatch.setattr(episode_module, "make_reasoner", no_reasoner)
    run = execute_episode(JOB)
    assert run.result is not None and run.result.success
    assert [(e.stage, e.kind) for e in run.result.errors] == [("specify", "ReasonerError")]
    assert run.demonstration is None and run.result.config == "mine" and run.result.axis == "comb"


def _spec(label: str) -> TaskSpecification:
    return TaskSpecification("i", ("floor",), Embodiment.GRIPPER, (), method=label)


def _program(spec: TaskSpecification) -> Program:
    return Program("pass\n", spec.embodiment, "fake", (), "pass")


def test_a_refused_operator_goes_back_to_the_method_and_the_next_program_is_kept(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    asked: list[tuple[str, ...]] = []

    def specify(refusals: tuple[Refusal, ...]) -> TaskSpecification:
        asked.append(tuple(r.operator for r in refusals))
        return _spec(f"round {len(asked)}")

    def synthesise(spec: TaskSpecification, reasoner: object, views: object, facts: str) -> Program:
        if spec.method == "round 1":
            raise OperatorRefused("OpenHingeLid", "operator OpenHingeLid: no motion", ("(not (Closed hinge_lid))",))
        return _program(spec)

    monkeypatch.setattr(stages, "synthesise_program", synthesise)
    run = EpisodeRun(JOB)
    spec, program = episode_module.specify_and_synthesise(run, specify, None, {}, "")
    assert asked == [(), ("OpenHingeLid",)]
    assert spec is not None and spec.method == "round 2" and program is not None
    assert run.errors == [], "a refusal the world model mended is not a failure"


def test_the_same_refusal_twice_or_past_the_budget_is_the_synthesis_failure(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = []

    def specify(refusals: tuple[Refusal, ...]) -> TaskSpecification:
        calls.append(refusals)
        return _spec("same")

    def same(spec: TaskSpecification, reasoner: object, views: object, facts: str) -> Program:
        raise OperatorRefused("GraspApple", "operator GraspApple: cannot", ())

    monkeypatch.setattr(stages, "synthesise_program", same)
    run = EpisodeRun(JOB)
    assert episode_module.specify_and_synthesise(run, specify, None, {}, "")[1] is None
    assert len(calls) == 2
    assert [(e.stage, e.kind) for e in run.errors] == [("synthesis", "OperatorRefused")]

    counter = iter(range(100))

    def fresh(spec: TaskSpecification, reasoner: object, views: object, facts: str) -> Program:
        name = f"Op{next(counter)}"
        raise OperatorRefused(name, f"operator {name}: cannot", ())

    monkeypatch.setattr(stages, "synthesise_program", fresh)
    calls.clear()
    run = EpisodeRun(JOB)
    assert episode_module.specify_and_synthesise(run, specify, None, {}, "")[1] is None
    assert len(calls) == episode_module.REFUSAL_ROUNDS + 1
    assert len(run.errors) == 1
