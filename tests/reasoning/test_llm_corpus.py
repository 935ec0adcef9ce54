"""A corpus of malformed and adversarial answers, through every stage parser and the re-ask loop.

Each bad answer is served first by a local fake model, then a good one. The reasoner must
not crash, must send the exact problem back on the re-ask, and must end with the good
answer. A model that never answers well ends in a recorded failure with a clear message.
Tolerated variants (fences, bold, numbering, full-width brackets, ...) parse first time.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import pytest
from pytest_httpserver import HTTPServer

from nesycr.errors import AnswerError
from nesycr.reasoning.llm.reasoner import LLMReasoner
from tests.reasoning.llm_fake_server import FakeVLM, text_of
from tests.reasoning.llm_testkit import (
    GOOD,
    code_request,
    goal_request,
    observation_request,
    patch_request,
    reasoner_for,
    settings_for,
    transition_request,
)

CALLS: dict[str, Callable[[LLMReasoner], Any]] = {
    "label_transition": lambda r: r.label_transition(transition_request()),
    "translate_observation": lambda r: r.translate_observation(observation_request(reference_state=None)),
    "propose_goal": lambda r: r.propose_goal(goal_request()),
    "propose_patch": lambda r: r.propose_patch(patch_request()),
    "write_code": lambda r: r.write_code(code_request()),
}

APPROACH = (
    "ApproachRedCube\n- Preconditions:\n\t(GripperOpen)\n\t(not (OnTopOf blue_cube red_cube))\n- Effects:\n"
    "\t(GripperSurrounding red_cube)"
)
CLEAR = "ClearBlue\n- Preconditions:\n\t(OnTopOf blue_cube red_cube)\n- Effects:\n\t(OnTopOf blue_cube floor)"


def label(
    pre: str = "- (GripperSurrounding red_cube)", eff: str = "- (GripperHolding red_cube)", name: str = "GraspRedCube"
) -> str:
    return f"Rationale:\nGrasp.\nAction:\n- {name}\nPreconditions:\n{pre}\nEffects:\n{eff}\n"


def patch(
    search: str = APPROACH,
    replace: str = CLEAR + "\n\n" + APPROACH,
    *,
    open_: str = "<<<<<<< SEARCH",
    mid: str = "=======",
    close: str = ">>>>>>> REPLACE",
) -> str:
    return f"Rationale: clear first.\n\n{open_}\n{search}\n{mid}\n{replace}\n{close}\n"


def state(*atoms: str) -> str:
    return "Rationale:\nSeen.\nState:\n" + "\n".join(f"- {a}" for a in atoms) + "\n"


ENORMOUS = "Rationale:\n" + "the robot moved " * 20_000

# (stage, bad answer, a fragment the re-ask must quote)
CORPUS: list[tuple[str, str, str]] = [
    # ---- label_transition
    ("label_transition", "", "empty"),
    ("label_transition", "   \n\t\n", "empty"),
    ("label_transition", "I think the robot grasped the red cube.", "no 'Preconditions:' section"),
    ("label_transition", "Action:\n- GraspRedCube\nPreconditions:\n- (GripperOpen)\n", "no 'Effects:' section"),
    ("label_transition", "Action:\n- GraspRedCube\nEffects:\n- (GripperHolding red_cube)\n", "no 'Preconditions:'"),
    ("label_transition", label(eff="- (Grasped red_cube)"), "unknown predicate 'Grasped'"),
    ("label_transition", label(eff="- (GripperHolding green_cube)"), "unknown object 'green_cube'"),
    ("label_transition", label(pre="- (OnTopOf red_cube)"), "takes 2 argument(s), got 1"),
    ("label_transition", label(pre="- (GripperOpen red_cube)"), "takes 0 argument(s), got 1"),
    ("label_transition", label(pre="- GripperOpen"), "write it in parentheses, (GripperOpen)"),
    ("label_transition", label(pre="- (GripperSurrounding red_cube"), "never closed"),
    ("label_transition", label(eff="- None"), "effects are empty"),
    ("label_transition", label(eff="- (forall (?x - thing) (not (OnTopOf ?x red_cube)))"), "forall"),
    ("label_transition", label(eff="- (GripperHolding ?x)"), "not bound by a forall"),
    ("label_transition", label(pre="- (forall (?x - cube) (not (OnTopOf ?x red_cube)))"), "type 'cube'"),
    ("label_transition", label(name="The robot, having approached, grasps it!"), "is not a name"),
    ("label_transition", label() + "Effects:\n- (GripperClosed)\n", "appears twice"),
    ("label_transition", '{"action": "GraspRedCube", "preconditions": [}', "not valid JSON"),
    ("label_transition", '{"rationale": "x", "action": "GraspRedCube", "preconditions": []}', "field effects"),
    ("label_transition", '{"action": "G", "preconditions": [], "effects": "(GripperClosed)"}', "field effects"),
    ("label_transition", ENORMOUS, "over the limit"),
    ("label_transition", label(pre="- None\n- (GripperOpen)"), "'None' is only allowed as the whole list"),
    ("label_transition", label(pre="- (gripperopen)"), "did you mean GripperOpen"),
    ("label_transition", label(eff="- (GripperHolding Red_Cube)"), "did you mean red_cube"),
    ("label_transition", label(eff="- (GripperHolding rød_cube)"), "rød_cube"),
    ("label_transition", label(pre="- (and (GripperOpen) (GripperSurrounding red_cube))"), "(and ...) on its own line"),
    ("label_transition", label(pre="- (or (GripperOpen) (GripperClosed))"), "'or' is not supported"),
    ("label_transition", label(pre="- The gripper must be open (GripperOpen)"), "unexpected text"),
    ("label_transition", "[1, 2, 3]", "no 'Preconditions:' section"),
    ("label_transition", '{"answer": 42}', "field action"),
    (
        "label_transition",
        "The robot grasped the cube.\n- Preconditions:\n\t(GripperOpen)\n- Effects:\n\t(GripperClosed)",
        "no 'Action:' section",
    ),
    ("label_transition", "<think>It is a grasp.</think>", "empty"),
    # ---- translate_observation
    ("translate_observation", "", "empty"),
    ("translate_observation", "The scene shows a blue cube on a red cube.", "no 'State:' section"),
    ("translate_observation", state("(not (GripperClosed))"), "negated"),
    ("translate_observation", state("(forall (?x - thing) (OnTopOf ?x floor))"), "forall"),
    ("translate_observation", state("(Red red_cube)"), "unknown predicate 'Red'"),
    ("translate_observation", state("(OnTopOf purple_cube floor)"), "unknown object 'purple_cube'"),
    ("translate_observation", state("(OnTopOf blue_cube red_cube floor)"), "takes 2 argument(s), got 3"),
    ("translate_observation", '{"atoms": "(GripperOpen)"}', "field atoms"),
    ("translate_observation", "State:\n", "lists no atoms"),
    ("translate_observation", state("(OnTopOf ?x floor)"), "not bound by a forall"),
    # ---- propose_goal
    ("propose_goal", "The goal seems fine to me.", "no 'Goal:' section"),
    ("propose_goal", "Goal:\n", "empty"),
    ("propose_goal", "Goal:\n- (InsideOf red_cube shoe_box)", "unknown object 'shoe_box'"),
    ("propose_goal", '{"keep_default": false, "goal": []}', "goal is empty"),
    ("propose_goal", "Goal:\n- (forall (?x - thing) (InsideOf ?x toy_box))", "forall"),
    ("propose_goal", "Goal:\n- None", "'None'"),
    # ---- propose_patch
    ("propose_patch", "Move the blue cube first, then approach the red cube.", "no '<<<<<<< SEARCH' line"),
    ("propose_patch", patch(open_="<<<<<<< FIND"), "is not a patch marker"),
    ("propose_patch", patch(open_="<< SEARCH"), "is not a patch marker"),
    ("propose_patch", patch(mid=""), "no '=======' line"),
    ("propose_patch", patch(close=""), "no '>>>>>>> REPLACE' line"),
    (
        "propose_patch",
        f">>>>>>> REPLACE\n{APPROACH}\n=======\n{CLEAR}\n<<<<<<< SEARCH\n",
        "out of order",
    ),
    ("propose_patch", patch() + "\n" + patch(), "2 SEARCH/REPLACE patches"),
    ("propose_patch", patch(replace=CLEAR + "\n...\n"), "elides text"),
    ("propose_patch", patch(search=CLEAR), "'ClearBlue', which is not in the procedure"),
    ("propose_patch", patch(search=APPROACH.replace("\t(GripperOpen)\n", "")), "differs from the procedure's"),
    ("propose_patch", patch(search=""), "SEARCH side is empty"),
    (
        "propose_patch",
        patch(replace=CLEAR.replace("(OnTopOf blue_cube floor)", "(Lifted blue_cube)")),
        "unknown predicate 'Lifted'",
    ),
    ("propose_patch", patch(replace=CLEAR.replace("floor)", "shelf)")), "unknown object 'shelf'"),
    (
        "propose_patch",
        patch(replace="ClearBlue\n- Preconditions:\n\t(OnTopOf blue_cube red_cube)\n"),
        "no '- Effects:' section",
    ),
    ("propose_patch", patch(replace=APPROACH), "changes nothing"),
    (
        "propose_patch",
        patch(
            search=APPROACH + "\n\nMoveRedCubeOverToyBox\n- Preconditions:\n\t(GripperHolding red_cube)\n- Effects:\n"
            "\t(OverOf red_cube toy_box)\n\t(not (OnTopOf red_cube floor))"
        ),
        "not consecutive",
    ),
    ("propose_patch", "--- a/plan\n+++ b/plan\n-ApproachRedCube\n+ClearBlue\n", "no '<<<<<<< SEARCH' line"),
    ("propose_patch", json.dumps({"rationale": "x", "search": APPROACH}), "field replace"),
    ("propose_patch", patch(replace=CLEAR.replace("ClearBlue", "Clear Blue Cube!")), "an action name is one word"),
    # ---- write_code
    ("write_code", "", "empty"),
    ("write_code", "```python\nmove_gripper_to('red_cube'\n```", "not valid Python"),
    ("write_code", "First approach the cube, then close the gripper.", "no ```python block was found"),
    ("write_code", "```python\nclose_gripper()\n```\n```python\nopen_gripper()\n```", "2 python blocks"),
    ("write_code", "```python\nclose_gripper()\n", "never closed"),
    ("write_code", "```python\n" + "x = 1\n" * 50_000 + "```", "over the limit"),
    ("write_code", json.dumps({"rationale": "", "code": "def f(:\n  pass"}), "not valid Python"),
    ("write_code", "```python\n\n```", "program is empty"),
    ("write_code", "```bash\nls\n```\n```text\nhi\n```", "none is marked python"),
    ("write_code", "```python\nimport numpy as np\nclose_gripper()\n```", "imports numpy at line 1"),
]




def test_the_corpus_is_large_and_covers_every_stage() -> None:
    assert len(CORPUS) >= 50
    assert {stage for stage, _, _ in CORPUS} == set(CALLS)


@pytest.mark.parametrize(("stage", "bad", "fragment"), CORPUS, ids=[f"{s}-{i}" for i, (s, _, _) in enumerate(CORPUS)])
def test_a_bad_answer_is_reasked_with_the_exact_problem(
    server: HTTPServer, fake: FakeVLM, stage: str, bad: str, fragment: str
) -> None:
    fake.queue(bad, GOOD[stage])
    reasoner = reasoner_for(settings_for(server, max_reasks=1))
    CALLS[stage](reasoner)
    assert len(fake.bodies) == 2
    reask = fake.bodies[1]["messages"]
    assert reask[-2]["role"] == "assistant"
    problem = text_of(reask[-1])
    assert fragment in problem, problem
    assert problem.startswith("That answer could not be used:")
    usage = reasoner.usage()[stage]
    assert (usage.calls, usage.reasks, usage.failures) == (2, 1, 0)
    assert reasoner.records()[0].problem and not reasoner.records()[1].problem


@pytest.mark.parametrize("stage", sorted(CALLS))
def test_a_model_that_never_answers_well_is_a_recorded_failure(server: HTTPServer, fake: FakeVLM, stage: str) -> None:
    bad = next(b for s, b, _ in CORPUS if s == stage and b.strip())
    fake.queue(bad, bad, bad)
    reasoner = reasoner_for(settings_for(server, max_reasks=2))
    with pytest.raises(AnswerError, match=rf"stage {stage}: no usable answer in 3 tries .*the last problem: "):
        CALLS[stage](reasoner)
    usage = reasoner.usage()[stage]
    assert (usage.calls, usage.reasks, usage.failures) == (3, 2, 1)


TOLERATED: list[tuple[str, str]] = [
    ("label_transition", "```\n" + GOOD["label_transition"] + "```"),
    (
        "label_transition",
        GOOD["label_transition"].replace("Action:", "### **Action:**").replace("Effects:", "**Effects**"),
    ),
    ("label_transition", GOOD["label_transition"].replace("(", "（").replace(")", "）")),
    ("label_transition", GOOD["label_transition"].replace("(Gripper", "(\u200bGripper").replace("\n", "\r\n")),
    ("label_transition", GOOD["label_transition"].replace("- (", "1. (").replace("- Grasp", "Grasp")),
    (
        "label_transition",
        "Rationale: it grasps.\nAction: grasp red cube\nPreconditions: (GripperOpen), (GripperSurrounding red_cube)\n"
        "Effects:\n* (GripperHolding red_cube)\n",
    ),
    (
        "label_transition",
        "Here is my answer.\n\nGraspRedCube\n- Preconditions:\n\t(GripperOpen)\n- Effects:\n"
        "\t(GripperHolding red_cube)\n",
    ),
    (
        "label_transition",
        'Sure!\n```json\n{"rationale": "r", "action": "GraspRedCube", "preconditions": ["None"], '
        '"effects": ["(GripperHolding red_cube)"]}\n```',
    ),
    (
        "label_transition",
        "<think>\nAction:\n- Wrong\nPreconditions:\n- (Nonsense)\n</think>\n" + GOOD["label_transition"],
    ),
    ("label_transition", "Reasoning: first.\n" + GOOD["label_transition"]),
    (
        "label_transition",
        'Using {curly} words first.\n```json\n{"action": "GraspRedCube", "preconditions": [], '
        '"effects": ["(GripperClosed)"]}\n```\nDone {really}.',
    ),
    ("translate_observation", GOOD["translate_observation"].replace("- (", "• (")),
    ("translate_observation", json.dumps({"atoms": ["(GripperOpen)", "(OnTopOf red_cube floor)"]})),
    ("propose_goal", "Goal: keep the default."),
    ("propose_goal", json.dumps({"keep_default": True, "goal": []})),
    (
        "propose_patch",
        "```diff\n" + patch(open_="<<<<<<<< SEARCH", mid="=====", close=">>>>>> REPLACE") + "```\nThat is all.",
    ),
    ("propose_patch", patch(open_="<<<<<<< search", close=">>>>>>> replace")),
    (
        "propose_patch",
        patch(
            search=APPROACH.replace(
                "\t(GripperOpen)\n\t(not (OnTopOf blue_cube red_cube))",
                "  - (not (OnTopOf blue_cube red_cube))\n  - (GripperOpen)",
            )
        ),
    ),
    ("propose_patch", json.dumps({"rationale": "clear first", "patch": patch()})),
    ("propose_patch", patch(replace="")),
    ("write_code", "close_gripper()\nopen_gripper()\n"),
    ("write_code", "Here you go:\n```py\nclose_gripper()\n```\nIt closes the gripper."),
]


@pytest.mark.parametrize(("stage", "answer"), TOLERATED, ids=[f"{s}-{i}" for i, (s, _) in enumerate(TOLERATED)])
def test_decorated_answers_parse_first_time(server: HTTPServer, fake: FakeVLM, stage: str, answer: str) -> None:
    fake.queue(answer)
    reasoner = reasoner_for(settings_for(server, max_reasks=0))
    CALLS[stage](reasoner)
    assert reasoner.usage()[stage].reasks == 0


def test_a_reordered_search_side_carries_the_procedures_own_text(server: HTTPServer, fake: FakeVLM) -> None:
    reordered = APPROACH.replace(
        "\t(GripperOpen)\n\t(not (OnTopOf blue_cube red_cube))", "\t(not (OnTopOf blue_cube red_cube))\n\t(GripperOpen)"
    )
    fake.queue(patch(search=reordered))
    result = reasoner_for(settings_for(server, max_reasks=0)).propose_patch(patch_request())
    assert result.search == APPROACH


def test_an_answer_cut_off_at_the_token_limit_says_so(server: HTTPServer, fake: FakeVLM) -> None:
    from tests.reasoning.llm_fake_server import completion

    fake.queue(
        lambda body, request: completion("Rationale:\nThe robot", finish_reason="length"), GOOD["label_transition"]
    )
    reasoner = reasoner_for(settings_for(server, max_reasks=1))
    reasoner.label_transition(transition_request())
    assert "cut off at the output token limit" in text_of(fake.bodies[1]["messages"][-1])
