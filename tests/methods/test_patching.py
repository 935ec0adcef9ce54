"""SEARCH/REPLACE patches over operator blocks, and how adaptation counts a bad one."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

from nesycr.errors import PatchError
from nesycr.methods.adaptation import adapt
from nesycr.methods.patching import apply_patch
from nesycr.methods.world_model import build_world_model
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.reasoning.protocol import PatchRequest, StageUsage
from nesycr.symbolic.atoms import Atom, Literal
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch
from nesycr.symbolic.text import format_operators
from tests.methods.tabletop_demos import PICK_FACTS, pick_place_demo, problem


def op(name: str, effect: str = "GripperOpen") -> Operator:
    return Operator(name, (), (Literal(Atom(effect)),))


A, B, C, X = op("A"), op("B"), op("C"), op("X", "GripperClosed")
PROCEDURE = (A, B, C, A, B, C, A, B, C)


def test_the_occurrence_nearest_the_failing_action_is_replaced() -> None:
    patch = Patch(format_operators([A, B]), format_operators([X]))
    for failing, start in [(0, 0), (4, 3), (7, 6), (8, 6), (5, 3)]:
        done = apply_patch(PROCEDURE, patch, failing)
        assert done.start == start
        assert done.procedure == (*PROCEDURE[:start], X, *PROCEDURE[start + 2 :])


def test_matching_ignores_layout_and_precondition_order() -> None:
    pre = (Literal(Atom("GripperOpen")), Literal(Atom("FingerGripper")))
    target = Operator("T", pre, (Literal(Atom("GripperClosed")),))
    text = "T\n- Preconditions:\n  (FingerGripper)\n      (GripperOpen)\n- Effects:\n (GripperClosed)\n"
    done = apply_patch((A, target, B), Patch(text, ""), 1)
    assert done.procedure == (A, B)


def test_no_match_is_an_error_that_names_the_search() -> None:
    with pytest.raises(PatchError, match=r"SEARCH side \(X\) does not occur"):
        apply_patch(PROCEDURE, Patch(format_operators([X]), format_operators([A])), 2)


def test_a_side_that_does_not_parse_is_an_error() -> None:
    with pytest.raises(PatchError, match="REPLACE side of the patch does not parse"):
        apply_patch(PROCEDURE, Patch(format_operators([A]), "Broken\n- Preconditions:\n\t(GripperOpen"), 0)
    with pytest.raises(PatchError, match="SEARCH side of the patch does not parse"):
        apply_patch(PROCEDURE, Patch("NoEffects\n- Preconditions:\n\tNone\n- Effects:\n", ""), 0)


def test_empty_search_inserts_before_the_failing_action() -> None:
    done = apply_patch((A, B, C), Patch("", format_operators([X])), 2)
    assert done.procedure == (A, B, X, C)
    assert apply_patch((A, B), Patch("", format_operators([X])), 2).procedure == (A, B, X)
    with pytest.raises(PatchError, match="empty"):
        apply_patch((A,), Patch("", ""), 0)


class Unmatched(OfflineReasoner):
    """Proposes a patch whose SEARCH is not in the procedure, then the real one."""

    def __init__(self, bad: int) -> None:
        super().__init__()
        self.bad = bad
        self.seen: list[PatchRequest] = []

    def propose_patch(self, request: PatchRequest) -> Patch:
        self.seen.append(request)
        if self.bad > 0:
            self.bad -= 1
            return Patch(format_operators([X]), "")
        return super().propose_patch(request)

    def usage(self) -> Mapping[str, StageUsage]:
        return super().usage()


def test_adaptation_counts_a_patch_that_does_not_apply_and_tells_the_reasoner() -> None:
    p = problem(pick_place_demo(), [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"])
    reasoner = Unmatched(bad=2)
    model = build_world_model(p.demo_states, p.demo_objects, p.instruction, reasoner)
    result = adapt(model, p.target_state, p.target_objects, p.embodiment, reasoner, budget=5)
    assert result.converged and result.used == 3 and result.errors == 2
    assert [s.applied for s in result.trace] == [False, False, True]
    assert result.trace[0].verdict.startswith("patch error: the SEARCH side (X) does not occur")
    assert len(reasoner.seen[2].history) == 2 and "patch error" in reasoner.seen[2].history[1].verdict


class UnknownType(OfflineReasoner):
    """Inserts an action quantified over a type nobody declared."""

    def propose_patch(self, request: PatchRequest) -> Patch:
        odd = "Odd\n- Preconditions:\n\t(forall (?b - block) (not (OnTopOf ?b red_cube)))\n- Effects:\n\t(GripperOpen)"
        return Patch("", odd)


def test_a_patch_the_symbolic_tool_cannot_check_is_refused_and_counted() -> None:
    p = problem(pick_place_demo(), [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"])
    reasoner = UnknownType()
    model = build_world_model(p.demo_states, p.demo_objects, p.instruction, reasoner)
    result = adapt(model, p.target_state, p.target_objects, p.embodiment, reasoner, budget=2)
    assert not result.converged and result.exhausted and result.errors == 2
    assert result.trace[0].verdict.startswith("symbolic error: forall over unknown type 'block'")
    assert result.procedure == model.operators
