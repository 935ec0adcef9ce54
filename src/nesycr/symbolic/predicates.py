"""The predicate set that bounds the symbolic abstraction (the paper's Figure 6).

A `PredicateSet` is an immutable value; users extend it with `extend`. Every atom that
enters a world model is checked against one, so a misspelt predicate or a wrong
argument count is caught where it is written, not three stages later.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from nesycr.errors import ArityError, SymbolicError, UnknownPredicateError
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, check_name, condition_literals


@dataclass(frozen=True, slots=True)
class Predicate:
    """A predicate's name and arity, plus the definition a prompt shows so a reasoner uses it as meant."""

    name: str
    arity: int
    definition: str
    category: str = "user"

    def __post_init__(self) -> None:
        check_name(self.name, "predicate name")
        if not isinstance(self.arity, int) or isinstance(self.arity, bool):
            raise SymbolicError(f"predicate {self.name}: arity is a whole number, got {self.arity!r}")
        if self.arity < 0:
            raise SymbolicError(f"predicate {self.name} has negative arity {self.arity}; use 0 or more")

    @property
    def signature(self) -> str:
        """`(Name ?x)` for one argument, `(Name ?a ?b ...)` for more: the form the glossary shows."""
        if self.arity == 1:
            params = ["?x"]
        else:
            params = [f"?{chr(ord('a') + i)}" if i < 26 else f"?a{i}" for i in range(self.arity)]
        return f"({' '.join((self.name, *params))})"


class PredicateSet:
    """An ordered, immutable set of predicates with name lookup."""

    __slots__ = ("_by_name",)

    def __init__(self, predicates: Iterable[Predicate]) -> None:
        by_name: dict[str, Predicate] = {}
        for p in predicates:
            if p.name in by_name and by_name[p.name] != p:
                raise SymbolicError(
                    f"predicate {p.name} is defined twice with different arity or meaning "
                    f"({by_name[p.name]!r} and {p!r}); keep one definition or rename one"
                )
            by_name[p.name] = p
        self._by_name: Mapping[str, Predicate] = MappingProxyType(by_name)

    def __iter__(self) -> Iterator[Predicate]:
        return iter(self._by_name.values())

    def __len__(self) -> int:
        return len(self._by_name)

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __eq__(self, other: object) -> bool:
        return isinstance(other, PredicateSet) and list(self) == list(other)

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __getitem__(self, name: str) -> Predicate:
        try:
            return self._by_name[name]
        except KeyError:
            raise UnknownPredicateError(self._unknown_message(name)) from None

    def _unknown_message(self, name: str) -> str:
        close = difflib.get_close_matches(name, list(self._by_name), n=1)
        hint = f"; did you mean {close[0]}?" if close else ""
        return f"unknown predicate {name!r}{hint} (known: {', '.join(self._by_name)})"

    def extend(self, predicates: Iterable[Predicate]) -> PredicateSet:
        return PredicateSet([*self, *predicates])

    def restrict(self, categories: Iterable[str]) -> PredicateSet:
        keep = set(categories)
        return PredicateSet(p for p in self if p.category in keep)

    def check_atom(self, atom: Atom) -> Atom:
        predicate = self[atom.predicate]
        if len(atom.args) != predicate.arity:
            raise ArityError(
                f"{atom}: {atom.predicate} takes {predicate.arity} argument(s), got {len(atom.args)}"
                f" (signature {predicate.signature})"
            )
        return atom

    def check_condition(self, condition: Condition) -> Condition:
        for lit in condition_literals(condition):
            self.check_atom(lit.atom)
        return condition

    def check_all(self, conditions: Iterable[Condition | Atom]) -> None:
        """Check atoms, literals and foralls alike, as a world model mixes them."""
        for c in conditions:
            if isinstance(c, Atom):
                self.check_atom(c)
            elif isinstance(c, (Literal, Forall)):
                self.check_condition(c)
            else:
                raise SymbolicError(f"expected an atom, literal or forall, got {c!r}")

    def glossary(self) -> str:
        """The predicate definitions as prompt text, one line each, grouped by category."""
        lines: list[str] = []
        category = None
        for p in self:
            if p.category != category:
                category = p.category
                lines.append(f"# {category}")
            lines.append(f"{p.signature}: {p.definition}")
        return "\n".join(lines)


PHYSICS = "physics"
EMBODIMENT = "embodiment"

DEFAULT_PREDICATES = PredicateSet(
    [
        Predicate("OverOf", 2, "?a is held vertically above ?b, the nearest thing below it, without contact.", PHYSICS),
        Predicate("OnTopOf", 2, "?a is resting on and supported by ?b.", PHYSICS),
        Predicate("InsideOf", 2, "?a is contained within ?b.", PHYSICS),
        Predicate("Open", 1, "?x, the lid or drawer of a container, is fully open.", PHYSICS),
        Predicate("Closed", 1, "?x, the lid or drawer of a container, is fully closed.", PHYSICS),
        Predicate("FingerGripper", 0, "Robot uses a two-finger gripper.", EMBODIMENT),
        Predicate("VacuumSuction", 0, "Robot uses a vacuum suction tool.", EMBODIMENT),
        Predicate("GripperSurrounding", 1, "Gripper encloses ?x without closing.", EMBODIMENT),
        Predicate("GripperHolding", 1, "Gripper is closed and holding ?x.", EMBODIMENT),
        Predicate("GripperOpen", 0, "Gripper is open.", EMBODIMENT),
        Predicate("GripperClosed", 0, "Gripper is closed.", EMBODIMENT),
        Predicate("VacuumAligned", 1, "Vacuum is aligned with ?x but inactive.", EMBODIMENT),
        Predicate("VacuumAttached", 1, "Vacuum is active and attached to ?x.", EMBODIMENT),
        Predicate("VacuumActive", 0, "Vacuum suction is on.", EMBODIMENT),
        Predicate("VacuumInactive", 0, "Vacuum suction is off.", EMBODIMENT),
    ]
)
"""The 15 predicates of the paper's Figure 6, in the paper's order."""

FINGER_PREDICATES = frozenset({"FingerGripper", "GripperSurrounding", "GripperHolding", "GripperOpen", "GripperClosed"})
VACUUM_PREDICATES = frozenset({"VacuumSuction", "VacuumAligned", "VacuumAttached", "VacuumActive", "VacuumInactive"})
