"""Symbolic world model construction: merging, verification, re-asks, and the goal."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import pytest

from nesycr.errors import ReasonerError
from nesycr.methods.goal import default_goal
from nesycr.methods.world_model import build_world_model, check_transition, merge_unchanged
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.reasoning.protocol import (
    CodeRequest,
    GoalRequest,
    ObservationRequest,
    PatchRequest,
    StageUsage,
    TransitionRequest,
)
from nesycr.symbolic.atoms import Atom, Literal, State
from nesycr.symbolic.execution import Typing
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch
from nesycr.symbolic.predicates import DEFAULT_PREDICATES
from tests.methods.tabletop_demos import PICK, PICK_FACTS, Scene, atoms, hinge_demo, pick_place_demo


class Scripted:
    """Wraps the offline reasoner; spoils the first `bad` answers of chosen transitions."""

    name = "scripted"

    def __init__(self, bad: Mapping[int, int], goal: tuple[Literal, ...] | None = None) -> None:
        self.inner = OfflineReasoner()
        self.bad = dict(bad)
        self.goal = goal
        self.requests: list[TransitionRequest] = []

    def label_transition(self, request: TransitionRequest) -> Operator:
        self.requests.append(request)
        op = self.inner.label_transition(request)
        if self.bad.get(request.index, 0) > 0:
            self.bad[request.index] -= 1
            wrong = Literal(Atom("Open", ("toy_box",)))
            return replace(op, effects=(*op.effects, wrong))
        return op

    def translate_observation(self, request: ObservationRequest) -> State:
        return self.inner.translate_observation(request)

    def propose_goal(self, request: GoalRequest) -> tuple[Literal, ...] | None:
        return self.goal

    def propose_patch(self, request: PatchRequest) -> Patch:
        return self.inner.propose_patch(request)

    def write_code(self, request: CodeRequest) -> str:
        return self.inner.write_code(request)

    def usage(self) -> Mapping[str, StageUsage]:
        return self.inner.usage()


def test_one_verified_operator_per_change_bearing_transition() -> None:
    demo = pick_place_demo()
    model = build_world_model(demo.states, demo.objects, "put the cubes in the box", OfflineReasoner())
    assert len(model.operators) == len(model.states) - 1 == 8
    typing = Typing(objects=frozenset(demo.objects))
    for t, op in enumerate(model.operators):
        assert check_transition(model.states[t], model.states[t + 1], op, DEFAULT_PREDICATES, typing) is None
    assert model.reasks == 0 and all(a.accepted for a in model.trace)


def test_no_change_keyframes_are_merged_into_the_next_transition() -> None:
    demo = hinge_demo()  # the motion to the handle leaves a keyframe equal to the one before
    kept, index = merge_unchanged(demo.states)
    assert len(kept) == len(demo.states) - 1
    assert all(kept[i] != kept[i + 1] for i in range(len(kept) - 1))
    model = build_world_model(demo.states, demo.objects, "fruits in the box", OfflineReasoner())
    assert model.keyframes == index and all(op.effects for op in model.operators)
    grasp = next(op for op in model.operators if op.name == "GraspHingeHandle")
    assert any(str(c) == "(forall (?o - thing) (not (GripperSurrounding ?o)))" for c in grasp.preconditions)


def test_a_refused_answer_is_re_asked_with_the_mismatch() -> None:
    demo = pick_place_demo()
    reasoner = Scripted({2: 2})
    model = build_world_model(demo.states, demo.objects, "task", reasoner, max_tries=3)
    asked = [r for r in reasoner.requests if r.index == 2]
    assert len(asked) == 3 and asked[0].feedback == ""
    assert "(Open toy_box)" in asked[1].feedback and "disagree with the next state" in asked[1].feedback
    assert model.reasks == 2 and [a.accepted for a in model.trace if a.transition == 2] == [False, False, True]


def test_construction_fails_after_max_tries() -> None:
    demo = pick_place_demo()
    with pytest.raises(ReasonerError, match=r"transition 3 .* 2 tries.*\(Open toy_box\)"):
        build_world_model(demo.states, demo.objects, "task", Scripted({3: 5}), max_tries=2)


def test_unmet_precondition_is_a_mismatch() -> None:
    before = frozenset(atoms("(GripperOpen)", "(OnTopOf red_cube floor)"))
    after = before | atoms("(GripperSurrounding red_cube)")
    op = Operator("Bad", (Literal(Atom("GripperClosed")),), (Literal(Atom("GripperSurrounding", ("red_cube",))),))
    problem = check_transition(before, after, op, DEFAULT_PREDICATES, Typing())
    assert problem is not None and "(GripperClosed)" in problem and "do not hold" in problem


def test_default_goal_is_what_actions_made_true_without_effector_atoms() -> None:
    demo = pick_place_demo()
    model = build_world_model(demo.states, demo.objects, "task", OfflineReasoner())
    assert set(model.goal) == {Literal(a) for a in atoms("(InsideOf red_cube toy_box)", "(InsideOf blue_cube toy_box)")}
    assert model.goal == model.default_goal == default_goal(model.states, model.operators)


def test_the_hinge_goal_includes_the_closed_lid() -> None:
    demo = hinge_demo()
    model = build_world_model(demo.states, demo.objects, "task", OfflineReasoner())
    assert Literal(Atom("Closed", ("hinge_lid",))) in model.goal


def test_reasoner_may_override_the_goal() -> None:
    demo = pick_place_demo()
    mine = (Literal(Atom("InsideOf", ("red_cube", "toy_box"))),)
    model = build_world_model(demo.states, demo.objects, "task", Scripted({}, goal=mine))
    assert model.goal == mine and len(model.default_goal) == 2


def test_unknown_predicate_in_a_state_is_refused() -> None:
    s = Scene(PICK, PICK_FACTS)
    with pytest.raises(Exception, match="unknown predicate 'Glued'"):
        build_world_model([*s.states, frozenset({Atom("Glued", ("red_cube",))})], PICK, "t", OfflineReasoner())
