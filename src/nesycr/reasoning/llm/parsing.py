"""Per-stage parsers: a model's answer, JSON or headed text, into typed values, validated.

Every parser takes the raw answer and returns the stage's value or raises `AnswerError`
with a message written for the model: what was wrong, on which line, and how to write it.
Both answer forms are accepted whatever was asked for, since servers that take a JSON
format do not always keep to it.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Sequence
from dataclasses import dataclass

from nesycr.errors import AnswerError, ParseError, SymbolicError
from nesycr.reasoning.llm.answer_text import (
    Item,
    Line,
    clean,
    is_none,
    json_object,
    list_items,
    looks_like_json,
    paren_groups,
    sections,
    strip_fences,
)
from nesycr.reasoning.llm.patch_text import patch_from_json, patch_from_text
from nesycr.reasoning.llm.schemas import (
    CodeAnswer,
    GoalAnswer,
    StateAnswer,
    TransitionAnswer,
    TransitionsAnswer,
    validate,
)
from nesycr.reasoning.llm.vocabulary import Vocabulary
from nesycr.symbolic.atoms import Atom, Condition, Forall, Literal, State, check_name
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.patch import Patch

RATIONALE = ("reasoning", "prediction rationale", "refinement rationale", "explanation", "analysis")
TRANSITION_HEADERS = {
    "rationale": RATIONALE,
    "action": ("action name", "action semantic", "predicted action", "name", "semantic"),
    "preconditions": ("precondition", "pre conditions", "pre"),
    "effects": ("effect",),
}
STATE_HEADERS = {
    "rationale": RATIONALE,
    "state": ("atoms", "symbolic state", "state predictions", "initial state"),
}
GOAL_HEADERS = {"rationale": RATIONALE, "goal": ("goal literals", "goal condition", "proposed goal")}
WORD = re.compile(r"[A-Za-z][A-Za-z0-9]*")
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_\-.]*")
STEP_HEADER = re.compile(r"^[#*\s]*step\s+(\d+)\s*[:.]?[*\s]*$", re.MULTILINE | re.IGNORECASE)
"""The line that opens one step's label in a text answer for several steps ('Step 12:', '## Step 12')."""


def _prepare(answer: str, limit: int) -> str:
    if len(answer) > limit:
        raise AnswerError(f"the answer is {len(answer)} characters long, over the limit of {limit}; answer briefly")
    text = clean(answer)
    if not text.strip():
        raise AnswerError("the answer is empty; give the sections asked for")
    return text


# ---------------------------------------------------------------- literals in list sections


def _conditions(items: Sequence[Item], vocabulary: Vocabulary, section: str) -> list[Condition]:
    if is_none(items):
        return []
    out: list[Condition] = []
    for item in items:
        where = f"line {item.line.number} ({section})"
        if item.body.strip().lower().rstrip(".") in {"none", "n/a"}:
            raise AnswerError(f"{where}: 'None' is only allowed as the whole list; remove it or the literals")
        if "(" not in item.body:
            word = item.body.split()[0].strip(",.;:") if item.body.split() else item.body
            example = f"({word})" if word in vocabulary.predicates else "e.g. (GripperOpen)"
            raise AnswerError(f"{where}: {item.body!r} is not a literal; write it in parentheses, {example}")
        groups = paren_groups(item.body, where)
        out.extend(vocabulary.condition(group, where) for group in groups)
    return out


def _strings(values: Sequence[str], vocabulary: Vocabulary, section: str) -> list[Condition]:
    items = [Item(Line(i, v), clean(v).strip().lstrip("-*• ").strip()) for i, v in enumerate(values, start=1)]
    items = [item for item in items if item.body]
    for item in items:
        if item.body.lower() in {"none", "n/a"} and len(items) > 1:
            raise AnswerError(f"{section}: 'None' among other entries; give [] for an empty list")
    if is_none(items):
        return []
    out: list[Condition] = []
    for item in items:
        where = f"{section}[{item.line.number - 1}]"
        groups = paren_groups(item.body, where)
        if not groups:
            raise AnswerError(f"{where}: {item.body!r} is not a literal; write it in parentheses, e.g. (GripperOpen)")
        out.extend(vocabulary.condition(group, where) for group in groups)
    return out


def _literals_only(conditions: Sequence[Condition], section: str) -> list[Literal]:
    out: list[Literal] = []
    for c in conditions:
        if isinstance(c, Forall):
            raise AnswerError(f"{section}: {c} is a forall; list each literal here instead")
        out.append(c)
    return out


# ---------------------------------------------------------------- label_transition


def action_name(raw: str) -> str:
    """A CamelCase action name from one word or a short phrase ('pick up red cube' -> PickUpRedCube)."""
    text = raw.strip().strip("`'\"").strip().rstrip(".:")
    try:
        return check_name(text, "action name")
    except SymbolicError:
        words = text.replace("_", " ").replace("-", " ").split()
        if not words or len(words) > 12 or not all(WORD.fullmatch(w) for w in words):
            raise AnswerError(
                f"the action name {raw.strip()[:80]!r} is not a name: give one CamelCase word such as PickUpRedCube"
            ) from None
        return "".join(w[:1].upper() + w[1:] for w in words)


def _first_sentence(text: str) -> str:
    """The operator's description: the rationale's first sentence, kept short."""
    flat = " ".join(text.split())
    end = flat.find(". ")
    return (flat if end < 0 else flat[: end + 1])[:200]


def _operator(name: str, pre: Sequence[Condition], eff: Sequence[Condition], description: str) -> Operator:
    effects = _literals_only(eff, "effects")
    if not effects:
        raise AnswerError("the effects are empty; every action changes something: list what it makes true or false")
    try:
        return Operator(name, tuple(pre), tuple(effects), description=_first_sentence(description))
    except SymbolicError as exc:
        raise AnswerError(f"the action is not valid: {exc}") from None


NO_ACTION = "None"
"""The action name that says the robot did not cause the step's changes."""


@dataclass(frozen=True)
class NoAction:
    """The labeller's answer that the step's changes are none of the robot's doing."""

    reason: str


def parse_transition(answer: str, vocabulary: Vocabulary, limit: int = 200_000) -> Operator | NoAction:
    """The operator that names one demonstrated transition, or `NoAction` when the answer's action is None."""
    text = _prepare(answer, limit)
    if looks_like_json(text):
        return _json_transition(validate(TransitionAnswer, json_object(text)), vocabulary)
    found = sections(strip_fences(text), TRANSITION_HEADERS)
    said = [line.text.strip().removeprefix("- ").strip() for line in found.get("action", ()) if line.text.strip()]
    if said[:1] == [NO_ACTION]:
        rationale = " ".join(line.text.strip() for line in found.get("rationale", found["preamble"]))
        return NoAction(rationale.strip() or "the answer names no action")
    for name in ("preconditions", "effects"):
        if name not in found:
            raise AnswerError(f"the answer has no '{name.capitalize()}:' section; give Action, Preconditions, Effects")
    if "action" in found:
        names = list_items(found["action"]) or tuple(
            Item(line, line.text.strip()) for line in found["action"] if line.text.strip()
        )
        if not names:
            raise AnswerError("the 'Action:' section is empty; give one CamelCase action name")
        name = action_name(names[0].body)
    else:
        before = [line.text.strip() for line in found.get("rationale", found["preamble"]) if line.text.strip()]
        if not before or not NAME.fullmatch(before[-1]):
            raise AnswerError("the answer has no 'Action:' section; give the action name under 'Action:'")
        name = before[-1]
    pre = _conditions(list_items(found["preconditions"]), vocabulary, "preconditions")
    eff = _conditions(list_items(found["effects"]), vocabulary, "effects")
    rationale = " ".join(line.text.strip() for line in found.get("rationale", found["preamble"]))
    return _operator(name, pre, eff, rationale)


def _json_transition(data: TransitionAnswer, vocabulary: Vocabulary) -> Operator | NoAction:
    if data.action.strip() == NO_ACTION:
        return NoAction(data.rationale.strip() or "the answer names no action")
    pre = _strings(data.preconditions, vocabulary, "preconditions")
    eff = _strings(data.effects, vocabulary, "effects")
    return _operator(action_name(data.action), pre, eff, data.rationale)


def parse_transitions(
    answer: str, vocabulary: Vocabulary, steps: Sequence[int], limit: int = 200_000
) -> tuple[dict[int, Operator | NoAction], dict[int, str]]:
    """One answer that labels several steps: the steps' labels that read, and the problems of those that don't.

    An answer whose shape is wrong raises `AnswerError`: no 'Step N:' lines, a step labelled twice
    or missing, or a label for a step not asked about, which most often means the labels are
    shifted by one, so that every one of them would name the wrong step.
    """
    text = _prepare(answer, limit)
    blocks: list[tuple[int, TransitionAnswer | str]]
    if looks_like_json(text):
        blocks = [(label.step, label) for label in validate(TransitionsAnswer, json_object(text)).steps]
    else:
        body = strip_fences(text)
        heads = list(STEP_HEADER.finditer(body))
        if not heads:
            raise AnswerError("the answer has no 'Step N:' line; open each step's label with its own line 'Step N:'")
        ends = [head.start() for head in heads[1:]] + [len(body)]
        blocks = [(int(head.group(1)), body[head.end() : end]) for head, end in zip(heads, ends, strict=True)]
    asked = f"steps {steps[0]} to {steps[-1]}, each under its own number"
    numbers = [step for step, _ in blocks]
    for step in numbers:
        if step not in steps:
            raise AnswerError(f"step {step} was not asked about; label {asked}")
        if numbers.count(step) > 1:
            raise AnswerError(f"step {step} is labelled twice; give each step one label")
    missing = [str(step) for step in steps if step not in numbers]
    if missing:
        raise AnswerError(f"no label for step {', '.join(missing)}; label {asked}")
    labels: dict[int, Operator | NoAction] = {}
    problems: dict[int, str] = {}
    for step, block in blocks:
        try:
            labels[step] = (
                parse_transition(block, vocabulary, limit)
                if isinstance(block, str)
                else _json_transition(block, vocabulary)
            )
        except (AnswerError, ParseError, SymbolicError) as exc:
            problems[step] = str(exc)
    return labels, problems


# ---------------------------------------------------------------- translate_observation


def _state(conditions: Sequence[Condition], section: str) -> State:
    atoms: set[Atom] = set()
    for lit in _literals_only(conditions, section):
        if not lit.positive:
            raise AnswerError(f"{section}: {lit} is negated; a state lists only the atoms that hold")
        atoms.add(lit.atom)
    return frozenset(atoms)


def parse_state(answer: str, vocabulary: Vocabulary, limit: int = 200_000) -> State:
    """A symbolic state: the ground atoms that hold, over the known predicates and objects."""
    text = _prepare(answer, limit)
    if looks_like_json(text):
        data = validate(StateAnswer, json_object(text))
        return _state(_strings(data.atoms, vocabulary, "atoms"), "atoms")
    found = sections(strip_fences(text), STATE_HEADERS)
    body = found.get("state")
    if body is None:
        raise AnswerError("the answer has no 'State:' section; list the atoms that hold under 'State:'")
    items = list_items(body)
    if not items:
        raise AnswerError("the 'State:' section lists no atoms; list each atom as '- (Predicate args)'")
    return _state(_conditions(items, vocabulary, "state"), "state")


# ---------------------------------------------------------------- propose_goal


def parse_goal(answer: str, vocabulary: Vocabulary, limit: int = 200_000) -> tuple[Literal, ...] | None:
    """The goal literals, or None to keep the pipeline's default goal."""
    text = _prepare(answer, limit)
    if looks_like_json(text):
        data = validate(GoalAnswer, json_object(text))
        if data.keep_default:
            return None
        goal = _literals_only(_strings(data.goal, vocabulary, "goal"), "goal")
        if not goal:
            raise AnswerError("keep_default is false but the goal is empty; give the goal or keep the default")
        return tuple(goal)
    found = sections(strip_fences(text), GOAL_HEADERS)
    body = found.get("goal")
    if body is None:
        raise AnswerError("the answer has no 'Goal:' section; write 'Goal: keep' or list the goal literals")
    items = list_items(body)
    words = " ".join(line.text.strip().lower() for line in body).strip(" .")
    if words in {"keep", "keep default", "keep the default", "default"} or (not items and words.startswith("keep")):
        return None
    if not items:
        raise AnswerError("the 'Goal:' section is empty; write 'keep' or list each goal literal as '- (...)'")
    goal = _literals_only(_conditions(items, vocabulary, "goal"), "goal")
    if not goal:
        raise AnswerError("the goal is 'None'; write 'Goal: keep' to keep the default, or list goal literals")
    return tuple(goal)


# ---------------------------------------------------------------- propose_patch


def parse_patch(answer: str, vocabulary: Vocabulary, procedure: Sequence[Operator], limit: int = 200_000) -> Patch:
    """One SEARCH/REPLACE patch whose SEARCH side is consecutive actions of `procedure`."""
    text = _prepare(answer, limit)
    if looks_like_json(text):
        return patch_from_json(json_object(text), vocabulary, procedure)
    return patch_from_text(text, vocabulary, procedure)


# ---------------------------------------------------------------- write_code

CODE_FENCE = re.compile(r"^\s*```[ \t]*(?P<lang>[A-Za-z0-9_+-]*)[ \t]*$")


def _fenced_blocks(text: str) -> list[tuple[str, str]]:
    blocks: list[tuple[str, str]] = []
    lang: str | None = None
    body: list[str] = []
    for line in text.split("\n"):
        match = CODE_FENCE.match(line)
        if match is None:
            if lang is not None:
                body.append(line)
            continue
        if lang is None:
            lang, body = match.group("lang").lower(), []
        else:
            blocks.append((lang, "\n".join(body)))
            lang = None
    if lang is not None:
        raise AnswerError("a ``` code fence is opened but never closed; close it with ```")
    return blocks


@dataclass(frozen=True)
class CodeRefusal:
    """The code writer's answer that one step of the procedure cannot be carried out by any function."""

    step: int
    reason: str


REFUSAL_LINE = re.compile(r"^\s*Cannot realise step (\d+)[^:\n]*:\s*(\S.*)$", re.MULTILINE)


def _refusal(text: str, steps: int) -> CodeRefusal:
    found = REFUSAL_LINE.search(text)
    if found is None:
        raise AnswerError("a refusal must read 'Cannot realise step N: why', with N the step's number")
    step = int(found.group(1))
    if not 1 <= step <= steps:
        raise AnswerError(f"step {step} is not in the procedure, whose steps are numbered 1 to {steps}")
    return CodeRefusal(step, found.group(2).strip())


def parse_code(answer: str, limit: int = 200_000, steps: int = 0) -> str | CodeRefusal:
    """The Python program: the one python-fenced block, or the whole answer if it is bare Python.

    With `steps` (the procedure's length), an answer that refuses one step instead of writing
    the program is read as a `CodeRefusal`, so the refused step can go back to the world model.
    """
    if len(answer) > limit:
        raise AnswerError(f"the answer is {len(answer)} characters long, over the limit of {limit}")
    text = answer.replace("\r\n", "\n").replace("\ufeff", "")
    if not text.strip():
        raise AnswerError("the answer is empty; give the program in one ```python block")
    if looks_like_json(text) and '"code"' in text:
        fields = validate(CodeAnswer, json_object(text))
        if fields.cannot_realise.strip() and steps:
            step_and_reason = re.sub(r"^(?i:step)\s*", "", fields.cannot_realise.strip())
            return _refusal("Cannot realise step " + step_and_reason, steps)
        text = fields.code
    elif steps and REFUSAL_LINE.search(text) and "```" not in text:
        return _refusal(text, steps)
    blocks = _fenced_blocks(text)
    python = [body for lang, body in blocks if lang in {"python", "py", "python3"}]
    if len(python) > 1:
        raise AnswerError(f"the answer has {len(python)} python blocks; give the whole program in one block")
    if python:
        code = python[0]
    elif len(blocks) == 1:
        code = blocks[0][1]
    elif blocks:
        raise AnswerError(f"the answer has {len(blocks)} code blocks and none is marked python; give one ```python")
    else:
        code = text
    code = code.strip("\n")
    if not code.strip():
        raise AnswerError("the program is empty; write the code for the procedure")
    try:
        tree = ast.parse(code)
    except UnicodeError:
        raise AnswerError(
            "the program holds a character that is not text (a lone surrogate); write only valid UTF-8"
        ) from None
    except SyntaxError as exc:
        where = f"line {exc.lineno}, column {exc.offset}" if exc.lineno else "somewhere"
        quoted = f": {exc.text.strip()!r}" if exc.text else ""
        hint = "" if python or blocks else " (no ```python block was found, so the whole answer was read as code)"
        raise AnswerError(f"the program is not valid Python: {exc.msg} at {where}{quoted}{hint}") from None
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names = ", ".join(alias.name for alias in node.names)
            raise AnswerError(
                f"the program imports {names} at line {node.lineno}; nothing can be imported: "
                "use only the documented functions and plain Python"
            )
    return code + "\n"
