"""The repair library: general tabletop manipulation schemas, as data.

Written once for the two-finger gripper; the suction counterparts are the same schemas
with the predicates renamed (`families.translate_condition`). Each entry says which
parameter pairs must be a handle and the lid or drawer it moves (`links`): which handle
moves what is not in the symbolic state, only in what the demonstration showed.
"""

from __future__ import annotations

from dataclasses import dataclass

from nesycr.reasoning.offline.families import GRIPPER, SUCTION, Family, translate_condition, translate_literal
from nesycr.reasoning.offline.labelling import nothing_on
from nesycr.symbolic.atoms import Atom, Forall, Literal
from nesycr.symbolic.operators import Parameter, Schema


@dataclass(frozen=True)
class LibraryEntry:
    schema: Schema
    links: tuple[tuple[str, str], ...] = ()
    """(handle parameter, openable parameter) pairs that must be a known handle and what it moves."""


def _p(name: str, *args: str) -> Literal:
    return Literal(Atom(name, args))


def _n(name: str, *args: str) -> Literal:
    return Literal(Atom(name, args), False)


def _nothing_near() -> Forall:
    return Forall("?o", "thing", (Literal(Atom("GripperSurrounding", ("?o",)), False),))


def _gripper_entries() -> tuple[LibraryEntry, ...]:
    x, y, s, d, h, z, q = "?x", "?y", "?s", "?d", "?h", "?z", "?q"
    release = (_n("GripperClosed"), _p("GripperOpen"))
    return (
        LibraryEntry(
            Schema(
                "Approach",
                (Parameter(x, "graspable"),),
                (_p("GripperOpen"), _nothing_near(), nothing_on(x)),
                (_p("GripperSurrounding", x),),
                "move the open, empty gripper around ?x; nothing may rest on it",
            )
        ),
        LibraryEntry(
            Schema(
                "Reapproach",
                (Parameter(y, "thing"), Parameter(x, "graspable")),
                (_p("GripperOpen"), _p("GripperSurrounding", y), nothing_on(x)),
                (_n("GripperSurrounding", y), _p("GripperSurrounding", x)),
                "move the open gripper from around ?y to around ?x",
            )
        ),
        LibraryEntry(
            Schema(
                "Grasp",
                (Parameter(x, "graspable"),),
                (_p("GripperOpen"), _p("GripperSurrounding", x)),
                (
                    _n("GripperOpen"),
                    _p("GripperClosed"),
                    _n("GripperSurrounding", x),
                    _p("GripperHolding", x),
                ),
                "close the gripper on the object it surrounds",
            )
        ),
        LibraryEntry(
            Schema(
                "LiftOff",
                (Parameter(x, "movable"), Parameter(s, "thing"), Parameter(d, "destination")),
                (_p("GripperHolding", x), _p("OnTopOf", x, s), nothing_on(x)),
                (_n("OnTopOf", x, s), _p("OverOf", x, d)),
                "carry the held ?x off its support ?s to above ?d",
            )
        ),
        LibraryEntry(
            Schema(
                "TakeOut",
                (Parameter(x, "movable"), Parameter(s, "thing"), Parameter(d, "destination")),
                (_p("GripperHolding", x), _p("InsideOf", x, s), _n("Closed", s), nothing_on(x)),
                (_n("InsideOf", x, s), _p("OverOf", x, d)),
                "carry the held ?x out of the open ?s to above ?d",
            )
        ),
        LibraryEntry(
            Schema(
                "PutDown",
                (Parameter(x, "movable"), Parameter(s, "support")),
                (_p("GripperHolding", x), _p("GripperClosed"), _p("OverOf", x, s)),
                (_n("OverOf", x, s), _p("OnTopOf", x, s), _n("GripperHolding", x), *release),
                "open the gripper to set the held ?x down on ?s",
            )
        ),
        LibraryEntry(
            Schema(
                "OpenWithHandle",
                (Parameter(h, "handle"), Parameter(z, "openable")),
                (_p("GripperHolding", h), _p("Closed", z), nothing_on(z)),
                (_n("Closed", z), _p("Open", z)),
                "pull or swing the held handle ?h until ?z is open",
            ),
            links=((h, z),),
        ),
        LibraryEntry(
            Schema(
                "CloseWithHandle",
                (Parameter(h, "handle"), Parameter(z, "openable")),
                (_p("GripperHolding", h), _p("Open", z)),
                (_n("Open", z), _p("Closed", z)),
                "push or swing the held handle ?h until ?z is closed",
            ),
            links=((h, z),),
        ),
        LibraryEntry(
            Schema(
                "CloseUncovering",
                (Parameter(h, "handle"), Parameter(z, "openable"), Parameter(q, "thing")),
                (_p("GripperHolding", h), _p("Open", z), _p("OnTopOf", z, q)),
                (_n("Open", z), _p("Closed", z), _n("OnTopOf", z, q)),
                "close ?z with its handle; a closed drawer no longer overhangs ?q",
            ),
            links=((h, z),),
        ),
        LibraryEntry(
            Schema(
                "ReleaseHandle",
                (Parameter(h, "handle"),),
                (_p("GripperHolding", h), _p("GripperClosed")),
                (_n("GripperHolding", h), *release),
                "open the gripper to let go of the handle ?h",
            )
        ),
    )


def translate_schema(schema: Schema, family: Family) -> Schema:
    """The same schema over another end-effector family's predicates."""
    return Schema(
        schema.name,
        schema.parameters,
        tuple(translate_condition(c, family) for c in schema.preconditions),
        tuple(translate_literal(e, family) for e in schema.effects),
        schema.description.replace("gripper", "suction cup"),
    )


def library(family: Family) -> tuple[LibraryEntry, ...]:
    """The library for one end effector."""
    entries = _gripper_entries()
    if family is GRIPPER:
        return entries
    return tuple(LibraryEntry(translate_schema(e.schema, SUCTION), e.links) for e in entries)
