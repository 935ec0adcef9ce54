"""The stand-in model: the offline reasoner answering through the VLM path's whole round trip.

Each stage is asked through the openai SDK and the stand-in's HTTP transport, and must come
back as what the offline reasoner answers the same request directly: the rendered prompt
then carries everything the offline reasoner reads, and the VLM path's parsers take the
answer. A code writer's refusal travels back as an `OperatorRefused` either way.
"""

from __future__ import annotations

import json

import pytest
from pytest_httpserver import HTTPServer

from nesycr.errors import AnswerError, ConfigError, OperatorRefused, ReasonerError
from nesycr.reasoning.llm import LLMReasoner, standin
from nesycr.reasoning.llm.parsing import CodeRefusal, parse_code
from nesycr.reasoning.llm.settings import LLMSettings
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.reasoning.protocol import CodeRequest
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.text import parse_literal
from tests.reasoning.llm_fake_server import FakeVLM
from tests.reasoning.llm_testkit import (
    code_request,
    goal_request,
    patch_request,
    png_of_size,
    reasoner_for,
    transition_request,
)

MODES = ["text", "json_schema"]


def standin_reasoner(mode: str) -> LLMReasoner:
    return reasoner_for(LLMSettings(model=standin.STANDIN_MODEL, output_mode=mode))


@pytest.mark.parametrize("mode", MODES)
def test_every_stage_through_the_standin_equals_the_offline_reasoners_answer(mode: str) -> None:
    llm, offline = standin_reasoner(mode), OfflineReasoner()
    assert llm.label_transition(transition_request()) == offline.label_transition(transition_request())
    assert llm.propose_goal(goal_request()) == offline.propose_goal(goal_request())
    via_llm, direct = llm.propose_patch(patch_request()), offline.propose_patch(patch_request())
    assert (via_llm.search, via_llm.replace) == (direct.search, direct.replace)
    assert llm.write_code(code_request()).strip() == offline.write_code(code_request()).strip()


def test_the_standin_counts_tokens_from_the_rendered_prompt() -> None:
    llm = standin_reasoner("text")
    llm.label_transition(transition_request())
    usage = llm.usage()["label_transition"]
    assert usage.calls == 1
    assert 300 < usage.input_tokens < 20_000 and 10 < usage.output_tokens < 500


def test_token_estimates_follow_word_pieces_and_image_tiles() -> None:
    assert standin.estimate_tokens("GraspRedCube") == 3
    assert standin.estimate_tokens("(OnTopOf a b)") == 6
    assert standin.estimate_tokens("") == 0

    assert standin.image_tokens(png_of_size(512, 512)) == 85 + 170
    assert standin.image_tokens(png_of_size(1024, 1024)) == 85 + 4 * 170
    assert standin.image_tokens(png_of_size(4096, 2048)) == 85 + 6 * 170
    assert standin.image_tokens(b"not a png") == 85


def test_a_request_of_a_stage_the_standin_does_not_answer_is_refused_naming_the_stage() -> None:
    body = {
        "model": "standin",
        "messages": [{"role": "system", "content": "You rank plans."}, {"role": "user", "content": "x"}],
    }
    with pytest.raises(standin.StandInError, match="NeSyCR's stages only"):
        standin.completion_body(body)
    reply = standin.http_client().post(standin.STANDIN_URL + "/chat/completions", content=json.dumps(body))
    assert reply.status_code == 400 and "You rank plans" in reply.json()["error"]["message"]


def test_a_prompt_missing_a_section_the_standin_reads_is_its_error_not_a_wrong_answer() -> None:
    text = (
        "Step 2 of the demonstration.\nInstruction: x\nObjects in the scene: a\nState before the action:\n- (Broken\n"
    )
    with pytest.raises(standin.StandInError, match="cannot read"):
        standin._label(OfflineReasoner(), text, False)
    with pytest.raises(standin.StandInError, match="'State after the action:'"):
        standin.section(text, "State after the action:")


def test_the_standin_takes_no_base_url() -> None:
    with pytest.raises(ConfigError, match="in-process stand-in"):
        LLMSettings.from_options({}, model="standin", base_url="http://127.0.0.1:1/v1")
    assert LLMSettings.from_options({}, model="standin").resolve_api_key({}) == "standin"


# ---------------------------------------------------------------- refusals of the code writer


def test_a_refusal_is_read_from_text_and_from_json() -> None:
    assert parse_code("Cannot realise step 2: the apple rolled by itself.", steps=3) == CodeRefusal(
        2, "the apple rolled by itself."
    )
    as_json = json.dumps({"rationale": "", "code": "", "cannot_realise": "step 3: no suction"})
    assert parse_code(as_json, steps=3) == CodeRefusal(3, "no suction")
    assert parse_code(json.dumps({"rationale": "", "code": "x = 1", "cannot_realise": ""}), steps=3) == "x = 1\n"


def test_a_refusal_of_a_step_outside_the_procedure_is_a_bad_answer() -> None:
    with pytest.raises(AnswerError, match="numbered 1 to 3"):
        parse_code("Cannot realise step 9: no.", steps=3)
    with pytest.raises(AnswerError, match="must read 'Cannot realise step N: why'"):
        parse_code(json.dumps({"rationale": "", "code": "", "cannot_realise": "the third"}), steps=3)


def test_a_program_that_mentions_refusal_in_a_comment_is_still_a_program() -> None:
    program = "```python\n# Cannot realise step 1: only a joke\nclose_gripper()\n```"
    assert parse_code(program, steps=2) == "# Cannot realise step 1: only a joke\nclose_gripper()\n"


@pytest.mark.parametrize("mode", MODES)
def test_a_refused_step_reaches_the_world_model_as_operator_refused(mode: str) -> None:
    request = code_request()
    settled = Operator("AppleSettles", effects=(parse_literal("(OnTopOf apple floor)"),))
    request = CodeRequest(
        request.instruction, request.objects, request.embodiment, (*request.procedure, settled), request.api_reference
    )
    with pytest.raises(OperatorRefused) as refused:
        standin_reasoner(mode).write_code(request)
    assert refused.value.operator == "AppleSettles"
    assert refused.value.effects == ("(OnTopOf apple floor)",)
    assert f"step {len(request.procedure)}" in str(refused.value)


def test_a_standin_that_cannot_answer_fails_the_stage_as_the_offline_reasoner_would() -> None:
    request = transition_request(after=transition_request().before)
    with pytest.raises(ReasonerError, match="changes no atom"):
        OfflineReasoner().label_transition(request)
    with pytest.raises(AnswerError, match=r"stage label_transition: no usable answer in 3 tries"):
        standin_reasoner("text").label_transition(request)


def test_a_step_that_is_no_robot_action_is_read_from_text_and_from_json() -> None:
    from nesycr.reasoning.llm.parsing import NoAction, Vocabulary, parse_transition
    from nesycr.symbolic.predicates import DEFAULT_PREDICATES

    vocabulary = Vocabulary.of(DEFAULT_PREDICATES, ("floor", "apple"))
    text = "Rationale:\nThe apple rolled on its own.\nAction:\n- None\n"
    assert parse_transition(text, vocabulary) == NoAction("The apple rolled on its own.")
    fields = {"rationale": "It settled.", "action": "None", "preconditions": [], "effects": []}
    assert parse_transition(json.dumps(fields), vocabulary) == NoAction("It settled.")


def test_the_vlm_labeller_s_none_reaches_the_world_model_as_no_robot_action(server: HTTPServer, fake: FakeVLM) -> None:
    from nesycr.errors import NoRobotAction
    from tests.reasoning.llm_testkit import settings_for

    fake.queue("Rationale:\nThe lid swung when the arm brushed it.\nAction:\n- None\n")
    with pytest.raises(NoRobotAction, match="the arm brushed it"):
        reasoner_for(settings_for(server)).label_transition(transition_request())
    assert len(fake.bodies) == 1, "a None is an answer, not a reason to ask again"


def test_a_label_request_re_asked_with_feedback_is_still_read_whole() -> None:
    """The feedback follows the demonstration's change list; it is no step of it (a crash once)."""
    from tests.reasoning.llm_testkit import AFTER, BEFORE

    request = transition_request(
        index=1, demonstration=(BEFORE, AFTER), feedback="the previous answer could not be used: no effects"
    )
    assert standin_reasoner("text").label_transition(request) == OfflineReasoner().label_transition(request)
