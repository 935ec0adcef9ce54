"""Values that used to be constructible while invalid, now refused where they are built."""

from __future__ import annotations

import pytest

from nesycr.errors import ArityError, SymbolicError, UnknownPredicateError
from nesycr.symbolic import (
    Atom,
    Domain,
    Literal,
    Operator,
    Parameter,
    PlanStep,
    Predicate,
    PredicateSet,
    Problem,
    Rollout,
    Schema,
    Typing,
    Verification,
    condition_literals,
    parse_condition,
    rollout,
)

P = PredicateSet([Predicate("on", 2, "?a on ?b"), Predicate("clear", 1, "?x is clear")])
ON = Atom("on", ("a", "b"))


def _domain(schema: Schema) -> Domain:
    params = (("on", (Parameter("?a", "object"), Parameter("?b", "object"))), ("clear", (Parameter("?x", "object"),)))
    return Domain("d", (":strips",), (), (), P, params, (schema,))


def test_atom_refuses_a_string_for_its_argument_tuple() -> None:
    with pytest.raises(SymbolicError, match="tuple of names"):
        Atom("on", "ab")  # type: ignore[arg-type]
    assert Atom("on", ["a", "b"]).args == ("a", "b")  # type: ignore[arg-type]


def test_literal_sign_must_be_a_bool() -> None:
    with pytest.raises(SymbolicError, match="True or False"):
        Literal(ON, 1)  # type: ignore[arg-type]


def test_predicate_arity_must_be_a_whole_number_and_signature_names_every_argument() -> None:
    with pytest.raises(SymbolicError, match="whole number"):
        Predicate("p", True, "")
    with pytest.raises(SymbolicError, match="whole number"):
        Predicate("p", 1.5, "")  # type: ignore[arg-type]
    assert Predicate("p", 10, "").signature == "(p ?a ?b ?c ?d ?e ?f ?g ?h ?i ?j)"
    assert Predicate("p", 1, "").signature == "(p ?x)"
    assert Predicate("p", 0, "").signature == "(p)"


def test_verification_and_rollout_refuse_contradictory_fields() -> None:
    with pytest.raises(SymbolicError, match="passed verification"):
        Verification(True, None)
    with pytest.raises(SymbolicError, match="failed verification"):
        Verification(False, frozenset(), ())
    op = Operator("stack", (Literal(Atom("clear", ("b",))),), (Literal(ON),))
    with pytest.raises(SymbolicError, match="outside"):
        Rollout(frozenset(), (op,), 1, (Literal(ON),), (), (), frozenset())
    with pytest.raises(SymbolicError, match="exactly when"):
        Rollout(frozenset(), (op,), None, (Literal(ON),), (), (), frozenset())
    failed = rollout(frozenset(), (op,))
    assert (failed.failed_index, failed.violated, failed.success) == (0, (Literal(Atom("clear", ("b",))),), False)


def test_typing_is_a_frozen_copy_of_what_it_was_given() -> None:
    blocks = {"a", "b"}
    types = {"block": blocks}
    typing = Typing(types=types, objects={"c"})  # type: ignore[arg-type]
    blocks.add("z")
    types["table"] = {"t"}
    assert typing.members("block", frozenset({"a", "z"})) == frozenset({"a"})
    assert "table" not in typing.types and typing.objects == frozenset({"c"})


def test_domain_refuses_schemas_over_unknown_or_misused_predicates() -> None:
    good = Schema("stack", (Parameter("?x", "object"),), (), (Literal(Atom("clear", ("?x",))),))
    assert _domain(good).schema("STACK") == good
    with pytest.raises(UnknownPredicateError):
        _domain(Schema("s", (Parameter("?x", "object"),), (), (Literal(Atom("holding", ("?x",))),)))
    with pytest.raises(ArityError):
        _domain(Schema("s", (Parameter("?x", "object"),), (parse_condition("(forall (?y - object) (on ?y))"),), ()))
    with pytest.raises(SymbolicError, match="declares 1 parameter"):
        Domain("d", (), (), (), P, (("on", (Parameter("?a"),)),), ())


def test_problem_and_plan_step_refuse_what_they_cannot_hold() -> None:
    with pytest.raises(SymbolicError, match="ground atoms"):
        Problem("p", "d", (), (), frozenset({Atom("on", ("?x", "b"))}), ())
    with pytest.raises(SymbolicError, match="goal is a Literal or Forall"):
        Problem("p", "d", (), (), frozenset(), (ON,))  # type: ignore[arg-type]
    with pytest.raises(SymbolicError, match="invalid object"):
        PlanStep("move", ("a b",))
    assert str(PlanStep("move", ["a", "b"])) == "(move a b)"  # type: ignore[arg-type]


def test_condition_literals_lists_a_forall_body_unexpanded() -> None:
    forall = parse_condition("(forall (?y - object) (and (on ?y a) (not (clear ?y))))")
    assert condition_literals(forall) == forall.body  # type: ignore[union-attr]
    assert condition_literals(Literal(ON)) == (Literal(ON),)
