"""Reading a model's answer as text: cleaning, JSON, headed sections and list items.

Models decorate: markdown bold and headings, code fences, smart punctuation, full-width
parentheses, zero-width spaces, prose before and after. This module takes all of that
away and nothing more; whatever it cannot read raises `AnswerError` with the line and a
quote, which the reasoner sends back on the re-ask. Every pattern here is linear in the
answer's length, so an enormous answer is read (or refused by size) without a hang.
"""

from __future__ import annotations

import json
import re
import unicodedata
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from nesycr.errors import AnswerError

INVISIBLE = dict.fromkeys(map(ord, "\u200b\u200c\u200d\u2060\ufeff\u00ad"), None)
FENCE = re.compile(r"^\s*(```|~~~)")
ITEM = re.compile(r"^\s*(?:[-*•+‣◦]|\d{1,3}[.)])\s*(?P<body>.*?)\s*$")
HEADER = re.compile(r"^[\s#>*\-•_]*(?P<word>[A-Za-z][A-Za-z _/-]{0,40}?)[\s*_]*(?::(?P<rest>.*))?$")
THINKING = re.compile(r"<(think|thinking|reasoning)>.*?</\1>", re.DOTALL | re.IGNORECASE)
JSON_BLOCK = re.compile(r"^\s*```[ \t]*json[ \t]*\n(?P<body>.*?)^\s*```", re.DOTALL | re.IGNORECASE | re.MULTILINE)
NONE_WORDS = frozenset({"none", "(none)", "none.", "n/a", "nothing", "empty", "-", "[]"})


def clean(text: str) -> str:
    """NFKC-normalised text without invisible characters, markdown bold or a model's <think> block."""
    text = THINKING.sub("", unicodedata.normalize("NFKC", text).translate(INVISIBLE))
    text = text.replace("\r\n", "\n").replace("\r", "\n").replace("\u2028", "\n")
    return text.replace("**", "").replace("__", "")


def strip_fences(text: str) -> str:
    """The text without its code-fence lines (``` or ~~~, with or without a language tag)."""
    return "\n".join(line for line in text.split("\n") if not FENCE.match(line))


JSON_FENCE = re.compile(r"^\s*```[ \t]*json", re.IGNORECASE | re.MULTILINE)


def looks_like_json(text: str) -> bool:
    """The answer is a JSON object, bare or in a ```json fence (prose around it allowed)."""
    return strip_fences(text).lstrip().startswith("{") or JSON_FENCE.search(text) is not None


def json_object(text: str) -> dict[str, Any]:
    """The JSON object an answer holds: a ```json block's, or the outermost {...} of the text."""
    fenced = JSON_BLOCK.search(text)
    body = fenced.group("body") if fenced else strip_fences(text)
    start, end = body.find("{"), body.rfind("}")
    if start < 0 or end < start:
        raise AnswerError("the answer holds no JSON object: write one object {...} with the fields asked for")
    try:
        value = json.loads(body[start : end + 1])
    except json.JSONDecodeError as exc:
        raise AnswerError(f"the answer is not valid JSON: {exc.msg} at line {exc.lineno}, column {exc.colno}") from None
    if not isinstance(value, dict):
        raise AnswerError("the answer's JSON is not an object: write one object {...} with the fields asked for")
    return value


@dataclass(frozen=True)
class Line:
    number: int
    text: str


def lines(text: str) -> tuple[Line, ...]:
    return tuple(Line(i, raw) for i, raw in enumerate(text.split("\n"), start=1))


def _canonical(word: str) -> str:
    return " ".join(word.lower().replace("_", " ").replace("-", " ").split())


def sections(text: str, headers: Mapping[str, Sequence[str]]) -> dict[str, list[Line]]:
    """The lines under each known header, by section name; text before the first header is 'preamble'.

    A header is a line holding only one of the given header words, decorated or not
    ("Effects:", "### Effects", "- Effects:"), optionally followed after ':' by the first
    item ("Action: PickRedCube"). A section that appears twice is an error, except the
    rationale, whose parts are joined.
    """
    alias = {_canonical(word): name for name, words in headers.items() for word in (name, *words)}
    out: dict[str, list[Line]] = {"preamble": []}
    current = "preamble"
    for line in lines(text):
        match = HEADER.match(line.text) if len(line.text) < 200 else None
        name = alias.get(_canonical(match.group("word"))) if match else None
        if match is not None and name is not None:
            if name in out and name != "rationale":
                raise AnswerError(f"line {line.number}: section {name!r} appears twice; give each section once")
            out.setdefault(name, [])
            current = name
            rest = (match.group("rest") or "").strip()
            if rest:
                out[name].append(Line(line.number, rest))
            continue
        out[current].append(line)
    return out


@dataclass(frozen=True)
class Item:
    """One list entry: its text without the bullet, and the line it came from."""

    line: Line
    body: str


def list_items(section: Sequence[Line]) -> tuple[Item, ...]:
    """Bulleted or numbered entries and bare '(...)' lines; other lines are commentary."""
    out: list[Item] = []
    for line in section:
        if FENCE.match(line.text) or not line.text.strip():
            continue
        match = ITEM.match(line.text)
        if match is not None:
            if match.group("body"):
                out.append(Item(line, match.group("body")))
        elif line.text.lstrip().startswith("(") or line.text.strip().lower() in NONE_WORDS:
            out.append(Item(line, line.text.strip()))
    return tuple(out)


def is_none(items: Sequence[Item]) -> bool:
    """The list is the single word 'None' (or a synonym): explicitly empty."""
    return len(items) == 1 and items[0].body.strip().lower().rstrip(".") in NONE_WORDS | {"none"}


def paren_groups(body: str, where: str) -> list[str]:
    """The top-level '(...)' groups of one entry, allowing ',', ';' or 'and' between them."""
    groups: list[str] = []
    depth, start, gap_start = 0, -1, 0
    for i, ch in enumerate(body):
        if ch == "(":
            if depth == 0:
                _check_gap(body[gap_start:i], where)
                start = i
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                raise AnswerError(f"{where}: unexpected ')' in {body!r}")
            if depth == 0:
                groups.append(body[start : i + 1])
                gap_start = i + 1
    if depth > 0:
        raise AnswerError(f"{where}: '(' is never closed in {body!r}: add the missing ')'")
    _check_gap(body[gap_start:], where)
    return groups


def _check_gap(gap: str, where: str) -> None:
    rest = gap.strip().strip(",;.").strip()
    if rest and rest.lower() != "and":
        raise AnswerError(
            f"{where}: unexpected text {rest!r}; write each literal in parentheses, e.g. (GripperOpen), one per line"
        )
