"""PDDL domains, problems and plans read and written through the `pddl` library.

The supported fragment is what the symbolic tool executes: :strips, :typing,
:negative-preconditions and single-variable `forall` preconditions over literals. Anything
else (equality, disjunction, conditional effects, costs, `either` types) is refused with a
`ParseError` that names the construct and points at its first occurrence, never dropped.

Lark parsers are built once (about 0.1 s each) and reused; each call transforms the parse
tree with a fresh transformer, because the library's transformers keep state between calls.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import MappingProxyType
from typing import Any

from nesycr.errors import ParseError, SymbolicError
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, State, check_name
from nesycr.symbolic.execution import Typing
from nesycr.symbolic.operators import Operator, Parameter, Schema
from nesycr.symbolic.predicates import Predicate, PredicateSet

ROOT_TYPE = "object"
PDDL_CATEGORY = "pddl"
Source = str | os.PathLike[str]

# ---------------------------------------------------------------- our values


@dataclass(frozen=True)
class Domain:
    """A PDDL domain in our types: lifted schemas over a typed predicate vocabulary."""

    name: str
    requirements: tuple[str, ...]
    types: tuple[tuple[str, str], ...]
    constants: tuple[tuple[str, str], ...]
    predicates: PredicateSet
    predicate_parameters: tuple[tuple[str, tuple[Parameter, ...]], ...]
    schemas: tuple[Schema, ...]

    @property
    def type_parents(self) -> Mapping[str, str]:
        """Each declared type's parent (`object` at the root)."""
        return MappingProxyType(dict(self.types))

    def schema(self, name: str) -> Schema:
        """The schema called `name` (PDDL names are case-insensitive)."""
        for s in self.schemas:
            if s.name.lower() == name.lower():
                return s
        known = ", ".join(s.name for s in self.schemas)
        raise SymbolicError(f"domain {self.name} has no action {name!r} (actions: {known})")

    def is_subtype(self, type_name: str, ancestor: str) -> bool:
        parents = self.type_parents
        seen: set[str] = set()
        current: str | None = type_name
        while current is not None and current not in seen:
            if current == ancestor:
                return True
            seen.add(current)
            current = parents.get(current)
        return ancestor == ROOT_TYPE


@dataclass(frozen=True)
class Problem:
    """A PDDL problem in our types: typed objects, the initial state and the goal conditions."""

    name: str
    domain_name: str
    requirements: tuple[str, ...]
    objects: tuple[tuple[str, str], ...]
    init: State
    goal: tuple[Condition, ...]

    def object_types(self, domain: Domain) -> Mapping[str, str]:
        """Every object and domain constant with its declared type."""
        return MappingProxyType({**dict(domain.constants), **dict(self.objects)})

    def objects_by_type(self, domain: Domain) -> dict[str, frozenset[str]]:
        """Each type's members, subtypes included; `object` holds everything."""
        members = self.object_types(domain)
        types = {ROOT_TYPE, *(t for t, _ in domain.types), *members.values()}
        return {t: frozenset(o for o, ot in members.items() if domain.is_subtype(ot, t)) for t in types}

    def typing(self, domain: Domain) -> Typing:
        """The `Typing` that makes a forall range over exactly the objects PDDL would use."""
        by_type = self.objects_by_type(domain)
        return Typing(types=by_type, objects=by_type[ROOT_TYPE])


@dataclass(frozen=True, slots=True)
class PlanStep:
    """One `(action arg ...)` line of a plan."""

    name: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"({' '.join((self.name, *self.args))})"


# ---------------------------------------------------------------- parsing with the library


@cache
def _lark(start: str) -> Any:
    from lark import Lark
    from pddl.parser import GRAMMAR_FILE, PARSERS_DIRECTORY

    return Lark(
        GRAMMAR_FILE.read_text(),
        parser="lalr",
        import_paths=[PARSERS_DIRECTORY],
        start=start,
        propagate_positions=True,
    )


def _text_of(source: Source) -> tuple[str, str]:
    if isinstance(source, os.PathLike):
        path = Path(source)
        try:
            return path.read_text(), str(path)
        except OSError as exc:
            raise ParseError(f"cannot read PDDL file: {exc.strerror}", source=str(path)) from exc
    if not isinstance(source, str):
        raise ParseError(f"expected PDDL text or a path, got {type(source).__name__}")
    return source, "<pddl>"


def _line(text: str, line: int) -> str:
    lines = text.splitlines()
    return lines[line - 1] if 0 < line <= len(lines) else ""


def _parse(text: str, source: str, start: str, transformer: Callable[[], Any]) -> Any:
    """Run the library's grammar and transformer, turning its exceptions into ParseError."""
    from lark.exceptions import UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError
    from pddl.exceptions import PDDLError

    hint = " (to read a file, pass a pathlib.Path)" if "(" not in text else ""
    try:
        tree = _lark(start).parse(text)
        return transformer().transform(tree)
    except (UnexpectedEOF, UnexpectedToken) as exc:
        if isinstance(exc, UnexpectedToken) and exc.token.type != "$END":
            line, column = int(exc.line), int(exc.column)
            got = _line(text, line)[column - 1 : column + 19]
            raise ParseError(
                f"PDDL syntax error at {got!r}{hint}",
                text=_line(text, line),
                line=line,
                column=column,
                source=source,
            ) from exc
        last = len(text.splitlines()) or 1
        raise ParseError(
            f"PDDL ends early: a ')' is missing{hint}",
            text=_line(text, last),
            line=last,
            column=1,
            source=source,
        ) from exc
    except UnexpectedInput as exc:
        line, column = int(exc.line), int(exc.column)
        got = _line(text, line)[column - 1 : column + 19]
        raise ParseError(
            f"PDDL syntax error at {got!r}{hint}",
            text=_line(text, line),
            line=line,
            column=column,
            source=source,
        ) from exc
    except VisitError as exc:
        meta = getattr(exc.obj, "meta", None)
        line = int(getattr(meta, "line", 0) or 0)
        column = int(getattr(meta, "column", 0) or 0)
        raise ParseError(
            f"invalid PDDL: {exc.orig_exc}", text=_line(text, line), line=line, column=column, source=source
        ) from exc
    except PDDLError as exc:
        raise ParseError(f"invalid PDDL: {exc}", source=source) from exc


# ---------------------------------------------------------------- library objects to ours

_CONSTRUCT_PATTERNS = {
    "equality (=)": r"\(\s*=",
    "disjunction (or)": r"\(\s*or\b",
    "implication (imply)": r"\(\s*imply\b",
    "existential precondition (exists)": r"\(\s*exists\b",
    "conditional effect (when)": r"\(\s*when\b",
    "quantified effect (forall in :effect)": r":effect[\s\S]*?\(\s*forall\b",
    "numeric fluent or action cost": r"\(\s*(increase|decrease|assign|scale-up|scale-down)\b",
    "numeric comparison": r"\(\s*(<=|>=|<|>)\s",
    "either type": r"\(\s*either\b",
    "derived predicate": r"\(\s*:derived\b",
}


@dataclass(frozen=True)
class _Context:
    text: str
    source: str

    def unsupported(self, construct: str, detail: str = "") -> ParseError:
        pattern = _CONSTRUCT_PATTERNS.get(construct)
        found = re.search(pattern, self.text, flags=re.IGNORECASE) if pattern else None
        line = column = 0
        if found is not None:
            at = found.start() if construct != "quantified effect (forall in :effect)" else found.end() - 6
            line = self.text.count("\n", 0, at) + 1
            column = at - (self.text.rfind("\n", 0, at) + 1) + 1
        message = f"unsupported PDDL construct: {construct}{detail}; supported are :strips, :typing, "
        message += ":negative-preconditions and forall preconditions over literals"
        return ParseError(message, text=_line(self.text, line), line=line, column=column, source=self.source)

    def invalid(self, exc: SymbolicError, near: str = "") -> ParseError:
        """Our types refused a value; `near` (a regex) points at its first occurrence when given."""
        line = column = 0
        found = re.search(near, self.text) if near else None
        if found is not None:
            at = found.start(found.lastindex) if found.lastindex else found.start()
            line = self.text.count("\n", 0, at) + 1
            column = at - (self.text.rfind("\n", 0, at) + 1) + 1
        return ParseError(
            f"PDDL that our types refuse: {exc}",
            text=_line(self.text, line),
            line=line,
            column=column,
            source=self.source,
        )


def _type_of(term: Any, ctx: _Context) -> str:
    tags = sorted(str(t) for t in term.type_tags)
    if len(tags) > 1:
        raise ctx.unsupported("either type", f" for {term}")
    return tags[0] if tags else ROOT_TYPE


def _term(term: Any) -> str:
    from pddl.logic.terms import Variable

    return f"?{term.name}" if isinstance(term, Variable) else str(term.name)


def _atom(formula: Any, ctx: _Context) -> Atom:
    from pddl.logic.predicates import EqualTo, Predicate

    if isinstance(formula, EqualTo):
        raise ctx.unsupported("equality (=)")
    if not isinstance(formula, Predicate):
        raise ctx.unsupported(_construct_name(formula))
    return Atom(str(formula.name), tuple(_term(t) for t in formula.terms))


def _literal(formula: Any, ctx: _Context) -> Literal:
    from pddl.logic.base import Not

    if isinstance(formula, Not):
        return Literal(_atom(formula.argument, ctx), positive=False)
    return Literal(_atom(formula, ctx), positive=True)


def _conjuncts(formula: Any) -> tuple[Any, ...]:
    from pddl.logic.base import And

    if formula is None:
        return ()
    if isinstance(formula, And):
        return tuple(part for op in formula.operands for part in _conjuncts(op))
    return (formula,)


def _construct_name(formula: Any) -> str:
    from pddl.logic.base import ExistsCondition, Imply, Or
    from pddl.logic.effects import Forall as ForallEffect
    from pddl.logic.effects import When

    if isinstance(formula, Or):
        return "disjunction (or)"
    if isinstance(formula, Imply):
        return "implication (imply)"
    if isinstance(formula, ExistsCondition):
        return "existential precondition (exists)"
    if isinstance(formula, When):
        return "conditional effect (when)"
    if isinstance(formula, ForallEffect):
        return "quantified effect (forall in :effect)"
    kind = type(formula).__name__
    if kind in {"Increase", "Decrease", "Assign", "ScaleUp", "ScaleDown"}:
        return "numeric fluent or action cost"
    if kind in {"GreaterThan", "GreaterEqualThan", "LesserThan", "LesserEqualThan", "EqualTo"}:
        return "numeric comparison"
    return f"{kind} formula"


def _conditions(formula: Any, ctx: _Context) -> tuple[Condition, ...]:
    from pddl.logic.base import ForallCondition, Or

    out: list[Condition] = []
    for part in _conjuncts(formula):
        if isinstance(part, Or) and not part.operands:
            continue  # the library's value for an empty precondition "()"
        if isinstance(part, ForallCondition):
            variables = list(part.variables)
            if len(variables) != 1:
                raise ctx.unsupported("forall over several variables", f" ({part})")
            body = tuple(_literal(lit, ctx) for lit in _conjuncts(part.condition))
            out.append(Forall(f"?{variables[0].name}", _type_of(variables[0], ctx), body))
        else:
            out.append(_literal(part, ctx))
    return tuple(out)


def _effects(formula: Any, ctx: _Context) -> tuple[Literal, ...]:
    from pddl.logic.base import Or

    return tuple(_literal(p, ctx) for p in _conjuncts(formula) if not (isinstance(p, Or) and not p.operands))


def _domain(lib: Any, ctx: _Context) -> Domain:
    if lib.derived_predicates:
        raise ctx.unsupported("derived predicate")
    if lib.functions:
        raise ctx.unsupported("numeric fluent or action cost")
    types = tuple((str(t), str(p) if p is not None else ROOT_TYPE) for t, p in sorted(lib.types.items()))
    constants = tuple(sorted((str(c.name), _type_of(c, ctx)) for c in lib.constants))
    signatures = tuple(
        sorted((str(p.name), tuple(Parameter(_term(t), _type_of(t, ctx)) for t in p.terms)) for p in lib.predicates)
    )
    predicates = PredicateSet(
        Predicate(name, len(params), f"PDDL predicate ({' '.join([name, *map(str, params)])})", PDDL_CATEGORY)
        for name, params in signatures
    )
    schemas = []
    for action in sorted(lib.actions, key=lambda a: str(a.name)):
        params = tuple(Parameter(_term(v), _type_of(v, ctx)) for v in action.parameters)
        schemas.append(
            Schema(str(action.name), params, _conditions(action.precondition, ctx), _effects(action.effect, ctx))
        )
    for schema in schemas:
        for c in (*schema.preconditions, *schema.effects):
            for lit in c.body if isinstance(c, Forall) else (c,):
                try:
                    predicates.check_atom(lit.atom)
                except SymbolicError as exc:
                    near = rf"\(:action\s+{re.escape(schema.name)}\b[\s\S]*?\(\s*({re.escape(lit.atom.predicate)})[\s)]"
                    raise ctx.invalid(exc, near) from exc
    requirements = tuple(sorted(f":{r.value}" for r in lib.requirements))
    return Domain(str(lib.name), requirements, types, constants, predicates, signatures, tuple(schemas))


def read_domain(source: Source) -> Domain:
    """A domain from PDDL text (`str`) or a file (`pathlib.Path`)."""
    from pddl.parser.domain import DomainTransformer

    text, where = _text_of(source)
    ctx = _Context(text, where)
    lib = _parse(text, where, "domain", DomainTransformer)
    try:
        return _domain(lib, ctx)
    except SymbolicError as exc:
        raise ctx.invalid(exc) from exc


def read_problem(source: Source) -> Problem:
    """A problem from PDDL text (`str`) or a file (`pathlib.Path`)."""
    from pddl.parser.problem import ProblemTransformer

    text, where = _text_of(source)
    ctx = _Context(text, where)
    lib = _parse(text, where, "problem", ProblemTransformer)
    try:
        if lib.metric is not None:
            raise ctx.unsupported("numeric fluent or action cost", " (:metric)")
        init: list[Atom] = []
        for fact in lib.init:
            literal = _literal(fact, ctx)
            if not literal.positive:
                raise ParseError(f"the initial state lists true atoms only, found {literal}", source=where)
            init.append(literal.atom)
        objects = tuple(sorted((str(o.name), _type_of(o, ctx)) for o in lib.objects))
        requirements = tuple(sorted(f":{r.value}" for r in lib.requirements))
        goal = _conditions(lib.goal, ctx)
        return Problem(str(lib.name), str(lib.domain_name), requirements, objects, frozenset(init), goal)
    except SymbolicError as exc:
        raise ctx.invalid(exc) from exc


# ---------------------------------------------------------------- ours to library objects


_PDDL_NAME = re.compile(r"^[A-Za-z][-_A-Za-z0-9]*$")


def _pddl_name(value: str, what: str) -> str:
    """Our names may hold '.' or start with '_'; PDDL's may not, so refuse rather than mangle."""
    if not _PDDL_NAME.match(value):
        raise SymbolicError(
            f"{what} {value!r} cannot be written as PDDL: a PDDL name is a letter followed by letters, "
            "digits, '-' or '_'; rename it"
        )
    return value


def _lib_term(term: str, types: Mapping[str, str]) -> Any:
    from pddl.logic.terms import Constant, Variable

    tags = [_pddl_name(types[term], "type")] if types.get(term, ROOT_TYPE) != ROOT_TYPE else []
    if term.startswith("?"):
        return Variable(_pddl_name(term[1:], "variable"), tags)
    return Constant(_pddl_name(term, "object"))


def _lib_atom(atom: Atom, types: Mapping[str, str]) -> Any:
    from pddl.logic.predicates import Predicate as LibPredicate

    name = _pddl_name(atom.predicate, "predicate")
    return LibPredicate(name, *(_lib_term(a, types) for a in atom.args))


def _lib_literal(literal: Literal, types: Mapping[str, str]) -> Any:
    from pddl.logic.base import Not

    atom = _lib_atom(literal.atom, types)
    return atom if literal.positive else Not(atom)


def _lib_condition(condition: Condition, types: Mapping[str, str]) -> Any:
    from pddl.logic.base import And, ForallCondition
    from pddl.logic.terms import Variable

    if isinstance(condition, Literal):
        return _lib_literal(condition, types)
    tags = [_pddl_name(condition.type_name, "type")] if condition.type_name != ROOT_TYPE else []
    body = [_lib_literal(lit, {**types, condition.variable: condition.type_name}) for lit in condition.body]
    inner = body[0] if len(body) == 1 else And(*body)
    return ForallCondition(inner, [Variable(_pddl_name(condition.variable[1:], "variable"), tags)])


def _lib_and(parts: Sequence[Any]) -> Any:
    from pddl.logic.base import And

    return And(*parts)


def _lib_action(name: str, params: Sequence[Parameter], pre: Iterable[Condition], eff: Iterable[Literal]) -> Any:
    from pddl.action import Action

    types = {p.name: p.type_name for p in params}
    variables = [_lib_term(p.name, types) for p in params]
    pre_parts = [_lib_condition(c, types) for c in pre]
    return Action(
        _pddl_name(name, "action name"), variables, _lib_and(pre_parts), _lib_and([_lib_literal(e, types) for e in eff])
    )


def _requirements(values: Iterable[str]) -> list[Any]:
    from pddl.requirements import Requirements

    out = []
    for value in values:
        try:
            out.append(Requirements(value.lstrip(":")))
        except ValueError:
            raise SymbolicError(f"unknown PDDL requirement {value!r}") from None
    return out


def write_domain(domain: Domain) -> str:
    """The domain as PDDL text, printed by the `pddl` library; `read_domain` reads it back equal."""
    from pddl.core import Domain as LibDomain
    from pddl.logic.predicates import Predicate as LibPredicate
    from pddl.logic.terms import Constant

    predicates = []
    for name, params in domain.predicate_parameters:
        types = {p.name: p.type_name for p in params}
        predicates.append(LibPredicate(_pddl_name(name, "predicate"), *(_lib_term(p.name, types) for p in params)))
    constants = [Constant(_pddl_name(c, "object"), t if t != ROOT_TYPE else None) for c, t in domain.constants]
    actions = [_lib_action(s.name, s.parameters, s.preconditions, s.effects) for s in domain.schemas]
    lib = LibDomain(
        domain.name,
        requirements=_requirements(domain.requirements),
        types={t: (p if p != ROOT_TYPE else None) for t, p in domain.types},
        constants=constants,
        predicates=predicates,
        actions=actions,
    )
    return str(lib)


def write_problem(problem: Problem) -> str:
    """The problem as PDDL text, printed by the `pddl` library; `read_problem` reads it back equal."""
    from pddl.core import Problem as LibProblem
    from pddl.logic.terms import Constant

    objects = [Constant(_pddl_name(o, "object"), t if t != ROOT_TYPE else None) for o, t in problem.objects]
    lib = LibProblem(
        problem.name,
        domain_name=problem.domain_name,
        requirements=_requirements(problem.requirements),
        objects=objects,
        init=[_lib_atom(a, {}) for a in sorted(problem.init)],
        goal=_lib_and([_lib_condition(c, {}) for c in problem.goal]),
    )
    return str(lib)


def operator_to_pddl_action(operator: Operator) -> str:
    """A ground operator as a PDDL `:action` with no parameters (objects appear as constants).

    PDDL conjunctions are sets, so a literal listed twice is written once.
    """
    return str(_lib_action(operator.name, (), operator.preconditions, operator.effects))


# ---------------------------------------------------------------- plans


def parse_plan(text: str, source: str = "<plan>") -> tuple[PlanStep, ...]:
    """Plan lines `(action arg ...)`; blank lines and `;` comments are skipped."""
    steps: list[PlanStep] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        body = raw.split(";", 1)[0].strip()
        if not body:
            continue
        column = raw.index(body[0]) + 1
        words = body[1:-1].split() if body.startswith("(") and body.endswith(")") else None
        if not words or any(c in body[1:-1] for c in "()"):
            raise ParseError(
                "a plan step is one '(action arg ...)' per line",
                text=raw,
                line=number,
                column=column,
                source=source,
            )
        try:
            steps.append(
                PlanStep(check_name(words[0], "action name"), tuple(check_name(w, "object") for w in words[1:]))
            )
        except SymbolicError as exc:
            raise ParseError(str(exc), text=raw, line=number, column=column, source=source) from exc
    return tuple(steps)


def ground_plan(domain: Domain, problem: Problem, plan: Iterable[PlanStep]) -> tuple[Operator, ...]:
    """Ground each step's schema, checking arity, objects and parameter types."""
    types = {o.lower(): (o, t) for o, t in problem.object_types(domain).items()}
    out: list[Operator] = []
    for index, step in enumerate(plan):
        schema = domain.schema(step.name)
        if len(step.args) != len(schema.parameters):
            raise SymbolicError(f"plan step {index} {step}: {schema.name} takes {len(schema.parameters)} argument(s)")
        values = []
        for arg, param in zip(step.args, schema.parameters, strict=True):
            if arg.lower() not in types:
                raise SymbolicError(f"plan step {index} {step}: unknown object {arg!r}")
            name, type_name = types[arg.lower()]
            if not domain.is_subtype(type_name, param.type_name):
                raise SymbolicError(
                    f"plan step {index} {step}: {name} is a {type_name}, {param.name} needs a {param.type_name}"
                )
            values.append(name)
        out.append(schema.ground(values))
    return tuple(out)
