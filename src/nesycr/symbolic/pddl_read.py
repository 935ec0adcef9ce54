"""PDDL domains and problems read through the `pddl` library into our values.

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
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, TypeVar

from nesycr.errors import ParseError, SymbolicError
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, condition_literals
from nesycr.symbolic.operators import Parameter, Schema
from nesycr.symbolic.pddl_model import ROOT_TYPE, Domain, Problem
from nesycr.symbolic.predicates import Predicate, PredicateSet

PDDL_CATEGORY = "pddl"
Source = str | os.PathLike[str]
_T = TypeVar("_T")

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


def _position(text: str, at: int) -> tuple[int, int]:
    """The 1-based line and column of character offset `at`."""
    return text.count("\n", 0, at) + 1, at - (text.rfind("\n", 0, at) + 1) + 1


def _syntax_error(text: str, source: str, line: int, column: int, hint: str) -> ParseError:
    got = _line(text, line)[column - 1 : column + 19]
    return ParseError(
        f"PDDL syntax error at {got!r}{hint}", text=_line(text, line), line=line, column=column, source=source
    )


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
            raise _syntax_error(text, source, int(exc.line), int(exc.column), hint) from exc
        last = len(text.splitlines()) or 1
        raise ParseError(
            f"PDDL ends early: a ')' is missing{hint}", text=_line(text, last), line=last, column=1, source=source
        ) from exc
    except UnexpectedInput as exc:
        raise _syntax_error(text, source, int(exc.line), int(exc.column), hint) from exc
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

_QUANTIFIED_EFFECT = "quantified effect (forall in :effect)"
_CONSTRUCT_PATTERNS = {
    "equality (=)": r"\(\s*=",
    "disjunction (or)": r"\(\s*or\b",
    "implication (imply)": r"\(\s*imply\b",
    "existential precondition (exists)": r"\(\s*exists\b",
    "conditional effect (when)": r"\(\s*when\b",
    _QUANTIFIED_EFFECT: r":effect[\s\S]*?\(\s*forall\b",
    "numeric fluent or action cost": r"\(\s*(increase|decrease|assign|scale-up|scale-down)\b",
    "numeric comparison": r"\(\s*(<=|>=|<|>)\s",
    "either type": r"\(\s*either\b",
    "derived predicate": r"\(\s*:derived\b",
}


@dataclass(frozen=True)
class _Context:
    """The text being read, so that an error found on a library object can point into it."""

    text: str
    source: str

    def _error(self, message: str, at: int | None) -> ParseError:
        line, column = _position(self.text, at) if at is not None else (0, 0)
        return ParseError(message, text=_line(self.text, line), line=line, column=column, source=self.source)

    def unsupported(self, construct: str, detail: str = "") -> ParseError:
        pattern = _CONSTRUCT_PATTERNS.get(construct)
        found = re.search(pattern, self.text, flags=re.IGNORECASE) if pattern else None
        at = None
        if found is not None:
            # The effect pattern starts at ':effect'; point at its 'forall' instead.
            at = found.end() - len("forall") if construct == _QUANTIFIED_EFFECT else found.start()
        message = f"unsupported PDDL construct: {construct}{detail}; supported are :strips, :typing, "
        message += ":negative-preconditions and forall preconditions over literals"
        return self._error(message, at)

    def invalid(self, exc: SymbolicError, near: str = "") -> ParseError:
        """Our types refused a value; `near` (a regex) points at its first occurrence when given."""
        found = re.search(near, self.text) if near else None
        at = None
        if found is not None:
            at = found.start(found.lastindex) if found.lastindex else found.start()
        return self._error(f"PDDL that our types refuse: {exc}", at)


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


def _action_parts(formula: Any) -> tuple[Any, ...]:
    """A precondition's or effect's conjuncts, less the library's value for an empty `()` (an empty `or`)."""
    from pddl.logic.base import Or

    return tuple(p for p in _conjuncts(formula) if not (isinstance(p, Or) and not p.operands))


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
        return _QUANTIFIED_EFFECT
    kind = type(formula).__name__
    if kind in {"Increase", "Decrease", "Assign", "ScaleUp", "ScaleDown"}:
        return "numeric fluent or action cost"
    if kind in {"GreaterThan", "GreaterEqualThan", "LesserThan", "LesserEqualThan", "EqualTo"}:
        return "numeric comparison"
    return f"{kind} formula"


def _conditions(formula: Any, ctx: _Context) -> tuple[Condition, ...]:
    from pddl.logic.base import ForallCondition

    out: list[Condition] = []
    for part in _action_parts(formula):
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
    return tuple(_literal(p, ctx) for p in _action_parts(formula))


def _requirements(lib: Any) -> tuple[str, ...]:
    return tuple(sorted(f":{r.value}" for r in lib.requirements))


def _check_schema_atoms(schemas: list[Schema], predicates: PredicateSet, ctx: _Context) -> None:
    """`Domain` checks this too; checking first lets the error point at the offending atom."""
    for schema in schemas:
        for condition in (*schema.preconditions, *schema.effects):
            for lit in condition_literals(condition):
                try:
                    predicates.check_atom(lit.atom)
                except SymbolicError as exc:
                    name, predicate = re.escape(schema.name), re.escape(lit.atom.predicate)
                    raise ctx.invalid(exc, rf"\(:action\s+{name}\b[\s\S]*?\(\s*({predicate})[\s)]") from exc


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
    _check_schema_atoms(schemas, predicates, ctx)
    return Domain(str(lib.name), _requirements(lib), types, constants, predicates, signatures, tuple(schemas))


def _problem(lib: Any, ctx: _Context) -> Problem:
    if lib.metric is not None:
        raise ctx.unsupported("numeric fluent or action cost", " (:metric)")
    init: list[Atom] = []
    for fact in lib.init:
        literal = _literal(fact, ctx)
        if not literal.positive:
            raise ParseError(
                f"the initial state lists true atoms only, found {literal}; leave false atoms out of :init",
                source=ctx.source,
            )
        init.append(literal.atom)
    objects = tuple(sorted((str(o.name), _type_of(o, ctx)) for o in lib.objects))
    goal = _conditions(lib.goal, ctx)
    return Problem(str(lib.name), str(lib.domain_name), _requirements(lib), objects, frozenset(init), goal)


def _read(source: Source, start: str, transformer: Callable[[], Any], convert: Callable[[Any, _Context], _T]) -> _T:
    text, where = _text_of(source)
    ctx = _Context(text, where)
    lib = _parse(text, where, start, transformer)
    try:
        return convert(lib, ctx)
    except SymbolicError as exc:
        raise ctx.invalid(exc) from exc


def read_domain(source: Source) -> Domain:
    """A domain from PDDL text (`str`) or a file (`pathlib.Path`)."""
    from pddl.parser.domain import DomainTransformer

    return _read(source, "domain", DomainTransformer, _domain)


def read_problem(source: Source) -> Problem:
    """A problem from PDDL text (`str`) or a file (`pathlib.Path`)."""
    from pddl.parser.problem import ProblemTransformer

    return _read(source, "problem", ProblemTransformer, _problem)
