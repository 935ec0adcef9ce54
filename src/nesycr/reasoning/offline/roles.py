"""Object roles inferred from what the demonstration and the scene show objects doing.

The offline reasoner never reads what an object is called: a `movable` is something the
end effector held or enclosed, a `handle` is something held while a lid or drawer changed,
a `support` is something another object rested on, a `surface` a support that rests on
nothing itself, a `pushed` object one that a step moved while the robot held it neither before
nor after (a swept piece, or a fruit a lid's opening shoved off), and so on. One guess is
made: when exactly one lid or drawer was never moved by a handle and exactly one object
plays no role at all (rests on nothing, is not held, opened or filled, and is not the
table), that object is taken as its handle; with more candidates no handle is assumed, and
a repair that needs one is not found.
Renaming every object leaves the roles, and so every decision made from them, unchanged.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

from nesycr.reasoning.offline.families import HOLD, NEAR, OPENNESS, PHYSICAL
from nesycr.symbolic.atoms import Atom, Literal, State
from nesycr.symbolic.operators import Operator

Change = tuple[frozenset[Atom], frozenset[Atom], frozenset[Atom]]
"""(atoms true before and unchanged that matter, added, removed) of one step."""


@dataclass(frozen=True)
class Roles:
    """What each object was seen doing; `types` feeds schema grounding and lifting."""

    order: tuple[str, ...]
    movable: frozenset[str]
    handle: frozenset[str]
    openable: frozenset[str]
    container: frozenset[str]
    support: frozenset[str]
    surface: frozenset[str]
    handle_of: Mapping[str, str] = field(default_factory=dict)
    pushed: frozenset[str] = frozenset()

    def rank(self, obj: str) -> int:
        """Position in the object list; unknown objects sort after every listed one."""
        try:
            return self.order.index(obj)
        except ValueError:
            return len(self.order)

    def sort(self, objects: Iterable[str]) -> list[str]:
        return sorted(set(objects), key=lambda o: (self.rank(o), o))

    def types(self) -> dict[str, frozenset[str]]:
        everything = frozenset(self.order)
        return {
            "thing": everything,
            "movable": self.movable,
            "handle": self.handle,
            "graspable": self.movable | self.handle,
            "openable": self.openable,
            "container": self.container,
            "support": self.support,
            "destination": self.support | self.container,
            "pushed": self.pushed,
        }

    def primary_type(self, obj: str) -> str:
        """The most specific role, for lifting an object to a typed variable."""
        for name, members in (
            ("handle", self.handle),
            ("movable", self.movable),
            ("openable", self.openable),
            ("container", self.container),
            ("support", self.support),
        ):
            if obj in members:
                return name
        return "thing"

    def prefer_surfaces(self, objects: Iterable[str]) -> list[str]:
        """Objects with surfaces first (where a cleared object goes), then in list order."""
        return sorted(set(objects), key=lambda o: (o not in self.surface, self.rank(o), o))


def _atoms_of(conditions: Iterable[object]) -> list[Atom]:
    """The ground atoms asserted true: state atoms and positive literals (a negation shows no role)."""
    out: list[Atom] = []
    for c in conditions:
        if isinstance(c, Literal) and c.positive:
            out.append(c.atom)
        elif isinstance(c, Atom):
            out.append(c)
    return [a for a in out if a.is_ground]


def state_changes(states: Sequence[State]) -> list[Change]:
    return [(b & a, a - b, b - a) for b, a in itertools.pairwise(states)]


def pushed_in(change: Change) -> set[str]:
    """Objects one step moves (a relation of theirs changes) that the robot holds neither before nor after.

    Such a move is a push: that the tool can shove this object there says nothing about an
    object it has only carried, so a step lifted from it is reused on pushed objects only.
    """
    kept, added, removed = change
    held = {a.args[0] for a in kept | added | removed if a.predicate in HOLD and a.args}
    return {a.args[0] for a in added | removed if a.predicate in PHYSICAL and a.args} - held


def operator_changes(operators: Iterable[Operator]) -> list[Change]:
    return [(op.positive_preconditions, op.add, op.delete) for op in operators]


def infer_roles(
    objects: Sequence[str],
    facts: Iterable[Iterable[object]],
    changes: Iterable[Change] = (),
) -> Roles:
    """Roles from every atom or condition seen (`facts`) and the demonstrated steps (`changes`)."""
    atoms = {a for group in facts for a in _atoms_of(group)}
    changes = list(changes)
    for kept, added, removed in changes:
        atoms |= kept | added | removed
    order = tuple(dict.fromkeys([*objects, *sorted({x for a in atoms for x in a.args})]))

    def args(predicates: Iterable[str], position: int) -> set[str]:
        names = set(predicates)
        return {a.args[position] for a in atoms if a.predicate in names and len(a.args) > position}

    openable = args(OPENNESS, 0)
    container = args({"InsideOf"}, 1)
    engaged = args(HOLD | NEAR, 0)
    resting = args(PHYSICAL, 0)
    supports = args({"OnTopOf"}, 1)

    # What rests on, in or over something is a free object: a handle is carried by its joint, so
    # a lid knocked shut while a fruit is held does not make the fruit its handle.
    handle_of: dict[str, str] = {}
    for kept, added, removed in changes:
        held = {a.args[0] for a in kept if a.predicate in HOLD}
        moved = {a.args[0] for a in added | removed if a.predicate in OPENNESS}
        for h in held - resting:
            for z in moved - {h}:
                handle_of.setdefault(h, z)
    unpaired = sorted(openable - set(handle_of.values()))
    ground = _ground(atoms, order)
    loose = [
        o
        for o in objects
        if o not in resting | openable | container | engaged | set(handle_of) and o != ground
    ]
    if len(unpaired) == 1 and len(loose) == 1:
        handle_of[loose[0]] = unpaired[0]
    handle = set(handle_of)

    movable = engaged - handle - openable
    for obj in resting - handle - openable - container - supports:
        movable.add(obj)
    support = supports - movable - handle
    pushed = {o for change in changes for o in pushed_in(change)} & movable
    surface = {s for s in supports - handle if s not in resting and s not in engaged and s not in openable}
    return Roles(
        order=order,
        movable=frozenset(movable),
        handle=frozenset(handle),
        openable=frozenset(openable),
        container=frozenset(container),
        support=frozenset(support | surface),
        surface=frozenset(surface),
        handle_of=MappingProxyType(handle_of),
        pushed=frozenset(pushed),
    )


def _ground(atoms: Iterable[Atom], order: Sequence[str]) -> str | None:
    """The object that supports the most distinct objects (the table), first in list order on a tie."""
    supported: dict[str, set[str]] = {}
    for a in atoms:
        if a.predicate == "OnTopOf":
            supported.setdefault(a.args[1], set()).add(a.args[0])
    if not supported:
        return None
    rank = {o: i for i, o in enumerate(order)}
    return min(supported, key=lambda s: (-len(supported[s]), rank.get(s, len(rank)), s))


def closers(changes: Sequence[Change], container: str) -> frozenset[str]:
    """Lids or drawers that the demonstration opened right before, or closed right after, filling `container`.

    A step "fills" a container when an InsideOf it is added. An openable counts when its
    change comes with no other container filled in between: the demonstrated order is the
    only evidence of which lid covers which box.
    """
    fills = [
        i
        for i, (_, added, _) in enumerate(changes)
        if any(a.predicate == "InsideOf" and a.args[1] == container for a in added)
    ]
    if not fills:
        return frozenset()
    found: set[str] = set()

    def other_fill(i: int) -> bool:
        _, added, _ = changes[i]
        return any(a.predicate == "InsideOf" and a.args[1] != container for a in added)

    for i in range(fills[-1] + 1, len(changes)):
        _, added, _ = changes[i]
        closed = [a.args[0] for a in added if a.predicate == "Closed"]
        if closed:
            found.update(closed)
            break
        if other_fill(i):
            break
    for i in range(fills[0] - 1, -1, -1):
        _, added, removed = changes[i]
        opened = [a.args[0] for a in added if a.predicate == "Open"]
        opened += [a.args[0] for a in removed if a.predicate == "Closed"]
        if opened:
            found.update(opened)
            break
        if other_fill(i):
            break
    return frozenset(found)
