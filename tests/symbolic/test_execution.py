"""execute / verify / rollout: Algorithm 1's semantics, unit cases and hypothesis properties."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nesycr.errors import SymbolicError
from nesycr.symbolic import (
    Atom,
    Forall,
    Literal,
    Operator,
    Typing,
    apply_effects,
    execute,
    objects_of,
    rollout,
    state_difference,
    verify,
    violations,
)
from nesycr.symbolic.text import parse_condition, parse_operators, parse_state
from tests.symbolic.symbolic_strategies import OBJECTS, atoms, literals, operators, states


def lit(text: str) -> Literal:
    c = parse_condition(text)
    assert isinstance(c, Literal)
    return c


def expected_violations(state: frozenset[Atom], op: Operator, typing: Typing) -> set[Literal]:
    """An independent oracle: expand every forall by hand over the state's and operator's objects."""
    universe = {a for atom in state for a in atom.args} | set(op.objects) | set(typing.objects)
    out: set[Literal] = set()
    for c in op.preconditions:
        if isinstance(c, Forall):
            members = universe if c.type_name in {"thing", "object"} else set(typing.types[c.type_name]) & universe
            ground = [
                Literal(Atom(b.atom.predicate, tuple(o if a == c.variable else a for a in b.atom.args)), b.positive)
                for o in members
                for b in c.body
            ]
        else:
            ground = [c]
        out.update(g for g in ground if (g.atom in state) != g.positive)
    return out


TYPING = Typing(types={"block": frozenset({"a", "b", "red_cube"})})


def test_execute_returns_the_successor_or_the_violated_literals() -> None:
    [grasp] = parse_operators(
        "Grasp\n- Preconditions:\n\t(GripperSurrounding a)\n\t(not (GripperClosed))\n"
        "\t(forall (?x - thing) (not (OnTopOf ?x a)))\n- Effects:\n\t(GripperHolding a)\n\t(GripperClosed)\n"
        "\t(not (GripperSurrounding a))"
    )
    ready = parse_state("- (GripperSurrounding a)\n- (OnTopOf a table)")
    successor, violated = execute(ready, grasp)
    assert violated == () and successor == parse_state("- (GripperHolding a)\n- (GripperClosed)\n- (OnTopOf a table)")
    blocked = ready | {Atom("OnTopOf", ("b", "a")), Atom("GripperClosed")}
    successor, violated = execute(blocked, grasp)
    assert successor is None
    assert violated == (lit("(not (GripperClosed))"), lit("(not (OnTopOf b a))"))
    result = verify(blocked, grasp)
    assert not result and result.state is None and result.violated == violated
    assert verify(ready, grasp).passed


def test_forall_universe_follows_the_state_not_the_start() -> None:
    ops = parse_operators(
        "Spawn\n- Preconditions:\n\tNone\n- Effects:\n\t(OnTopOf lid box)\n\n"
        "Open\n- Preconditions:\n\t(forall (?x - thing) (not (OnTopOf ?x box)))\n- Effects:\n\t(Open box)"
    )
    result = rollout(frozenset({Atom("Closed", ("box",))}), ops, [lit("(Open box)")])
    assert result.failed_index == 1 and result.failed == ops[1]
    assert result.violated == (lit("(not (OnTopOf lid box))"),)
    assert result.executed == ops[:1] and result.remaining == ()
    assert result.state == frozenset({Atom("Closed", ("box",)), Atom("OnTopOf", ("lid", "box"))})
    assert not result.valid and not result.goal_satisfied and not result.success


def test_forall_over_a_declared_type_and_unknown_types() -> None:
    cond = Forall("?x", "block", (lit("(not (OnTopOf ?x red_cube))"),))
    state = frozenset({Atom("OnTopOf", ("a", "red_cube")), Atom("OnTopOf", ("toy_box", "red_cube"))})
    assert violations(state, [cond], TYPING) == (lit("(not (OnTopOf a red_cube))"),)
    with pytest.raises(SymbolicError, match="unknown type 'gadget'"):
        violations(state, [Forall("?x", "gadget", (lit("(Open ?x)"),))])


def test_delete_then_add_so_an_atom_both_deleted_and_added_stays_true() -> None:
    op = Operator("Move", (), (lit("(not (OnTopOf a b))"), lit("(OnTopOf a b)"), lit("(not (Open c))")))
    after = apply_effects(frozenset({Atom("OnTopOf", ("a", "b")), Atom("Open", ("c",))}), op)
    assert after == frozenset({Atom("OnTopOf", ("a", "b"))})
    added, removed = state_difference(frozenset({Atom("Open", ("c",))}), after)
    assert added == {Atom("OnTopOf", ("a", "b"))} and removed == {Atom("Open", ("c",))}


def test_rollout_success_and_goal_dimensions() -> None:
    ops = parse_operators("A\n- Preconditions:\n\t(P)\n- Effects:\n\t(Q a)\n\t(not (P))")
    start = frozenset({Atom("P")})
    done = rollout(start, ops, [lit("(Q a)"), lit("(not (P))")])
    assert done.valid and done.goal_satisfied and done.success and done.unmet_goal == ()
    assert done.states == (start, frozenset({Atom("Q", ("a",))}))
    short = rollout(start, ops, [lit("(Q b)")])
    assert short.valid and not short.goal_satisfied and short.unmet_goal == (lit("(Q b)"),)
    assert rollout(start, (), ()).success and rollout(start, ops).goal == ()


@settings(max_examples=300, deadline=None)
@given(states, operators(), st.booleans())
def test_verify_matches_an_independent_oracle(state: frozenset[Atom], op: Operator, typed: bool) -> None:
    typing = Typing(types={"block": frozenset(OBJECTS[:3])}, objects=frozenset(OBJECTS) if typed else frozenset())
    result = verify(state, op, typing)
    expected = expected_violations(state, op, typing)
    assert set(result.violated) == expected and len(result.violated) == len(expected)
    assert result.passed == (not expected)
    if result.passed:
        assert result.state == (state - op.delete) | op.add
        assert op.add <= result.state and not ((op.delete - op.add) & result.state)
    successor, violated = execute(state, op, typing)
    assert (successor, violated) == (result.state, result.violated)


@settings(max_examples=200, deadline=None)
@given(states, st.lists(operators(), max_size=6), st.lists(literals(), max_size=3))
def test_rollout_is_verify_applied_in_turn(
    state: frozenset[Atom], procedure: list[Operator], goal: list[Literal]
) -> None:
    typing = Typing(types={"block": frozenset(OBJECTS[:3])})
    result = rollout(state, procedure, goal, typing)
    current = state
    for i, op in enumerate(procedure):
        step = verify(current, op, typing)
        if not step.passed:
            assert result.failed_index == i and result.violated == step.violated
            break
        assert step.state is not None
        current = step.state
        assert result.states[i + 1] == current
    else:
        assert result.failed_index is None and result.violated == ()
    assert result.state == current and len(result.states) == len(result.executed) + 1
    assert result.executed + ((result.failed,) if result.failed else ()) + result.remaining == tuple(procedure)
    holds = all(g.holds(current) for g in goal)
    assert result.goal_satisfied == (result.valid and holds)
    assert set(result.unmet_goal) == {g for g in goal if not g.holds(current)}


@settings(max_examples=200, deadline=None)
@given(states, st.lists(operators(), max_size=4), st.lists(operators(), max_size=4))
def test_rollout_of_a_concatenation_resumes_from_the_reached_state(
    state: frozenset[Atom], first: list[Operator], second: list[Operator]
) -> None:
    head = rollout(state, first, (), TYPING)
    whole = rollout(state, first + second, (), TYPING)
    if not head.valid:
        assert whole.failed_index == head.failed_index and whole.state == head.state
        return
    tail = rollout(head.state, second, (), TYPING)
    assert whole.state == tail.state
    assert whole.failed_index == (None if tail.failed_index is None else len(first) + tail.failed_index)


@settings(max_examples=200, deadline=None)
@given(states, atoms())
def test_ground_literals_hold_exactly_by_membership(state: frozenset[Atom], atom: Atom) -> None:
    assert Literal(atom).holds(state) == (atom in state)
    assert Literal(atom, False).holds(state) == (atom not in state)
    assert Literal(atom).negate() == Literal(atom, False)
    assert objects_of([atom]) == set(atom.args)
