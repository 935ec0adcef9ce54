"""The offline reasoner's labelling, roles, naming and lifting, on hand-built transitions."""

from __future__ import annotations

import itertools

import pytest

from nesycr.embodiment import Embodiment
from nesycr.errors import ReasonerError
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.reasoning.offline.lifting import lift_all
from nesycr.reasoning.offline.naming import action_name, camel
from nesycr.reasoning.offline.roles import infer_roles, state_changes
from nesycr.reasoning.offline.search import ground, typed_pools
from nesycr.reasoning.protocol import CodeRequest, ObservationRequest, TransitionRequest
from nesycr.symbolic.atoms import Atom, State
from nesycr.symbolic.predicates import DEFAULT_PREDICATES
from nesycr.symbolic.text import parse_atom

OBJECTS = ("floor", "toy_box", "red_cube", "blue_cube")


def state(*texts: str) -> State:
    return frozenset(parse_atom(t) for t in texts)


BASE = ("(GripperOpen)", "(FingerGripper)", "(OnTopOf toy_box floor)", "(OnTopOf blue_cube floor)")


def request(before: State, after: State, demo: tuple[State, ...] = ()) -> TransitionRequest:
    return TransitionRequest(0, "task", OBJECTS, DEFAULT_PREDICATES, before, after, demonstration=demo)


def pre_texts(before: State, after: State, demo: tuple[State, ...] = ()) -> set[str]:
    op = OfflineReasoner().label_transition(request(before, after, demo))
    return {str(c) for c in op.preconditions}


def test_approach_needs_an_open_empty_gripper_and_a_clear_object() -> None:
    before = state(*BASE, "(OnTopOf red_cube floor)")
    after = before | state("(GripperSurrounding red_cube)")
    op = OfflineReasoner().label_transition(request(before, after))
    assert op.name == "ApproachRedCube"
    assert [str(e) for e in op.effects] == ["(GripperSurrounding red_cube)"]
    assert {str(c) for c in op.preconditions} == {
        "(GripperOpen)",
        "(FingerGripper)",
        "(not (GripperSurrounding red_cube))",
        "(forall (?o - thing) (not (OnTopOf ?o red_cube)))",
        "(forall (?o - thing) (not (GripperSurrounding ?o)))",
        "(forall (?o - thing) (not (GripperHolding ?o)))",
    }


def test_grasp_deletes_what_held_and_requires_it() -> None:
    before = state(*BASE, "(OnTopOf red_cube floor)", "(GripperSurrounding red_cube)")
    after = (before - state("(GripperOpen)", "(GripperSurrounding red_cube)")) | state(
        "(GripperClosed)", "(GripperHolding red_cube)"
    )
    op = OfflineReasoner().label_transition(request(before, after))
    assert op.name == "GraspRedCube"
    pre = {str(c) for c in op.preconditions}
    assert {"(GripperOpen)", "(GripperSurrounding red_cube)", "(not (GripperHolding red_cube))"} <= pre
    assert "(OnTopOf blue_cube floor)" not in pre  # unrelated facts are not preconditions


def test_putting_into_a_box_needs_the_lid_the_demonstration_closed_right_after() -> None:
    objs = ("floor", "body", "lid", "handle", "apple")
    s0 = state("(Open lid)", "(OnTopOf body floor)", "(GripperHolding apple)", "(GripperClosed)", "(OverOf apple body)")
    s1 = (s0 - state("(OverOf apple body)", "(GripperHolding apple)", "(GripperClosed)")) | state(
        "(InsideOf apple body)", "(GripperOpen)"
    )
    s2 = (s1 - state("(GripperOpen)")) | state("(GripperClosed)", "(GripperHolding handle)")
    s3 = (s2 - state("(Open lid)")) | state("(Closed lid)")
    demo = (s0, s1, s2, s3)
    op = OfflineReasoner().label_transition(
        TransitionRequest(1, "t", objs, DEFAULT_PREDICATES, s0, s1, demonstration=demo)
    )
    assert op.name == "ReleaseAppleIntoBody"
    assert "(not (Closed lid))" in {str(c) for c in op.preconditions}
    roles = infer_roles(objs, demo, state_changes(demo))
    assert roles.handle_of == {"handle": "lid"} and "apple" in roles.movable and "body" in roles.container


def test_no_change_transition_is_refused() -> None:
    s = state(*BASE)
    with pytest.raises(ReasonerError, match="changes no atom"):
        OfflineReasoner().label_transition(request(s, s))


def test_roles_come_from_behaviour_not_names() -> None:
    s0 = state("(GripperOpen)", "(OnTopOf b a)", "(OnTopOf c a)", "(OnTopOf d c)")
    s1 = s0 | state("(GripperSurrounding d)")
    roles = infer_roles(("a", "b", "c", "d"), [s0, s1], state_changes((s0, s1)))
    assert roles.surface == {"a"} and roles.movable == {"d", "b"} and roles.support == {"a", "c"}
    assert roles.types()["destination"] == {"a", "c"}


def test_names_follow_the_change() -> None:
    assert camel("bottom_drawer-handle.2") == "BottomDrawerHandle2"
    before = state("(VacuumInactive)", "(VacuumSuction)", "(OnTopOf blue_cube floor)")
    op = OfflineReasoner().label_transition(request(before, before | state("(VacuumAligned blue_cube)")))
    assert op.name == "AlignWithBlueCube"
    assert action_name((), ()) == "Change"
    paddle = OfflineReasoner().label_transition(
        request(state(*BASE), (state(*BASE) - state("(GripperOpen)")) | state("(GripperClosed)"))
    )
    assert paddle.name == "CloseGripper"
    assert "(forall (?o - thing) (not (GripperHolding ?o)))" in {str(c) for c in paddle.preconditions}


def test_lifting_types_objects_by_role_and_keeps_containers_constant() -> None:
    before = state(*BASE, "(GripperHolding red_cube)", "(GripperClosed)", "(OverOf red_cube toy_box)")
    before = before - state("(GripperOpen)")
    after = (before - state("(OverOf red_cube toy_box)", "(GripperHolding red_cube)", "(GripperClosed)")) | state(
        "(InsideOf red_cube toy_box)", "(GripperOpen)"
    )
    op = OfflineReasoner().label_transition(request(before, after))
    roles = infer_roles(OBJECTS, [before, after], state_changes((before, after)))
    (schema,) = lift_all([op], roles)
    assert [(p.name, p.type_name) for p in schema.parameters] == [("?x1", "movable")]
    assert schema.ground(["blue_cube"]).add == {Atom("InsideOf", ("blue_cube", "toy_box")), Atom("GripperOpen")}


def test_a_lifted_push_grounds_only_with_objects_the_demonstration_pushed() -> None:
    """comb_high 1012 of stress grid 77003: a demonstrated sweep of a piece, lifted with the piece
    as a `movable`, was reused to shove a fruit the demonstration had only carried."""
    objs = ("floor", "board", "box", "piece", "apple")
    rest = ("(FingerGripper)", "(OnTopOf board floor)", "(OnTopOf box floor)")
    s0 = state(*rest, "(GripperClosed)", "(OnTopOf piece board)", "(OnTopOf apple floor)")
    s1 = (s0 - state("(OnTopOf piece board)")) | state("(InsideOf piece box)")
    s2 = (s1 - state("(GripperClosed)")) | state("(GripperOpen)", "(GripperSurrounding apple)")
    s3 = (s2 - state("(GripperOpen)", "(GripperSurrounding apple)")) | state(
        "(GripperClosed)", "(GripperHolding apple)"
    )
    s4 = (s3 - state("(OnTopOf apple floor)")) | state("(OverOf apple box)")
    demo = (s0, s1, s2, s3, s4)
    reasoner = OfflineReasoner()
    ops = [
        reasoner.label_transition(TransitionRequest(t, "t", objs, DEFAULT_PREDICATES, b, a, demonstration=demo))
        for t, (b, a) in enumerate(itertools.pairwise(demo), start=1)
    ]
    roles = infer_roles(objs, demo, state_changes(demo))
    assert roles.pushed == {"piece"} and {"piece", "apple"} <= roles.movable
    schemas = lift_all(ops, roles)
    push = next(s for s in schemas if any(e.atom.predicate == "InsideOf" for e in s.effects))
    lift = next(s for s in schemas if any(e.atom.predicate == "OverOf" for e in s.effects))
    assert push.parameters[0].type_name == "pushed" and lift.parameters[0].type_name == "movable"
    pools = typed_pools(roles, objs)
    pushes = {e.atom.args[0] for op in ground(push, pools) for e in op.effects if e.atom.predicate == "InsideOf"}
    carries = {e.atom.args[0] for op in ground(lift, pools) for e in op.effects if e.atom.predicate == "OverOf"}
    assert pushes == {"piece"} and carries == {"piece", "apple"}


def test_observation_translation_returns_the_reference_state_or_refuses() -> None:
    reasoner = OfflineReasoner()
    s = state(*BASE)
    ok = ObservationRequest("target", "t", OBJECTS, DEFAULT_PREDICATES, reference_state=s)
    assert reasoner.translate_observation(ok) == s
    with pytest.raises(ReasonerError, match="cannot read images"):
        reasoner.translate_observation(ObservationRequest("target", "t", OBJECTS, DEFAULT_PREDICATES))
    assert reasoner.usage()["translate_observation"].calls == 2
    assert reasoner.usage()["translate_observation"].failures == 1


def test_write_code_without_the_code_writer_is_a_reasoner_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import nesycr.reasoning.offline.reasoner as module

    monkeypatch.setattr(module, "CODEGEN_MODULE", "nesycr.reasoning.offline.no_such_codegen")
    request = CodeRequest("t", OBJECTS, Embodiment.GRIPPER, (), "api")
    with pytest.raises(ReasonerError, match="offline code synthesis is not available"):
        OfflineReasoner().write_code(request)


def test_max_depth_must_be_positive() -> None:
    with pytest.raises(ReasonerError, match="max_depth"):
        OfflineReasoner(max_depth=0)
    with pytest.raises(ReasonerError, match="deep_depth must be at least max_depth"):
        OfflineReasoner(max_depth=4, deep_depth=3)


def test_leaving_the_last_object_is_a_side_effect_not_a_prerequisite() -> None:
    before = state(*BASE, "(OnTopOf red_cube floor)", "(GripperSurrounding blue_cube)")
    after = (before - state("(GripperSurrounding blue_cube)")) | state("(GripperSurrounding red_cube)")
    op = OfflineReasoner().label_transition(request(before, after))
    assert op.name == "ApproachRedCube"
    assert "(not (GripperSurrounding blue_cube))" in {str(e) for e in op.effects}
    assert "(GripperSurrounding blue_cube)" not in {str(c) for c in op.preconditions}


def test_the_one_loose_object_is_taken_as_the_handle_of_the_one_unmoved_drawer() -> None:
    objects = ("floor", "cabinet", "low", "low_handle", "high", "high_handle")
    s0 = state("(GripperOpen)", "(OnTopOf cabinet floor)", "(Closed low)", "(Open high)")
    s1 = (s0 - state("(GripperOpen)")) | state("(GripperClosed)", "(GripperHolding low_handle)")
    s2 = (s1 - state("(Closed low)")) | state("(Open low)")
    roles = infer_roles(objects, [s0, s1, s2], state_changes((s0, s1, s2)))
    assert roles.handle_of == {"low_handle": "low", "high_handle": "high"}
    assert "high_handle" not in roles.surface and "floor" in roles.surface
    crowded = infer_roles((*objects, "spare"), [s0, s1, s2], state_changes((s0, s1, s2)))
    assert crowded.handle_of == {"low_handle": "low"}  # two loose objects: no guess
