"""The text forms of literals, states and operator blocks, parsed and printed.

The operator block is what prompts show and what patches edit::

    PickRedCube
    - Preconditions:
    <TAB>(GripperOpen)
    <TAB>(not (OnTopOf blue_cube red_cube))
    - Effects:
    <TAB>(GripperHolding red_cube)

with a blank line between blocks. Printing is canonical (TAB indent, "None" for an empty
precondition list) and `parse(format(x)) == x`. Input is read leniently (any indentation,
an optional "- " before a literal or a name) but never guessed at: a block with no effects,
a literal that does not parse or a stray line raises `ParseError` naming the line and
column and quoting it. Unlike the reference, no block is ever dropped silently.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from nesycr.errors import ParseError, SymbolicError
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, State, check_name, is_variable
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.predicates import PredicateSet

PRECONDITIONS_HEADER = "- Preconditions:"
EFFECTS_HEADER = "- Effects:"
NONE = "None"
INDENT = "\t"
UNSUPPORTED = frozenset({"or", "imply", "exists", "when", "=", "either"})

# ---------------------------------------------------------------- s-expressions


@dataclass(frozen=True, slots=True)
class _Token:
    text: str
    column: int


@dataclass(frozen=True, slots=True)
class _Group:
    items: tuple[_Token | _Group, ...]
    column: int


_Node = _Token | _Group


@dataclass(frozen=True, slots=True)
class _Where:
    """The line being read: every error is raised through it, with a column in that line."""

    text: str
    line: int
    source: str

    def error(self, message: str, column: int) -> ParseError:
        return ParseError(message, text=self.text, line=self.line, column=column, source=self.source)


def _read_nodes(text: str, where: _Where, start: int = 0) -> tuple[_Node, ...]:
    stack: list[tuple[int, list[_Node]]] = [(0, [])]
    i, n = start, len(text)
    while i < n:
        ch = text[i]
        if ch.isspace():
            i += 1
        elif ch == "(":
            stack.append((i + 1, []))
            i += 1
        elif ch == ")":
            if len(stack) == 1:
                raise where.error("unexpected ')' with no matching '('", i + 1)
            column, items = stack.pop()
            stack[-1][1].append(_Group(tuple(items), column))
            i += 1
        else:
            begin = i
            while i < n and not text[i].isspace() and text[i] not in "()":
                i += 1
            stack[-1][1].append(_Token(text[begin:i], begin + 1))
    if len(stack) > 1:
        raise where.error("'(' is never closed: add the missing ')'", stack[-1][0])
    return tuple(stack[0][1])


def _read_one(text: str, where: _Where, start: int = 0) -> _Node:
    nodes = _read_nodes(text, where, start)
    if not nodes:
        raise where.error("expected a parenthesised literal, found nothing", start + 1)
    if len(nodes) > 1:
        raise where.error("unexpected text after the literal: write one literal per line", nodes[1].column)
    return nodes[0]


def _head(group: _Group) -> str | None:
    first = group.items[0] if group.items else None
    return first.text if isinstance(first, _Token) else None


# ---------------------------------------------------------------- literals and conditions


def _atom(node: _Node, where: _Where, predicates: PredicateSet | None) -> Atom:
    if not isinstance(node, _Group):
        raise where.error(f"expected an atom such as (OnTopOf a b), found {node.text!r}", node.column)
    if not node.items:
        raise where.error("empty parentheses: an atom needs a predicate name", node.column)
    name = _head(node)
    if name is None:
        raise where.error("an atom starts with a predicate name, not '('", node.items[0].column)
    if name.lower() in UNSUPPORTED or name.lower() in {"and", "not", "forall"}:
        raise where.error(f"'{name}' cannot appear here: expected an atom", node.column)
    args: list[str] = []
    for item in node.items[1:]:
        if isinstance(item, _Group):
            raise where.error(f"argument of {name} is a nested expression; arguments are object names", item.column)
        args.append(item.text)
    try:
        atom = Atom(name, tuple(args))
        if predicates is not None:
            predicates.check_atom(atom)
    except SymbolicError as exc:
        raise where.error(str(exc), node.column) from exc
    return atom


def _literal(node: _Node, where: _Where, predicates: PredicateSet | None) -> Literal:
    if isinstance(node, _Group) and _head(node) == "not":
        if len(node.items) != 2:
            raise where.error("(not ...) takes exactly one atom", node.column)
        return Literal(_atom(node.items[1], where, predicates), positive=False)
    return Literal(_atom(node, where, predicates), positive=True)


def _forall(node: _Group, where: _Where, predicates: PredicateSet | None) -> Forall:
    if len(node.items) != 3:
        raise where.error("write a forall as (forall (?x - type) body)", node.column)
    params, body = node.items[1], node.items[2]
    if not isinstance(params, _Group) or not all(isinstance(p, _Token) for p in params.items):
        raise where.error("a forall's variable list is (?x - type)", params.column)
    words = [p.text for p in params.items if isinstance(p, _Token)]
    if len(words) == 1:
        words = [words[0], "-", "thing"]
    if len(words) != 3 or words[1] != "-" or not is_variable(words[0]):
        raise where.error("a forall binds exactly one typed variable: (?x - type)", params.column)
    if isinstance(body, _Group) and _head(body) == "and":
        if len(body.items) < 2:
            raise where.error("(and) inside a forall needs at least one literal", body.column)
        literals = tuple(_literal(item, where, predicates) for item in body.items[1:])
    else:
        literals = (_literal(body, where, predicates),)
    try:
        return Forall(words[0], words[2], literals)
    except SymbolicError as exc:
        raise where.error(str(exc), node.column) from exc


def _condition(node: _Node, where: _Where, predicates: PredicateSet | None) -> Condition:
    if isinstance(node, _Group):
        head = _head(node)
        if head == "forall":
            return _forall(node, where, predicates)
        if head == "and":
            raise where.error("write each literal of an (and ...) on its own line", node.column)
        if head is not None and head.lower() in UNSUPPORTED:
            raise where.error(f"'{head}' is not supported: use literals, (not ...) and (forall ...)", node.column)
    return _literal(node, where, predicates)


def parse_literal(text: str, *, predicates: PredicateSet | None = None, source: str = "<text>") -> Literal:
    """`(P a b)` or `(not (P a b))`; with `predicates`, the atom is checked against the set."""
    where = _Where(text, 1, source)
    return _literal(_read_one(text, where), where, predicates)


def parse_condition(text: str, *, predicates: PredicateSet | None = None, source: str = "<text>") -> Condition:
    """A literal or `(forall (?x - type) literal-or-(and literal ...))`."""
    where = _Where(text, 1, source)
    return _condition(_read_one(text, where), where, predicates)


def parse_atom(text: str, *, predicates: PredicateSet | None = None, source: str = "<text>") -> Atom:
    """A single positive atom, such as `(OnTopOf a b)`."""
    where = _Where(text, 1, source)
    return _atom(_read_one(text, where), where, predicates)


def format_condition(condition: Condition) -> str:
    """The canonical text of a literal or forall; `parse_condition` reads it back equal."""
    return str(condition)


# ---------------------------------------------------------------- states


def format_state(state: Iterable[Atom]) -> str:
    """A dash list of atoms, sorted, one a line; the empty state prints as ''."""
    return "\n".join(f"- {atom}" for atom in sorted(state))


def _item(raw: str) -> tuple[str, int]:
    """Strip indentation and an optional leading '- '; return the rest and its 0-based start."""
    start = len(raw) - len(raw.lstrip())
    if raw.startswith("-", start):
        start += 1
        while start < len(raw) and raw[start].isspace():
            start += 1
    return raw[start:].rstrip(), start


def parse_state(text: str, *, predicates: PredicateSet | None = None, source: str = "<text>") -> State:
    """Read a dash list of ground atoms (blank lines and indentation are ignored)."""
    atoms: set[Atom] = set()
    for number, raw in enumerate(text.splitlines(), start=1):
        body, start = _item(raw)
        if not body:
            continue
        where = _Where(raw, number, source)
        node = _read_one(raw, where, start)
        if isinstance(node, _Group) and _head(node) == "not":
            raise where.error("a state lists true atoms only; leave false atoms out", node.column)
        atom = _atom(node, where, predicates)
        if not atom.is_ground:
            raise where.error(f"a state holds ground atoms only; {atom} has a variable", node.column)
        atoms.add(atom)
    return frozenset(atoms)


# ---------------------------------------------------------------- operator blocks


def format_operator(operator: Operator) -> str:
    """One canonical block, with no trailing newline."""
    pre = [f"{INDENT}{c}" for c in operator.preconditions] or [f"{INDENT}{NONE}"]
    eff = [f"{INDENT}{e}" for e in operator.effects]
    return "\n".join([operator.name, PRECONDITIONS_HEADER, *pre, EFFECTS_HEADER, *eff])


def format_operators(operators: Iterable[Operator]) -> str:
    """Canonical blocks separated by one blank line; no trailing newline."""
    return "\n\n".join(format_operator(op) for op in operators)


def _header(body: str) -> str | None:
    """'pre' or 'eff' when the (dash-stripped) line is a section header."""
    word = body.lower().rstrip(":").strip()
    if word in {"preconditions", "precondition"}:
        return "pre"
    if word in {"effects", "effect"}:
        return "eff"
    return None


@dataclass
class _Block:
    """One block being read; `section` is where the next line goes: 'name', 'pre' or 'eff'."""

    name: str
    where: _Where
    pre: list[Condition] = field(default_factory=list)
    eff: list[Literal] = field(default_factory=list)
    section: str = "name"
    saw_none: bool = False

    def finish(self) -> Operator:
        if self.section == "name":
            raise self.where.error(f"action {self.name!r} has no '{PRECONDITIONS_HEADER}' section", 1)
        if self.section == "pre":
            raise self.where.error(
                f"action {self.name!r} has no '{EFFECTS_HEADER}' section; every action changes something", 1
            )
        if not self.eff:
            raise self.where.error(f"action {self.name!r} has no effects; every action needs at least one", 1)
        try:
            return Operator(self.name, tuple(self.pre), tuple(self.eff))
        except SymbolicError as exc:
            raise self.where.error(f"action {self.name!r}: {exc}", 1) from exc


def _add_literal(block: _Block | None, raw: str, where: _Where, start: int, predicates: PredicateSet | None) -> None:
    if block is None:
        raise where.error("a literal outside any action: start the block with an action name line", start + 1)
    if block.section == "name":
        raise where.error(f"expected '{PRECONDITIONS_HEADER}' after action {block.name!r}", start + 1)
    node = _read_one(raw, where, start)
    if block.section == "pre":
        if block.saw_none:
            raise where.error("'None' means no preconditions: remove it or the literals", start + 1)
        block.pre.append(_condition(node, where, predicates))
        return
    if isinstance(node, _Group) and _head(node) == "forall":
        raise where.error("effects are literals; a forall is only allowed in preconditions", start + 1)
    block.eff.append(_literal(node, where, predicates))


def _enter_section(block: _Block | None, header: str, raw: str, where: _Where) -> None:
    lead = len(raw) - len(raw.lstrip()) + 1
    if block is None:
        raise where.error(f"{raw.strip()!r} before any action name line", lead)
    expected = {"name": "pre", "pre": "eff"}.get(block.section)
    if header != expected:
        wanted = {"pre": PRECONDITIONS_HEADER, "eff": EFFECTS_HEADER}
        hint = f"expected {wanted[expected]!r}" if expected else "a block has one of each section"
        raise where.error(f"unexpected {raw.strip()!r} in action {block.name!r}: {hint}", lead)
    block.section = header


def _mark_none(block: _Block | None, where: _Where, start: int) -> None:
    if block is None or block.section != "pre":
        raise where.error("'None' is only allowed as the whole precondition list", start + 1)
    if block.pre:
        raise where.error("'None' means no preconditions, but literals were listed before it", start + 1)
    block.saw_none = True


def _start_block(block: _Block | None, body: str, where: _Where, start: int) -> _Block:
    """A name line: it ends the block before it, which must be complete."""
    if block is not None and block.section == "name":
        raise where.error(f"expected '{PRECONDITIONS_HEADER}' after action {block.name!r}, found {body!r}", start + 1)
    if block is not None and block.section == "pre":
        raise where.error(
            f"expected a literal or '{EFFECTS_HEADER}' in action {block.name!r}, found {body!r}; "
            "literals are parenthesised, e.g. (GripperOpen)",
            start + 1,
        )
    if " " in body or "\t" in body:
        raise where.error(f"an action name is one word, found {body!r}", start + 1)
    try:
        check_name(body, "action name")
    except SymbolicError as exc:
        raise where.error(str(exc), start + 1) from exc
    return _Block(body, where)


def parse_operators(
    text: str, source: str = "<text>", *, predicates: PredicateSet | None = None
) -> tuple[Operator, ...]:
    """Every operator block in `text`, in order. An empty text is the empty procedure."""
    out: list[Operator] = []
    block: _Block | None = None
    for number, raw in enumerate(text.splitlines(), start=1):
        body, start = _item(raw)
        if not body:
            continue
        where = _Where(raw, number, source)
        header = _header(body)
        if body.startswith("("):
            _add_literal(block, raw, where, start, predicates)
        elif header is not None:
            _enter_section(block, header, raw, where)
        elif body.lower() == NONE.lower():
            _mark_none(block, where, start)
        else:
            if block is not None and block.section == "eff":
                out.append(block.finish())
            block = _start_block(block, body, where, start)
    if block is not None:
        out.append(block.finish())
    return tuple(out)
