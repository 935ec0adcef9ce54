"""Reading the baselines' free-form answers: numbered plans, dashed lists, fenced text, JSON, plan patches.

Each reader returns the value or raises `AnswerError` with what a model must change, so
the reasoner's re-ask loop can send it back; none guesses at an answer it cannot read.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

from nesycr.errors import AnswerError
from nesycr.reasoning.llm.answer_text import clean, json_object, strip_fences

NUMBERED = re.compile(r"^\s*(?:step\s*)?(?P<number>\d{1,3})\s*[.):]\s*(?P<body>\S.*?)\s*$", re.IGNORECASE)
DASHED = re.compile(r"^\s*[-*•]\s+(?P<body>\S.*?)\s*$")
FENCED = re.compile(r"^\s*```[^\n]*\n(?P<body>.*?)^\s*```", re.MULTILINE | re.DOTALL)
GOAL_REACHED = re.compile(r"\bgoal\s+(?:is\s+)?(?:already\s+)?reached\b", re.IGNORECASE)
MAX_STEPS = 200


def numbered_steps(answer: str, *, stop_at: str = "") -> tuple[str, ...]:
    """The numbered lines of an answer, in order; numbering must run 1, 2, 3, ...

    `stop_at` is a header after which the plan ends (Statler's "Predicted State").
    """
    text = clean(answer)
    if stop_at:
        text = re.split(rf"^[\s#*]*{re.escape(stop_at)}", text, maxsplit=1, flags=re.IGNORECASE | re.MULTILINE)[0]
    steps: list[str] = []
    for line in strip_fences(text).split("\n"):
        match = NUMBERED.match(line)
        if match is None:
            continue
        number = int(match.group("number"))
        if number != len(steps) + 1:
            raise AnswerError(
                f"step {number} follows step {len(steps)}: number the actions 1., 2., 3., ... one action per line"
            )
        steps.append(match.group("body").strip())
    if not steps:
        raise AnswerError("the answer has no numbered action: write each action on its own line as '1. ...', '2. ...'")
    if len(steps) > MAX_STEPS:
        raise AnswerError(f"the answer has {len(steps)} actions, more than {MAX_STEPS}: give the plan's actions only")
    return tuple(steps)


def dashed_items(answer: str) -> tuple[str, ...]:
    """The '- ' lines of an answer, in order (at least one)."""
    items = tuple(m.group("body") for line in clean(answer).split("\n") if (m := DASHED.match(line)))
    if not items:
        raise AnswerError("the answer has no line starting with '- ': start each item with a dash and a space")
    return items


def fenced_text(answer: str, what: str) -> str:
    """The text inside the answer's first ``` block, which must not be empty."""
    match = FENCED.search(clean(answer))
    if match is None:
        raise AnswerError(f"the answer has no {what} between triple backticks: write it as ```...```")
    body = match.group("body").strip()
    if not body:
        raise AnswerError(f"the {what} between the triple backticks is empty")
    return body


def single_fenced_line(answer: str, what: str) -> str:
    """A one-line description in ``` fences, as GPT4V-Robotics asks (inline fences are accepted too)."""
    text = clean(answer)
    inline = re.search(r"```(?P<body>[^`\n]+)```", text)
    body = inline.group("body").strip() if inline else fenced_text(text, what)
    return " ".join(body.split())


def json_fields(answer: str, required: Sequence[str]) -> dict[str, Any]:
    """The answer's JSON object, which must hold every `required` field."""
    data = json_object(clean(answer))
    missing = [name for name in required if name not in data]
    if missing:
        raise AnswerError(f"the JSON object lacks the field(s) {', '.join(missing)}; give every field asked for")
    return data


def text_list(value: Any, field: str) -> tuple[str, ...]:
    """A JSON field that holds one string or a list of strings (events, objects)."""
    if isinstance(value, str) and value.strip():
        return (value.strip(),)
    if isinstance(value, list) and value and all(isinstance(v, (str, list, dict)) for v in value):
        return tuple(v.strip() if isinstance(v, str) else _flat(v) for v in value)
    raise AnswerError(f"field {field!r} must be a non-empty list of strings")


def _flat(value: Any) -> str:
    if isinstance(value, list):
        return ", ".join(_flat(v) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k}: {_flat(v)}" for k, v in value.items())
    return str(value)


def goal_reached(answer: str) -> bool:
    """The answer says the goal is reached (Statler's stop word) and lists no further action."""
    text = clean(answer)
    if not GOAL_REACHED.search(text):
        return False
    return not any(NUMBERED.match(line) for line in text.split("\n"))


PATCH = re.compile(
    r"^\s*<{5,9}\s*SEARCH\s*\n(?P<search>.*?)^\s*={5,9}\s*\n(?P<replace>.*?)^\s*>{5,9}\s*REPLACE\s*$",
    re.MULTILINE | re.DOTALL,
)


def _plan_lines(text: str) -> list[str]:
    out = []
    for line in text.split("\n"):
        body = line.strip()
        if not body or body.startswith("```"):
            continue
        match = NUMBERED.match(body)
        out.append(" ".join((match.group("body") if match else body).split()))
    return out


def patched_plan(answer: str, plan: Sequence[str]) -> tuple[str, ...]:
    """The plan with the answer's one SEARCH/REPLACE block applied (Critic-V's correction proposal).

    SEARCH lines must be consecutive actions of the plan, matched without numbering or
    spacing; an empty SEARCH after a plan adds the REPLACE lines at its end.
    """
    blocks = list(PATCH.finditer(clean(answer)))
    if len(blocks) != 1:
        raise AnswerError(
            f"the answer has {len(blocks)} SEARCH/REPLACE blocks; give exactly one, from '<<<<<<< SEARCH' through "
            "'=======' to '>>>>>>> REPLACE'"
        )
    search = _plan_lines(blocks[0].group("search"))
    replace = _plan_lines(blocks[0].group("replace"))
    current = [" ".join(step.split()) for step in plan]
    if not search:
        return tuple(current + replace)
    for start in range(len(current) - len(search) + 1):
        if [s.lower() for s in current[start : start + len(search)]] == [s.lower() for s in search]:
            new = current[:start] + replace + current[start + len(search) :]
            if not new:
                raise AnswerError("the patch deletes every action of the plan; keep the actions the task still needs")
            return tuple(new)
    raise AnswerError(
        f"the SEARCH lines ({'; '.join(search)[:300]}) are not consecutive actions of the plan; copy them exactly "
        "from the action plan, one action per line"
    )
