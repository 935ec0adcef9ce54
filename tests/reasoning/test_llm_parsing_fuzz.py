"""Property: no model output crashes a parser; it parses or raises AnswerError with a message."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nesycr.errors import AnswerError
from nesycr.reasoning.llm.parsing import parse_code, parse_goal, parse_patch, parse_state, parse_transition
from nesycr.reasoning.llm.vocabulary import Vocabulary
from nesycr.symbolic.predicates import DEFAULT_PREDICATES
from tests.reasoning.llm_testkit import GOOD, OBJECTS, PROCEDURE

VOCABULARY = Vocabulary.of(DEFAULT_PREDICATES, OBJECTS)
PARSERS: dict[str, Callable[[str], Any]] = {
    "label_transition": lambda text: parse_transition(text, VOCABULARY),
    "translate_observation": lambda text: parse_state(text, VOCABULARY),
    "propose_goal": lambda text: parse_goal(text, VOCABULARY),
    "propose_patch": lambda text: parse_patch(text, VOCABULARY, PROCEDURE),
    "write_code": parse_code,
}

PIECES = [
    "Rationale:",
    "Action:",
    "Preconditions:",
    "Effects:",
    "State:",
    "Goal:",
    "- ",
    "\n",
    "\t",
    "(",
    ")",
    "(not ",
    "(forall (?x - thing) ",
    "(GripperOpen)",
    "(OnTopOf red_cube floor)",
    "red_cube",
    "?x",
    "None",
    "<<<<<<< SEARCH",
    "=======",
    ">>>>>>> REPLACE",
    "```",
    "```python",
    "```json",
    "{",
    "}",
    '"effects": [',
    "]",
    ",",
    "...",
    "**",
    "#",
    "1.",
    "keep",
    "ApproachRedCube",
    "- Preconditions:",
    "- Effects:",
    "\u200b",
    "（",
    "）",
    "é",
    "<think>",
    "</think>",
    "import os",
    "def f(",
    ":",
]
answers = st.one_of(
    st.text(max_size=300),
    st.lists(st.sampled_from(PIECES), max_size=40).map("".join),
    st.builds(
        lambda good, cut, noise: good[:cut] + noise + good[cut:],
        st.sampled_from(sorted(GOOD.values())),
        st.integers(0, 400),
        st.lists(st.sampled_from(PIECES), max_size=6).map("".join),
    ),
)


@pytest.mark.parametrize("stage", sorted(PARSERS))
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(answer=answers)
def test_parsers_never_crash(stage: str, answer: str) -> None:
    try:
        PARSERS[stage](answer)
    except AnswerError as exc:
        assert str(exc).strip()
