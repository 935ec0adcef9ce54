"""Atoms, literals, foralls, operators, schemas and the predicate set: valid by construction."""

from __future__ import annotations

import pytest

from nesycr.errors import ArityError, SymbolicError, UnknownPredicateError
from nesycr.symbolic import (
    DEFAULT_PREDICATES,
    Atom,
    Forall,
    Literal,
    Operator,
    Parameter,
    Predicate,
    PredicateSet,
    Schema,
    objects_of,
    state_of,
)

FIGURE_6 = [
    ("OverOf", 2),
    ("OnTopOf", 2),
    ("InsideOf", 2),
    ("Open", 1),
    ("Closed", 1),
    ("FingerGripper", 0),
    ("VacuumSuction", 0),
    ("GripperSurrounding", 1),
    ("GripperHolding", 1),
    ("GripperOpen", 0),
    ("GripperClosed", 0),
    ("VacuumAligned", 1),
    ("VacuumAttached", 1),
    ("VacuumActive", 0),
    ("VacuumInactive", 0),
]


def test_atoms_and_literals_print_and_compare_by_value() -> None:
    atom = Atom("OnTopOf", ["a", "b"])  # type: ignore[arg-type]
    assert atom.args == ("a", "b") and str(atom) == "(OnTopOf a b)" and str(Atom("GripperOpen")) == "(GripperOpen)"
    assert Literal(atom, False) == Literal(Atom("OnTopOf", ("a", "b")), False)
    assert str(Literal(atom, False)) == "(not (OnTopOf a b))"
    assert hash(atom) == hash(Atom("OnTopOf", ("a", "b")))
    assert Atom("P", ("?x", "b")).substitute({"?x": "a"}) == Atom("P", ("a", "b"))
    assert not Atom("P", ("?x",)).is_ground and Atom("P", ("x",)).is_ground


@pytest.mark.parametrize("bad", [("", ()), ("On Top", ()), ("(P)", ()), ("P", ("a b",)), ("P", ("",)), ("1P", ())])
def test_invalid_names_are_refused(bad: tuple[str, tuple[str, ...]]) -> None:
    with pytest.raises(SymbolicError):
        Atom(*bad)


def test_literal_needs_an_atom() -> None:
    with pytest.raises(SymbolicError, match="wraps an Atom"):
        Literal("(P a)")  # type: ignore[arg-type]


def test_forall_validation_substitution_and_expansion() -> None:
    body = (Literal(Atom("OnTopOf", ("?x", "?y")), False),)
    cond = Forall("?x", "thing", body)
    assert str(cond) == "(forall (?x - thing) (not (OnTopOf ?x ?y)))"
    bound = cond.substitute({"?x": "ignored", "?y": "a"})
    assert bound.body == (Literal(Atom("OnTopOf", ("?x", "a")), False),) and bound.is_ground
    assert bound.expand(["c", "b", "c"]) == (
        Literal(Atom("OnTopOf", ("b", "a")), False),
        Literal(Atom("OnTopOf", ("c", "a")), False),
    )
    with pytest.raises(SymbolicError, match="empty body"):
        Forall("?x", "thing", ())
    with pytest.raises(SymbolicError, match="does not occur"):
        Forall("?x", "thing", (Literal(Atom("Open", ("a",))),))
    with pytest.raises(SymbolicError, match="write it as"):
        Forall("x", "thing", body)


def test_states_hold_ground_atoms_only() -> None:
    state = state_of([Atom("Open", ("a",)), Atom("Open", ("a",)), Atom("OnTopOf", ("b", "a"))])
    assert len(state) == 2 and objects_of(state) == {"a", "b"}
    with pytest.raises(SymbolicError, match="ground atoms only"):
        state_of([Atom("Open", ("?x",))])
    with pytest.raises(SymbolicError, match="atoms only"):
        state_of(["(Open a)"])  # type: ignore[list-item]


def test_operator_sets_and_groundness() -> None:
    forall = Forall("?x", "thing", (Literal(Atom("OnTopOf", ("?x", "a")), False),))
    op = Operator(
        "Pick",
        (Literal(Atom("GripperOpen")), Literal(Atom("GripperClosed"), False), forall),
        (Literal(Atom("GripperHolding", ("a",))), Literal(Atom("GripperOpen"), False)),
        description="ignored by equality",
    )
    assert op.positive_preconditions == {Atom("GripperOpen")}
    assert op.negative_preconditions == {Atom("GripperClosed")}
    assert op.quantified_preconditions == (forall,)
    assert op.add == {Atom("GripperHolding", ("a",))} and op.delete == {Atom("GripperOpen")}
    assert op.objects == {"a"}
    assert op == Operator(op.name, op.preconditions, op.effects) and str(op) == "Pick"
    with pytest.raises(SymbolicError, match=r"not ground: \?y unbound"):
        Operator("Bad", (Literal(Atom("Open", ("?y",))),), ())
    with pytest.raises(SymbolicError, match="Literal or Forall"):
        Operator("Bad", (Atom("Open", ("a",)),), ())  # type: ignore[arg-type]
    with pytest.raises(SymbolicError, match="an effect is a Literal"):
        Operator("Bad", (), (forall,))  # type: ignore[arg-type]


def test_schema_grounding() -> None:
    schema = Schema(
        "stack",
        (Parameter("?a", "block"), Parameter("?b", "block")),
        (Literal(Atom("clear", ("?b",))), Forall("?x", "block", (Literal(Atom("on", ("?x", "?a")), False),))),
        (Literal(Atom("on", ("?a", "?b"))),),
    )
    op = schema.ground(["x", "y"])
    assert op.name == "stack_x_y" and op.effects == (Literal(Atom("on", ("x", "y"))),)
    assert op.preconditions[1] == Forall("?x", "block", (Literal(Atom("on", ("?x", "x")), False),))
    assert schema.ground({"?a": "x", "?b": "y"}, name="S") == Operator("S", op.preconditions, op.effects)
    assert [o.name for o in schema.groundings({"block": ["p", "q"]}, distinct=True)] == ["stack_p_q", "stack_q_p"]
    assert len(list(schema.groundings({"block": ["p", "q"]}))) == 4
    with pytest.raises(SymbolicError, match="2 parameter"):
        schema.ground(["x"])
    with pytest.raises(SymbolicError, match=r"no value for \?b"):
        schema.ground({"?a": "x"})
    with pytest.raises(SymbolicError, match="no objects of type 'block'"):
        list(schema.groundings({"thing": ["p"]}))
    with pytest.raises(SymbolicError, match="repeats a parameter"):
        Schema("s", (Parameter("?a"), Parameter("?a")))
    with pytest.raises(SymbolicError, match=r"uses \?z without declaring"):
        Schema("s", (), (), (Literal(Atom("on", ("?z", "a"))),))
    with pytest.raises(SymbolicError, match="must be a variable"):
        Parameter("a")


def test_default_predicates_are_figure_6() -> None:
    assert [(p.name, p.arity) for p in DEFAULT_PREDICATES] == FIGURE_6
    assert all(p.definition for p in DEFAULT_PREDICATES)
    over = "?a is held vertically above ?b, the nearest thing below it, without contact."
    assert DEFAULT_PREDICATES["OverOf"].definition == over
    assert {p.category for p in DEFAULT_PREDICATES} == {"physics", "embodiment"}
    assert len(DEFAULT_PREDICATES.restrict(["physics"])) == 5
    glossary = DEFAULT_PREDICATES.glossary()
    assert glossary.splitlines()[:2] == ["# physics", f"(OverOf ?a ?b): {over}"]
    assert "(GripperHolding ?x): Gripper is closed and holding ?x." in glossary


def test_atoms_are_checked_against_the_set() -> None:
    assert DEFAULT_PREDICATES.check_atom(Atom("OnTopOf", ("a", "b"))) == Atom("OnTopOf", ("a", "b"))
    with pytest.raises(UnknownPredicateError, match="did you mean OnTopOf"):
        DEFAULT_PREDICATES.check_atom(Atom("OnTopof", ("a", "b")))
    with pytest.raises(ArityError, match=r"takes 1 argument\(s\), got 2"):
        DEFAULT_PREDICATES.check_atom(Atom("Open", ("a", "b")))
    with pytest.raises(ArityError):
        DEFAULT_PREDICATES.check_all([Forall("?x", "thing", (Literal(Atom("Open", ("?x", "a"))),))])
    with pytest.raises(SymbolicError, match="expected an atom"):
        DEFAULT_PREDICATES.check_all(["Open"])  # type: ignore[list-item]


def test_users_extend_the_set() -> None:
    extended = DEFAULT_PREDICATES.extend([Predicate("Wet", 1, "?x is wet.")])
    assert len(extended) == 16 and "Wet" in extended and "Wet" not in DEFAULT_PREDICATES
    assert extended.check_atom(Atom("Wet", ("sponge",)))
    assert DEFAULT_PREDICATES.extend([DEFAULT_PREDICATES["Open"]]) == DEFAULT_PREDICATES
    with pytest.raises(SymbolicError, match="defined twice"):
        DEFAULT_PREDICATES.extend([Predicate("Open", 2, "different")])
    with pytest.raises(SymbolicError, match="negative arity"):
        Predicate("Bad", -1, "")
    assert PredicateSet([]) != DEFAULT_PREDICATES and hash(DEFAULT_PREDICATES) == hash(PredicateSet(DEFAULT_PREDICATES))


def test_cached_hashes_survive_pickling_and_copying() -> None:
    import copy
    import pickle

    lit = Literal(Atom("OnTopOf", ("a", "b")), False)
    for clone in (pickle.loads(pickle.dumps(lit)), copy.deepcopy(lit), copy.copy(lit)):
        assert clone == lit and hash(clone) == hash(lit) and clone.atom._hash == hash(("OnTopOf", ("a", "b")))
    assert {Atom("P", ("a",))} == {pickle.loads(pickle.dumps(Atom("P", ("a",))))}
    assert repr(Atom("P", ("a",))) == "Atom(predicate='P', args=('a',))"
