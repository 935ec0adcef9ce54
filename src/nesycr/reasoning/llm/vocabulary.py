"""What an answer may name: the predicate set with its arities, the objects, the forall types.

A literal the model writes is parsed by the symbolic tool's own parser and then checked
here, so a hallucinated predicate, a wrong argument count or an object that is not in the
scene is refused with a "did you mean" hint the model sees on the re-ask.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass

from nesycr.errors import AnswerError, ParseError
from nesycr.symbolic.atoms import Condition, Forall, Literal, is_variable
from nesycr.symbolic.predicates import PredicateSet
from nesycr.symbolic.text import parse_condition

FORALL_TYPES = frozenset({"thing", "object"})


@dataclass(frozen=True)
class Vocabulary:
    predicates: PredicateSet
    objects: frozenset[str]

    @classmethod
    def of(cls, predicates: PredicateSet, objects: Iterable[str]) -> Vocabulary:
        return cls(predicates, frozenset(objects))

    def condition(self, text: str, where: str) -> Condition:
        """Parse one literal or forall and check every name in it."""
        try:
            condition = parse_condition(text, predicates=self.predicates, source=where)
        except ParseError as exc:
            raise AnswerError(f"{where}: {exc.reason} in {text!r}") from None
        self.check(condition, where, text)
        return condition

    def literal(self, text: str, where: str) -> Literal:
        condition = self.condition(text, where)
        if isinstance(condition, Forall):
            raise AnswerError(f"{where}: {text!r} is a forall; only plain literals are allowed here")
        return condition

    def check(self, condition: Condition, where: str, text: str = "") -> None:
        shown = text or str(condition)
        if isinstance(condition, Forall):
            if condition.type_name not in FORALL_TYPES:
                raise AnswerError(f"{where}: forall over type {condition.type_name!r} in {shown!r}; use (?x - thing)")
            bound = {condition.variable}
            literals: tuple[Literal, ...] = condition.body
        else:
            bound = set()
            literals = (condition,)
        for lit in literals:
            for arg in lit.atom.args:
                if is_variable(arg):
                    if arg not in bound:
                        raise AnswerError(
                            f"{where}: variable {arg} in {shown!r} is not bound by a forall; name the object"
                        )
                elif arg not in self.objects:
                    raise AnswerError(f"{where}: {self.unknown_object(arg)} in {shown!r}")

    def unknown_object(self, name: str) -> str:
        by_lower = {o.lower(): o for o in self.objects}
        close = [by_lower[name.lower()]] if name.lower() in by_lower else []
        close = close or difflib.get_close_matches(name, sorted(self.objects), n=1)
        hint = f"; did you mean {close[0]}?" if close else ""
        return f"unknown object {name!r}{hint} (objects: {', '.join(sorted(self.objects))})"
