"""Labelling several demonstration steps in one request (`label_batch`), as the world model uses it.

A batch must give the world model the very operators that one request a step gives, in fewer
requests; a re-ask with the symbolic check's verdict is one step's; an answer whose labels are
shifted, doubled or missing is refused as a whole, and a later step that does not read is asked
again in its turn.
"""

from __future__ import annotations

from typing import Any

import pytest

from nesycr.errors import AnswerError
from nesycr.methods.world_model import build_world_model
from nesycr.reasoning.llm import stages
from nesycr.reasoning.llm.parsing import parse_transitions
from nesycr.reasoning.llm.vocabulary import Vocabulary
from nesycr.reasoning.protocol import Image
from nesycr.symbolic.atoms import State
from nesycr.symbolic.predicates import DEFAULT_PREDICATES
from tests.reasoning.llm_fake_server import FakeVLM, stage_of, text_of
from tests.reasoning.llm_testkit import (
    PNG,
    S0,
    S1,
    S2,
    S3,
    S4,
    reasoner_for,
    running_server,
    settings_for,
    transition_request,
)

OBJECTS = ("floor", "toy_box", "red_cube")
INSTRUCTION = "Put the cube blocks into the box."
DEMO = (S0, S1, S2, S3, S4)

APPROACH = """Rationale:
The fingers came round the red cube.
Action:
- ApproachRedCube
Preconditions:
- (GripperOpen)
Effects:
- (GripperSurrounding red_cube)
"""
GRASP = """Rationale:
The fingers closed on the red cube.
Action:
- GraspRedCubeInBatch
Preconditions:
- (GripperSurrounding red_cube)
Effects:
- (GripperHolding red_cube)
- (GripperClosed)
- (not (GripperOpen))
- (not (GripperSurrounding red_cube))
"""
WRONG_APPROACH = APPROACH.replace("- (GripperSurrounding red_cube)", "- (GripperClosed)")


def label_bodies(fake: FakeVLM) -> list[dict[str, Any]]:
    return [body for body in fake.bodies if stage_of(body) == "label_transition"]


def first_user(body: dict[str, Any]) -> str:
    return text_of(next(m for m in body["messages"] if m["role"] == "user"))


def last_user(body: dict[str, Any]) -> str:
    return text_of([m for m in body["messages"] if m["role"] == "user"][-1])


def learn(fake: FakeVLM, server: Any, states: tuple[State, ...], **settings: Any) -> Any:
    fake.install(server)
    reasoner = reasoner_for(settings_for(server, **settings))
    return build_world_model(states, OBJECTS, INSTRUCTION, reasoner)


@pytest.mark.parametrize("mode", ["text", "json_object"])
def test_a_batch_labels_the_demonstration_in_one_request_with_the_operators_of_one_request_a_step(
    mode: str,
) -> None:
    models, requests = {}, {}
    for batch in (1, 8):
        with running_server() as server:
            fake = FakeVLM()
            models[batch] = learn(fake, server, DEMO, output_mode=mode, label_batch=batch)
            requests[batch] = label_bodies(fake)
    assert models[8].operators == models[1].operators
    assert [op.name for op in models[8].operators][:2] == ["ApproachRedCube", "GraspRedCube"]
    assert len(requests[1]) == 4 and len(requests[8]) == 1


def test_the_batch_request_shows_each_step_once_with_the_state_before_it() -> None:
    with running_server() as server:
        fake = FakeVLM()
        learn(fake, server, DEMO, label_batch=3)
    first, second = (first_user(body) for body in label_bodies(fake))
    assert "Label steps 1 to 3 of the demonstration" in first
    for step in (1, 2, 3):
        assert f"Step {step}, state before it:" in first and f"What step {step} changed:" in first
    assert "Step 4, state before it:" not in first and "State after step 3:" in first
    assert "State before the action:" not in first
    assert first.count("What each step of the whole demonstration changed") == 1
    # the last step is a batch of one: the single-step request
    assert "Step 4 of the demonstration" in second and "State before the action:" in second
    system = text_of(fake.bodies[0]["messages"][0])
    assert 'Open each with its own line "Step N:"' in system


def test_a_label_the_symbolic_check_refuses_is_asked_again_alone_and_the_batchs_other_labels_stand() -> None:
    with running_server() as server:
        fake = FakeVLM().queue("Step 1:\n" + WRONG_APPROACH + "Step 2:\n" + GRASP)
        model = learn(fake, server, (S0, S1, S2))
    _, again = label_bodies(fake)
    assert "Step 1 of the demonstration" in first_user(again) and "Label steps" not in first_user(again)
    assert "GripperClosed" in first_user(again)  # the verdict names the wrong effect
    assert [op.name for op in model.operators] == ["ApproachRedCube", "GraspRedCubeInBatch"]
    assert [attempt.verdict == "verified" for attempt in model.trace] == [False, True, True]


def test_a_later_step_that_does_not_read_is_asked_again_in_its_turn() -> None:
    with running_server() as server:
        fake = FakeVLM().queue("Step 1:\n" + APPROACH + "Step 2:\nI am not sure what happened here.\n")
        model = learn(fake, server, (S0, S1, S2))
    _, again = label_bodies(fake)
    assert "Step 2 of the demonstration" in first_user(again)
    assert [op.name for op in model.operators] == ["ApproachRedCube", "GraspRedCube"]


def test_shifted_labels_are_refused_whole_and_the_model_is_told_why() -> None:
    with running_server() as server:
        fake = FakeVLM().queue("Step 2:\n" + APPROACH + "Step 3:\n" + GRASP)
        model = learn(fake, server, (S0, S1, S2))
    reask = label_bodies(fake)[1]
    assert "step 3 was not asked about" in last_user(reask)
    assert [op.name for op in model.operators] == ["ApproachRedCube", "GraspRedCube"]


VOCABULARY = Vocabulary.of(DEFAULT_PREDICATES, OBJECTS)


@pytest.mark.parametrize(
    ("answer", "problem"),
    [
        (APPROACH, "no 'Step N:' line"),
        ("Step 1:\n" + APPROACH + "Step 1:\n" + GRASP, "step 1 is labelled twice"),
        ("Step 1:\n" + APPROACH, "no label for step 2"),
        ("## Step 2\n" + APPROACH + "## Step 3\n" + GRASP, "step 3 was not asked about"),
    ],
)
def test_an_answer_of_the_wrong_shape_names_what_is_wrong(answer: str, problem: str) -> None:
    with pytest.raises(AnswerError, match=problem):
        parse_transitions(answer, VOCABULARY, (1, 2))


def test_a_json_answer_for_several_steps_reads_as_the_text_one() -> None:
    text_labels, _ = parse_transitions("**Step 1:**\n" + APPROACH + "Step 2.\n" + GRASP, VOCABULARY, (1, 2))
    json_answer = (
        '{"rationale": "two steps", "steps": ['
        '{"step": 1, "rationale": "r", "action": "ApproachRedCube", "preconditions": ["(GripperOpen)"],'
        ' "effects": ["(GripperSurrounding red_cube)"]},'
        '{"step": 2, "rationale": "r", "action": "None", "preconditions": [], "effects": []}]}'
    )
    json_labels, problems = parse_transitions(json_answer, VOCABULARY, (1, 2))
    assert not problems
    assert json_labels[1] == text_labels[1]
    assert type(json_labels[2]).__name__ == "NoAction"


def test_a_re_ask_or_a_step_out_of_its_demonstration_is_a_batch_of_one() -> None:
    request = transition_request(index=1, before=S0, after=S1, demonstration=DEMO)
    assert stages.label_steps(request, 8) == (1, 2, 3, 4)
    assert stages.label_steps(request, 2) == (1, 2)
    assert stages.label_steps(request, 1) == (1,)
    reasked = transition_request(index=1, before=S0, after=S1, demonstration=DEMO, feedback="x")
    assert stages.label_steps(reasked, 8) == (1,)
    assert stages.label_steps(transition_request(index=1, before=S1, after=S2, demonstration=DEMO), 8) == (1,)


def test_batch_views_are_the_states_around_the_steps_captioned_with_them() -> None:
    views = tuple((Image(f"top view, keyframe {k}", PNG + bytes([k])),) for k in range(len(DEMO)))
    request = transition_request(index=2, before=S1, after=S2, demonstration=DEMO, views=views)
    images = stages.batch_images(request, (2, 3))
    assert [image.caption for image in images] == [
        "before step 2 (top view, keyframe 1 of the recording)",
        "after step 2, before step 3 (top view, keyframe 2 of the recording)",
        "after step 3 (top view, keyframe 3 of the recording)",
    ]
    assert [image.png[-1] for image in images] == [1, 2, 3]
    assert stages.batch_images(transition_request(index=2, before=S1, after=S2, demonstration=DEMO), (2, 3)) == ()


def test_the_json_form_of_a_batch_names_each_steps_fields() -> None:
    with running_server() as server:
        fake = FakeVLM()
        learn(fake, server, (S0, S1, S2), output_mode="json_object")
    system = text_of(label_bodies(fake)[0]["messages"][0])
    assert '- "steps": One label per step asked about' in system
    for name in ("step", "action", "preconditions", "effects"):
        assert f'  - "{name}": ' in system


def test_a_batch_that_cannot_be_used_ends_batching_and_the_step_is_asked_alone() -> None:
    """A batch may fail for what batching itself brings (an answer cut off, too many images):
    asking the next steps in batches again would pay the failure at every step."""
    with running_server() as server:
        fake = FakeVLM().queue(*["I cannot tell."] * 3)
        model = learn(fake, server, DEMO, max_reasks=2)
    asked = [first_user(body) for body in label_bodies(fake)]
    assert ["Label steps 1 to 4" in text for text in asked] == [True] * 3 + [False] * 4
    assert all(f"Step {k} of the demonstration" in text for k, text in zip(range(1, 5), asked[3:], strict=True))
    assert [op.name for op in model.operators][:2] == ["ApproachRedCube", "GraspRedCube"]
