"""Hypothesis strategies for the symbolic tests: small vocabularies, so collisions happen."""

from __future__ import annotations

from hypothesis import strategies as st

from nesycr.symbolic import Atom, Forall, Literal, Operator

OBJECTS = ("a", "b", "c", "red_cube", "toy_box", "d-1")
PREDICATES = {"P": 0, "Q": 1, "OnTopOf": 2, "R.x": 2, "Tri": 3}
TYPES = ("thing", "object", "block")

objects = st.sampled_from(OBJECTS)
predicate_names = st.sampled_from(sorted(PREDICATES))


@st.composite
def atoms(draw: st.DrawFn, variable: str | None = None) -> Atom:
    """A ground atom with its predicate's arity; with `variable`, the variable occurs in it."""
    if variable is not None:
        name = draw(st.sampled_from([p for p, n in PREDICATES.items() if n > 0]))
    else:
        name = draw(predicate_names)
    args = [draw(objects) for _ in range(PREDICATES[name])]
    if variable is not None:
        args[draw(st.integers(0, len(args) - 1))] = variable
    return Atom(name, tuple(args))


@st.composite
def literals(draw: st.DrawFn, variable: str | None = None) -> Literal:
    return Literal(draw(atoms(variable)), draw(st.booleans()))


@st.composite
def foralls(draw: st.DrawFn) -> Forall:
    variable = draw(st.sampled_from(["?x", "?obj", "?v-2"]))
    first = draw(literals(variable))
    rest = draw(st.lists(st.one_of(literals(), literals(variable)), max_size=2))
    return Forall(variable, draw(st.sampled_from(TYPES)), (first, *rest))


conditions = st.one_of(literals(), literals(), foralls())


@st.composite
def operators(draw: st.DrawFn, with_forall: bool = True) -> Operator:
    name = draw(st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,12}", fullmatch=True))
    pre_strategy = conditions if with_forall else literals()
    pre = draw(st.lists(pre_strategy, max_size=4))
    eff = draw(st.lists(literals(), min_size=1, max_size=4))
    return Operator(name, tuple(pre), tuple(eff))


states = st.frozensets(atoms(), max_size=12)
