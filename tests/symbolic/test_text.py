"""The operator-block, literal and state text forms: round trips and bad input."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nesycr.errors import ParseError
from nesycr.symbolic import DEFAULT_PREDICATES, Atom, Forall, Literal, Operator
from nesycr.symbolic.text import (
    format_condition,
    format_operator,
    format_operators,
    format_state,
    parse_atom,
    parse_condition,
    parse_literal,
    parse_operators,
    parse_state,
)
from tests.symbolic.symbolic_strategies import conditions, literals, operators, states

CANONICAL = (
    "ApproachRedCube\n"
    "- Preconditions:\n"
    "\t(GripperOpen)\n"
    "\t(forall (?x - thing) (not (OnTopOf ?x red_cube)))\n"
    "- Effects:\n"
    "\t(GripperSurrounding red_cube)\n"
    "\n"
    "GraspRedCube\n"
    "- Preconditions:\n"
    "\t(GripperSurrounding red_cube)\n"
    "\t(not (GripperClosed))\n"
    "- Effects:\n"
    "\t(GripperHolding red_cube)\n"
    "\t(not (GripperSurrounding red_cube))\n"
    "\n"
    "Reset\n"
    "- Preconditions:\n"
    "\tNone\n"
    "- Effects:\n"
    "\t(GripperOpen)"
)


def test_canonical_text_round_trips_exactly() -> None:
    ops = parse_operators(CANONICAL, predicates=DEFAULT_PREDICATES)
    assert [op.name for op in ops] == ["ApproachRedCube", "GraspRedCube", "Reset"]
    assert ops[0].preconditions[1] == Forall("?x", "thing", (Literal(Atom("OnTopOf", ("?x", "red_cube")), False),))
    assert ops[2].preconditions == ()
    assert format_operators(ops) == CANONICAL


def test_lenient_input_reads_the_same_operators() -> None:
    loose = (
        "- ApproachRedCube\n"
        "  - Preconditions:\n"
        "    - (GripperOpen)\n"
        "    (forall   (?x - thing)   (not (OnTopOf ?x red_cube)))   \n"
        "- Effects:\n"
        "  - (GripperSurrounding red_cube)\n"
        "GraspRedCube\n"
        "- Preconditions:\n"
        "\n"
        "        (GripperSurrounding red_cube)\n"
        "\t- (not (GripperClosed))\n"
        "- effects\n"
        "\t(GripperHolding red_cube)\n"
        "\t(not (GripperSurrounding red_cube))\n\n\n"
        "Reset\n- Preconditions:\n - none\n- Effects:\n\t(GripperOpen)\n"
    )
    assert format_operators(parse_operators(loose)) == CANONICAL


def test_format_operator_prints_one_block_without_trailing_newline() -> None:
    op = Operator("Lift", (Literal(Atom("GripperHolding", ("a",))),), (Literal(Atom("OverOf", ("a", "b"))),))
    assert format_operator(op) == "Lift\n- Preconditions:\n\t(GripperHolding a)\n- Effects:\n\t(OverOf a b)"
    assert parse_operators("") == ()
    assert format_operators([]) == ""


@pytest.mark.parametrize(
    "text",
    [
        "(OnTopOf a b)",
        "(not (OnTopOf a b))",
        "(GripperOpen)",
        "(forall (?x - thing) (not (OnTopOf ?x a)))",
        "(forall (?x - t) (and (not (OnTopOf ?x a)) (OverOf a ?x)))",
    ],
)
def test_condition_text_round_trips(text: str) -> None:
    assert format_condition(parse_condition(text)) == text


def test_untyped_forall_ranges_over_things() -> None:
    assert parse_condition("(forall (?x) (Open ?x))") == parse_condition("(forall (?x - thing) (Open ?x))")


def test_parse_literal_and_atom() -> None:
    assert parse_literal("  (not (Open drawer)) ") == Literal(Atom("Open", ("drawer",)), False)
    assert parse_atom("(OnTopOf a b)") == Atom("OnTopOf", ("a", "b"))
    with pytest.raises(ParseError, match="cannot appear here"):
        parse_atom("(not (Open a))")
    with pytest.raises(ParseError, match="expected an atom"):
        parse_literal("(forall (?x - thing) (Open ?x))")


def test_state_text_is_a_sorted_dash_list() -> None:
    state = frozenset({Atom("OnTopOf", ("b", "a")), Atom("GripperOpen"), Atom("OnTopOf", ("a", "floor"))})
    text = format_state(state)
    assert text == "- (GripperOpen)\n- (OnTopOf a floor)\n- (OnTopOf b a)"
    assert parse_state(text) == state
    assert parse_state("  (OnTopOf b a)\n\n- (GripperOpen)\n-   (OnTopOf a floor)\n") == state
    assert format_state(frozenset()) == "" and parse_state("") == frozenset()


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("A\n- Preconditions:\n\t(GripperOpen)\n- Effects:\n", 1, 1, "action 'A' has no effects"),
        (
            "A\n- Preconditions:\n\t(GripperOpen)\n\nB\n- Preconditions:\n",
            5,
            1,
            "expected a literal or '- Effects:'",
        ),
        ("A\n- Preconditions:\n\tNone\n- Effects:\n\tNone\n", 5, 2, "'None' is only allowed"),
        ("A\n- Preconditions:\n\t(P a\n- Effects:\n\t(Q)\n", 3, 2, "never closed"),
        ("A\n- Preconditions:\n\t(P a))\n- Effects:\n\t(Q)\n", 3, 7, "no matching '('"),
        ("A\n- Preconditions:\n\t(P) (Q)\n- Effects:\n\t(Q)\n", 3, 6, "one literal per line"),
        ("A\n- Preconditions:\n\t(or (P) (Q))\n- Effects:\n\t(Q)\n", 3, 2, "'or' is not supported"),
        ("A\n- Preconditions:\n\t(and (P) (Q))\n- Effects:\n\t(Q)\n", 3, 2, "on its own line"),
        (
            "A\n- Preconditions:\n\t(P)\n- Effects:\n\t(forall (?x - t) (Q ?x))\n",
            5,
            2,
            "effects are literals",
        ),
        ("A\n- Preconditions:\n\t(P ?y)\n- Effects:\n\t(Q)\n", 1, 1, "not ground"),
        ("A\n- Effects:\n\t(Q)\n", 2, 1, "expected '- Preconditions:'"),
        ("A\nB\n- Preconditions:\n", 2, 1, "expected '- Preconditions:' after action 'A'"),
        ("A\n- Preconditions:\n\tNone\n\t(P)\n- Effects:\n\t(Q)\n", 4, 2, "'None' means no preconditions"),
        ("A\n- Preconditions:\n\t(P)\n\tNone\n- Effects:\n\t(Q)\n", 4, 2, "literals were listed before it"),
        ("(P a)\n", 1, 1, "outside any action"),
        ("- Preconditions:\n", 1, 1, "before any action name"),
        ("Pick Red Cube\n", 1, 1, "one word"),
        ("Pick:\n", 1, 1, "invalid action name"),
        ("A\n- Preconditions:\n\t(P (a))\n- Effects:\n\t(Q)\n", 3, 5, "nested expression"),
        ("A\n- Preconditions:\n\t()\n- Effects:\n\t(Q)\n", 3, 2, "empty parentheses"),
        ("A\n- Preconditions:\n\t(not (P) (Q))\n- Effects:\n\t(Q)\n", 3, 2, "exactly one atom"),
        ("A\n- Preconditions:\n\t(forall (?x ?y) (P ?x))\n- Effects:\n\t(Q)\n", 3, 10, "exactly one typed"),
        ("A\n- Preconditions:\n\t(forall (?x - t) (P a))\n- Effects:\n\t(Q)\n", 3, 2, "does not occur"),
        ("A\n- Preconditions:\n", 1, 1, "no '- Effects:' section"),
        ("A\n", 1, 1, "no '- Preconditions:' section"),
    ],
)
def test_bad_blocks_name_line_column_and_quote_the_line(text: str, line: int, column: int, message: str) -> None:
    with pytest.raises(ParseError, match=re.escape(message)) as info:
        parse_operators(text, source="patch.txt")
    err = info.value
    assert (err.line, err.column, err.source) == (line, column, "patch.txt")
    assert err.text == text.splitlines()[line - 1]
    assert f"patch.txt:{line}:{column}" in str(err) and repr(err.text) in str(err)


def test_predicate_set_checks_atoms_at_their_position() -> None:
    text = "A\n- Preconditions:\n\t(GripperOpen)\n- Effects:\n\t(OnTopOf a)\n"
    with pytest.raises(ParseError, match="takes 2 argument") as info:
        parse_operators(text, predicates=DEFAULT_PREDICATES)
    assert (info.value.line, info.value.column) == (5, 2)
    with pytest.raises(ParseError, match="did you mean OnTopOf"):
        parse_literal("(OnTopof a b)", predicates=DEFAULT_PREDICATES)
    assert parse_operators(text)[0].effects[0].atom.args == ("a",)


def test_bad_states() -> None:
    with pytest.raises(ParseError, match="true atoms only"):
        parse_state("- (not (Open a))")
    with pytest.raises(ParseError, match="ground atoms only") as info:
        parse_state("- (Open a)\n- (Open ?x)")
    assert info.value.line == 2
    with pytest.raises(ParseError, match="unknown predicate"):
        parse_state("- (Opne a)", predicates=DEFAULT_PREDICATES)


@settings(max_examples=200, deadline=None)
@given(st.lists(operators(), max_size=5))
def test_operator_text_round_trip(ops: list[Operator]) -> None:
    text = format_operators(ops)
    parsed = parse_operators(text)
    assert parsed == tuple(ops)
    assert format_operators(parsed) == text


@settings(max_examples=200, deadline=None)
@given(conditions)
def test_condition_round_trip(condition: Literal | Forall) -> None:
    assert parse_condition(format_condition(condition)) == condition


@settings(max_examples=100, deadline=None)
@given(literals())
def test_literal_round_trip(literal: Literal) -> None:
    assert parse_literal(str(literal)) == literal


@settings(max_examples=100, deadline=None)
@given(states)
def test_state_round_trip(state: frozenset[Atom]) -> None:
    assert parse_state(format_state(state)) == state


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("()-?ab PNone:\t\nPreconditionsEffects")), max_size=80))
def test_any_text_parses_or_raises_parse_error(text: str) -> None:
    try:
        parse_operators(text)
    except ParseError as err:
        assert err.line >= 1 and err.column >= 1
