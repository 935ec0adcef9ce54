"""Apply a SEARCH/REPLACE patch to a procedure's operator blocks.

Both sides are parsed as operator blocks (`nesycr.symbolic.text`), so indentation and
spacing do not matter and a malformed side is an error, not a silent no-op. SEARCH matches
a run of consecutive actions with the same names, preconditions and effects (in any
order); where it occurs more than once, the occurrence nearest the failing action is
replaced. An empty SEARCH inserts REPLACE just before the failing action (or at the end
when none failed). A patch that does not parse or matches nowhere raises `PatchError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from nesycr.errors import ParseError, PatchError
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch
from nesycr.symbolic.predicates import PredicateSet
from nesycr.symbolic.text import parse_operators


@dataclass(frozen=True)
class PatchApplication:
    """The patched procedure and where the patch went."""

    procedure: tuple[Operator, ...]
    start: int
    removed: tuple[Operator, ...]
    inserted: tuple[Operator, ...]


def _key(op: Operator) -> tuple[object, ...]:
    return (op.name, frozenset(op.preconditions), frozenset(op.effects))


def _parse(text: str, side: str, predicates: PredicateSet | None) -> tuple[Operator, ...]:
    try:
        return parse_operators(text, f"patch {side}", predicates=predicates)
    except ParseError as exc:
        raise PatchError(f"the {side} side of the patch does not parse: {exc}") from exc


def occurrences(procedure: Sequence[Operator], search: Sequence[Operator]) -> list[int]:
    """Start indices where `search` occurs as consecutive actions."""
    keys = [_key(op) for op in procedure]
    wanted = [_key(op) for op in search]
    n = len(wanted)
    return [i for i in range(len(keys) - n + 1) if keys[i : i + n] == wanted]


def distance(start: int, length: int, failing: int) -> int:
    """How far the span [start, start+length) is from the failing action (0 when it covers it)."""
    end = start + length - 1
    if start <= failing <= end:
        return 0
    return min(abs(start - failing), abs(end - failing))


def apply_patch(
    procedure: Sequence[Operator],
    patch: Patch,
    failing: int,
    predicates: PredicateSet | None = None,
) -> PatchApplication:
    """Apply `patch` at the occurrence of its SEARCH nearest `failing` (an index into `procedure`)."""
    procedure = tuple(procedure)
    search = _parse(patch.search, "SEARCH", predicates)
    replace = _parse(patch.replace, "REPLACE", predicates)
    if not search and not replace:
        raise PatchError("the patch is empty: SEARCH and REPLACE both hold no action")
    if not search:
        at = max(0, min(failing, len(procedure)))
        return PatchApplication((*procedure[:at], *replace, *procedure[at:]), at, (), replace)
    found = occurrences(procedure, search)
    if not found:
        names = ", ".join(op.name for op in search)
        nearby = ", ".join(op.name for op in procedure[max(0, failing - 3) : failing + 4])
        raise PatchError(
            f"the SEARCH side ({names}) does not occur in the procedure as consecutive actions with the same "
            f"preconditions and effects; copy the blocks exactly (actions near the failure: {nearby or 'none'})"
        )
    start = min(found, key=lambda i: (distance(i, len(search), failing), i))
    end = start + len(search)
    return PatchApplication((*procedure[:start], *replace, *procedure[end:]), start, search, replace)
