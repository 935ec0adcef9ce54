"""The SEARCH/REPLACE patch of the paper's Figure 10, read from an answer and checked.

Accepted: the git-conflict markers with three or more '<', '=' or '>' characters, in any
case, inside or outside a markdown fence, with a rationale before and prose after. Refused
with an exact message: a marker with the wrong word, a missing or repeated marker, markers
out of order, more than one patch, elided blocks ('...'), an empty SEARCH side, and a
SEARCH side that is not a run of consecutive actions of the procedure. The returned patch
carries the procedure's own text for the SEARCH side, so it applies however the model
ordered the literals.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

from nesycr.errors import AnswerError, ParseError
from nesycr.reasoning.llm.answer_text import FENCE, clean, strip_fences
from nesycr.reasoning.llm.schemas import PatchAnswer, validate
from nesycr.reasoning.llm.vocabulary import Vocabulary
from nesycr.symbolic.atoms import Forall
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch
from nesycr.symbolic.text import format_operators, parse_operators

SEARCH = re.compile(r"^\s*<{3,}\s*search\s*:?\s*$", re.IGNORECASE)
DIVIDER = re.compile(r"^\s*={3,}\s*$")
REPLACE = re.compile(r"^\s*>{3,}\s*replace\s*:?\s*$", re.IGNORECASE)
MARKER_LIKE = re.compile(r"^\s*(<{2,}|>{2,}|={2,})(?P<rest>.*)$")
ELISION = re.compile(r"^\s*(\.{2,}|…|:|⋮)\s*$")
FORMAT = "<<<<<<< SEARCH\n(operator blocks)\n=======\n(operator blocks)\n>>>>>>> REPLACE"


def _locate(text: str) -> tuple[int, int, int, list[str]]:
    """Line indexes of the three markers; every marker problem is an `AnswerError`."""
    rows = text.split("\n")
    found: dict[str, list[int]] = {"search": [], "divider": [], "replace": []}
    for i, row in enumerate(rows):
        if SEARCH.match(row):
            found["search"].append(i)
        elif DIVIDER.match(row):
            found["divider"].append(i)
        elif REPLACE.match(row):
            found["replace"].append(i)
        elif MARKER_LIKE.match(row) is not None:
            raise AnswerError(
                f"line {i + 1}: {row.strip()[:60]!r} is not a patch marker; the markers are "
                f"'<<<<<<< SEARCH', '=======' and '>>>>>>> REPLACE', each alone on its line"
            )
    counts = {k: len(v) for k, v in found.items()}
    if counts["search"] == 0:
        raise AnswerError(f"the answer has no '<<<<<<< SEARCH' line; write exactly one patch as\n{FORMAT}")
    if counts["search"] > 1:
        raise AnswerError(f"the answer has {counts['search']} SEARCH/REPLACE patches; give exactly one")
    if counts["divider"] == 0:
        raise AnswerError("the patch has no '=======' line between the SEARCH and REPLACE sides")
    if counts["replace"] == 0:
        raise AnswerError("the patch has no '>>>>>>> REPLACE' line closing it")
    if counts["divider"] > 1 or counts["replace"] > 1:
        raise AnswerError("the patch has more than one '=======' or '>>>>>>> REPLACE' line; give exactly one of each")
    s, d, r = found["search"][0], found["divider"][0], found["replace"][0]
    if not s < d < r:
        raise AnswerError(f"the patch markers are out of order; write\n{FORMAT}")
    return s, d, r, rows


def _blocks(rows: Sequence[str], side: str, vocabulary: Vocabulary | None, first_line: int) -> tuple[Operator, ...]:
    """The side's operator blocks; the REPLACE side is checked against the vocabulary, the SEARCH
    side is not (it must equal actions of the procedure, which is the stronger check)."""
    kept = [row for row in rows if not FENCE.match(row)]
    for offset, row in enumerate(rows):
        if ELISION.match(row):
            raise AnswerError(
                f"line {first_line + offset}: {row.strip()!r} in the {side} side elides text; "
                "write every action block in full"
            )
    try:
        predicates = vocabulary.predicates if vocabulary is not None else None
        operators = parse_operators("\n".join(kept), f"{side} side", predicates=predicates)
    except ParseError as exc:
        raise AnswerError(f"{side} side, line {exc.line}: {exc.reason}: {exc.text.strip()!r}") from None
    if vocabulary is None:
        return operators
    for op in operators:
        for condition in (*op.preconditions, *op.effects):
            vocabulary.check(condition, f"{side} side, action {op.name}")
    return operators


def _key(op: Operator) -> tuple[str, frozenset[object], frozenset[object]]:
    return op.name, frozenset(op.preconditions), frozenset(op.effects)


def _match(search: Sequence[Operator], procedure: Sequence[Operator]) -> tuple[Operator, ...]:
    """The procedure's own operators that the SEARCH side copies, or an error saying how it differs."""
    n = len(search)
    wanted = [_key(op) for op in search]
    for start in range(len(procedure) - n + 1):
        window = procedure[start : start + n]
        if [_key(op) for op in window] == wanted:
            return tuple(window)
    names = [op.name for op in procedure]
    for op in search:
        same = [p for p in procedure if p.name == op.name]
        if not same:
            raise AnswerError(
                f"the SEARCH side names {op.name!r}, which is not in the procedure "
                f"(its actions: {', '.join(names) or 'none'}); copy actions exactly from the procedure"
            )
        if all(_key(p) != _key(op) for p in same):
            raise AnswerError(f"the SEARCH side's {op.name!r} differs from the procedure's: {_diff(op, same[0])}")
    raise AnswerError(
        "the SEARCH side's actions are all in the procedure but not consecutive in this order; "
        "copy one consecutive run of actions"
    )


def _diff(given: Operator, actual: Operator) -> str:
    parts: list[str] = []
    for label, mine, theirs in (
        ("preconditions", given.preconditions, actual.preconditions),
        ("effects", given.effects, actual.effects),
    ):
        missing = [str(c) for c in theirs if c not in mine]
        extra = [str(c) for c in mine if c not in theirs]
        if missing:
            parts.append(f"{label} missing {', '.join(missing)}")
        if extra:
            parts.append(f"{label} not in the procedure {', '.join(extra)}")
    return "; ".join(parts) + "; copy the block exactly"


def _patch(
    search: tuple[Operator, ...], replace: tuple[Operator, ...], rationale: str, procedure: Sequence[Operator]
) -> Patch:
    if not search and procedure:
        raise AnswerError(
            "the SEARCH side is empty; copy the action(s) to change from the procedure (to insert before an "
            "action, SEARCH that action and REPLACE it with the new actions followed by it)"
        )
    for op in replace:
        if any(isinstance(e, Forall) for e in op.effects):
            raise AnswerError(f"action {op.name}: effects are literals; a forall is only allowed in preconditions")
    matched = _match(search, procedure) if search else ()
    if list(matched) == list(replace):
        raise AnswerError("the REPLACE side equals the SEARCH side; the patch changes nothing")
    return Patch(format_operators(matched), format_operators(replace), rationale.strip()[:2000])


def patch_from_text(text: str, vocabulary: Vocabulary, procedure: Sequence[Operator]) -> Patch:
    s, d, r, rows = _locate(text)
    search = _blocks(rows[s + 1 : d], "SEARCH", None, s + 2)
    replace = _blocks(rows[d + 1 : r], "REPLACE", vocabulary, d + 2)
    rationale = strip_fences("\n".join(rows[:s])).strip()
    return _patch(search, replace, rationale, procedure)


def patch_from_json(data: Mapping[str, Any], vocabulary: Vocabulary, procedure: Sequence[Operator]) -> Patch:
    if "search" not in data and isinstance(data.get("patch"), str):
        rationale = str(data.get("rationale", ""))
        return patch_from_text(clean(rationale + "\n" + data["patch"]), vocabulary, procedure)
    answer = validate(PatchAnswer, dict(data))
    search = _blocks(clean(answer.search).split("\n"), "SEARCH", None, 1)
    replace = _blocks(clean(answer.replace).split("\n"), "REPLACE", vocabulary, 1)
    return _patch(search, replace, answer.rationale, procedure)
