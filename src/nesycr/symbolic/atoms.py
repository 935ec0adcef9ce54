"""Atoms, literals and ground-expandable universal conditions.

Values are valid by construction: a name that could not be printed and parsed back
(empty, with whitespace or parentheses) is refused in the constructor.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from nesycr.errors import SymbolicError

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-.]*$")
_VARIABLE = re.compile(r"^\?[A-Za-z_][A-Za-z0-9_\-]*$")


def is_variable(term: str) -> bool:
    """A term is a variable when it starts with '?', as in PDDL."""
    return term.startswith("?")


def check_name(name: str, what: str) -> str:
    """`name` unchanged if it prints and parses back as one token; `what` names it in the error."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise SymbolicError(
            f"invalid {what} {name!r}: use letters, digits, '_', '-' or '.', starting with a letter or '_'"
        )
    return name


def check_term(term: str) -> str:
    """`term` unchanged if it is an object name or a `?variable`, the two things an atom may hold."""
    if isinstance(term, str) and (_NAME.match(term) or _VARIABLE.match(term)):
        return term
    raise SymbolicError(f"invalid argument {term!r}: write an object name or a variable such as ?x")


@dataclass(frozen=True, order=True, slots=True)
class Atom:
    """A predicate applied to object names (or variables, inside a schema)."""

    predicate: str
    args: tuple[str, ...] = ()
    _hash: int = field(default=0, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_name(self.predicate, "predicate name")
        if isinstance(self.args, str):
            # tuple("ab") would silently become two arguments, 'a' and 'b'.
            raise SymbolicError(f"arguments of {self.predicate} are a tuple of names, got the string {self.args!r}")
        args = tuple(self.args)
        for arg in args:
            check_term(arg)
        object.__setattr__(self, "args", args)
        # Cached: states are sets of atoms, and every membership test would re-hash the tuple.
        object.__setattr__(self, "_hash", hash((self.predicate, args)))

    def __hash__(self) -> int:
        return self._hash

    def __reduce__(self) -> tuple[type[Atom], tuple[str, tuple[str, ...]]]:
        """Pickle by value, so the hash is recomputed in the process that loads it."""
        return (Atom, (self.predicate, self.args))

    @property
    def is_ground(self) -> bool:
        return not any(is_variable(a) for a in self.args)

    def substitute(self, binding: Mapping[str, str]) -> Atom:
        if not binding:
            return self
        return Atom(self.predicate, tuple(binding.get(a, a) for a in self.args))

    def __str__(self) -> str:
        return f"({' '.join((self.predicate, *self.args))})"


@dataclass(frozen=True, order=True, slots=True)
class Literal:
    """An atom or its negation."""

    atom: Atom
    positive: bool = True
    _hash: int = field(default=0, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.atom, Atom):
            raise SymbolicError(f"a literal wraps an Atom, got {self.atom!r}")
        if not isinstance(self.positive, bool):
            raise SymbolicError(f"the sign of literal {self.atom} is True or False, got {self.positive!r}")
        object.__setattr__(self, "_hash", hash((self.atom, self.positive)))

    def __hash__(self) -> int:
        return self._hash

    def __reduce__(self) -> tuple[type[Literal], tuple[Atom, bool]]:
        return (Literal, (self.atom, self.positive))

    def negate(self) -> Literal:
        return Literal(self.atom, not self.positive)

    def substitute(self, binding: Mapping[str, str]) -> Literal:
        return Literal(self.atom.substitute(binding), self.positive)

    def holds(self, state: frozenset[Atom]) -> bool:
        return (self.atom in state) == self.positive

    @property
    def is_ground(self) -> bool:
        return self.atom.is_ground

    def __str__(self) -> str:
        return str(self.atom) if self.positive else f"(not {self.atom})"


@dataclass(frozen=True, order=True, slots=True)
class Forall:
    """`(forall (?x - type) body)`: a conjunction of literals over every object of a type.

    It stays unexpanded in operators and is expanded when checked, against the objects of
    the state being checked, so the universe grows with the state.
    """

    variable: str
    type_name: str
    body: tuple[Literal, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        if not _VARIABLE.match(self.variable):
            raise SymbolicError(f"invalid forall variable {self.variable!r}: write it as ?x")
        check_name(self.type_name, "type name")
        body = tuple(self.body)
        if not body:
            raise SymbolicError(f"forall over {self.variable} has an empty body")
        for lit in body:
            if not isinstance(lit, Literal):
                raise SymbolicError(f"forall body holds literals only, got {lit!r}")
        if not any(self.variable in lit.atom.args for lit in body):
            raise SymbolicError(f"forall variable {self.variable} does not occur in its body")
        object.__setattr__(self, "body", body)

    def substitute(self, binding: Mapping[str, str]) -> Forall:
        inner = {k: v for k, v in binding.items() if k != self.variable}
        return Forall(self.variable, self.type_name, tuple(lit.substitute(inner) for lit in self.body))

    def expand(self, objects: Iterable[str]) -> tuple[Literal, ...]:
        """The ground literals this condition stands for over the given objects."""
        out: list[Literal] = []
        for obj in sorted(set(objects)):
            binding = {self.variable: obj}
            out.extend(lit.substitute(binding) for lit in self.body)
        return tuple(out)

    @property
    def is_ground(self) -> bool:
        return all(all(a == self.variable or not is_variable(a) for a in lit.atom.args) for lit in self.body)

    def __str__(self) -> str:
        inner = str(self.body[0]) if len(self.body) == 1 else f"(and {' '.join(map(str, self.body))})"
        return f"(forall ({self.variable} - {self.type_name}) {inner})"


Condition = Literal | Forall
State = frozenset[Atom]


def condition_literals(condition: Condition) -> tuple[Literal, ...]:
    """The literals written in a condition (a forall's body, unexpanded), for checks that visit every atom."""
    return condition.body if isinstance(condition, Forall) else (condition,)


def state_of(atoms: Iterable[Atom]) -> State:
    """A state from any iterable of atoms; refuses non-ground atoms."""
    state = frozenset(atoms)
    for atom in state:
        if not isinstance(atom, Atom):
            raise SymbolicError(f"a state holds atoms only, got {atom!r}")
        if not atom.is_ground:
            raise SymbolicError(f"a state holds ground atoms only, got {atom}")
    return state


def objects_of(atoms: Iterable[Atom]) -> frozenset[str]:
    """Every object named by the atoms: the universe a forall ranges over by default."""
    return frozenset(a for atom in atoms for a in atom.args if not is_variable(a))
