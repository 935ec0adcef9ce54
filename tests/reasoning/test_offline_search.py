"""The repair search: shortest sequences, and no object let go in mid-air."""

from __future__ import annotations

from nesycr.reasoning.offline.search import adrift, breadth_first
from nesycr.symbolic.atoms import Atom, Literal
from nesycr.symbolic.execution import Typing
from tests.reasoning.codegen_fixtures import make_op

HELD_OVER_LID = frozenset(
    {
        Atom("GripperClosed"),
        Atom("GripperHolding", ("apple",)),
        Atom("OverOf", ("apple", "hinge_body")),
        Atom("OnTopOf", ("hinge_lid", "hinge_body")),
    }
)
LET_GO = make_op(
    "ReleaseApple",
    pre=("GripperHolding apple",),
    add=("GripperOpen",),
    rm=("GripperHolding apple", "GripperClosed"),
)
"""A demonstrated release lifted as it was observed: the fruit lands nowhere in particular."""
SET_ON_LID = make_op(
    "PutAppleOnLid",
    pre=("GripperHolding apple", "OverOf apple hinge_body"),
    add=("GripperOpen", "OnTopOf apple hinge_lid"),
    rm=("GripperHolding apple", "GripperClosed", "OverOf apple hinge_body"),
)
TYPING = Typing(objects=frozenset({"apple", "hinge_body", "hinge_lid"}))
OPEN_HAND = (Literal(Atom("GripperOpen")),)


def test_an_object_over_something_with_nothing_holding_it_is_adrift() -> None:
    assert adrift(HELD_OVER_LID) == frozenset()
    assert adrift(HELD_OVER_LID - {Atom("GripperHolding", ("apple",))}) == {"apple"}
    assert adrift(HELD_OVER_LID - {Atom("GripperHolding", ("apple",))}, ["hinge_lid"]) == frozenset()


def test_the_search_never_lets_an_object_go_in_mid_air() -> None:
    assert breadth_first(HELD_OVER_LID, OPEN_HAND, (LET_GO,), 3, TYPING) is None
    assert breadth_first(HELD_OVER_LID, OPEN_HAND, (LET_GO, SET_ON_LID), 3, TYPING) == (SET_ON_LID,)


def test_what_was_adrift_from_the_start_does_not_block_the_search() -> None:
    start = (HELD_OVER_LID - {Atom("GripperHolding", ("apple",))}) | {Atom("GripperHolding", ("pear",))}
    let_go_pear = make_op(
        "ReleasePear", pre=("GripperHolding pear",), rm=("GripperHolding pear",), add=("GripperOpen",)
    )
    assert breadth_first(start, OPEN_HAND, (let_go_pear,), 2, TYPING) == (let_go_pear,)
