"""Every stage of the VLM reasoner against a local server playing a competent model."""

from __future__ import annotations

import json

import pytest
from pytest_httpserver import HTTPServer

from nesycr.reasoning.llm import LLMReasoner, make_llm_reasoner
from nesycr.reasoning.protocol import Reasoner
from nesycr.symbolic.execution import execute
from nesycr.symbolic.text import format_operators, parse_operators
from tests.reasoning.llm_fake_server import FakeVLM, stage_of, text_of
from tests.reasoning.llm_testkit import (
    AFTER,
    BEFORE,
    GOOD,
    PROCEDURE,
    STACKED,
    code_request,
    goal_request,
    observation_request,
    patch_request,
    reasoner_for,
    settings_for,
    transition_request,
)

MODES = ["text", "json_schema", "json_object"]




@pytest.mark.parametrize("mode", MODES)
def test_label_transition_yields_an_operator_that_verifies(server: HTTPServer, fake: FakeVLM, mode: str) -> None:
    reasoner = reasoner_for(settings_for(server, output_mode=mode))
    op = reasoner.label_transition(transition_request())
    successor, violated = execute(BEFORE, op)
    assert violated == ()
    assert successor == AFTER
    body = fake.bodies[0]
    assert stage_of(body) == "label_transition"
    assert (body.get("response_format") or {"type": "text"})["type"] == mode
    user = body["messages"][1]["content"]
    images = [part for part in user if part["type"] == "image_url"]
    assert len(images) == 2 and images[0]["image_url"]["url"].startswith("data:image/png;base64,")
    assert "(+) (GripperHolding red_cube)" in text_of(body["messages"][1])
    assert body["reasoning_effort"] == "low"


def test_reasoner_satisfies_the_protocol_and_the_factory_reads_options(server: HTTPServer, fake: FakeVLM) -> None:
    reasoner = make_llm_reasoner(model="m", base_url="http://127.0.0.1:9/v1", cache_dir=None)
    assert isinstance(reasoner, LLMReasoner)
    assert isinstance(reasoner, Reasoner)
    assert reasoner.settings.model == "m"


@pytest.mark.parametrize("mode", MODES)
def test_translate_target_state_shows_the_observer_state_when_asked(
    server: HTTPServer, fake: FakeVLM, mode: str
) -> None:
    reasoner = reasoner_for(settings_for(server, output_mode=mode, reference_states="show"))
    state = reasoner.translate_observation(observation_request())
    assert state == STACKED
    assert stage_of(fake.bodies[0]) == "translate_target"


def test_reference_state_is_used_without_a_call_by_default(server: HTTPServer, fake: FakeVLM) -> None:
    reasoner = reasoner_for(settings_for(server))
    assert reasoner.translate_observation(observation_request()) == STACKED
    assert fake.bodies == []
    assert reasoner.usage()["translate_observation"].calls == 0


def test_observation_without_reference_asks_the_images_only(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(GOOD["translate_observation"])
    reasoner = reasoner_for(settings_for(server, reference_states="ignore"))
    state = reasoner.translate_observation(observation_request(purpose="demonstration keyframe 3"))
    assert state == STACKED
    assert stage_of(fake.bodies[0]) == "translate_observation"
    assert "(OnTopOf blue_cube red_cube)" not in text_of(fake.bodies[0]["messages"][1])


@pytest.mark.parametrize("mode", MODES)
def test_propose_goal_keeps_the_default(server: HTTPServer, fake: FakeVLM, mode: str) -> None:
    assert reasoner_for(settings_for(server, output_mode=mode)).propose_goal(goal_request()) is None


def test_propose_goal_can_replace_the_default(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue("Rationale:\nBoth cubes.\nGoal:\n- (InsideOf red_cube toy_box)\n- (InsideOf blue_cube toy_box)")
    goal = reasoner_for(settings_for(server)).propose_goal(goal_request())
    assert goal is not None and [str(g) for g in goal] == [
        "(InsideOf red_cube toy_box)",
        "(InsideOf blue_cube toy_box)",
    ]


@pytest.mark.parametrize("mode", MODES)
def test_propose_patch_returns_a_patch_over_the_procedure(server: HTTPServer, fake: FakeVLM, mode: str) -> None:
    fake.queue(GOOD["propose_patch"] if mode == "text" else json.dumps(_patch_json()))
    patch = reasoner_for(settings_for(server, output_mode=mode)).propose_patch(patch_request())
    assert patch.search == format_operators(PROCEDURE[:1])
    replaced = parse_operators(patch.replace)
    assert [op.name for op in replaced] == ["ClearBlueCubeOffRedCube", "ApproachRedCube"]
    assert "missing prerequisite" in patch.rationale
    prompt = text_of(fake.bodies[0]["messages"][1])
    assert "(not (OnTopOf blue_cube red_cube))" in prompt and "two-finger gripper" in prompt


def _patch_json() -> dict[str, str]:
    text = GOOD["propose_patch"]
    search = text.split("<<<<<<< SEARCH\n")[1].split("\n=======")[0]
    replace = text.split("=======\n")[1].split("\n>>>>>>> REPLACE")[0]
    return {"rationale": "A missing prerequisite.", "search": search, "replace": replace}


def test_competent_fake_repairs_with_the_offline_search_from_the_prompt_alone(
    server: HTTPServer, fake: FakeVLM
) -> None:
    patch = reasoner_for(settings_for(server)).propose_patch(patch_request())
    assert stage_of(fake.bodies[0]) == "propose_patch"
    assert patch.search.startswith("ApproachRedCube")
    assert parse_operators(patch.replace)[-1].name == "ApproachRedCube"


@pytest.mark.parametrize("mode", MODES)
def test_write_code_returns_python_and_uses_the_code_effort(server: HTTPServer, fake: FakeVLM, mode: str) -> None:
    fake.queue(GOOD["write_code"] if mode == "text" else json.dumps({"rationale": "", "code": "close_gripper()"}))
    code = reasoner_for(settings_for(server, output_mode=mode)).write_code(code_request())
    assert "close_gripper()" in code
    assert fake.bodies[0]["reasoning_effort"] == "medium"
    assert "move_gripper_to(obj_name" in text_of(fake.bodies[0]["messages"][1])


def test_usage_counts_calls_and_tokens_per_stage(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(GOOD["label_transition"], GOOD["write_code"])
    reasoner = reasoner_for(settings_for(server))
    reasoner.label_transition(transition_request())
    reasoner.write_code(code_request())
    usage = reasoner.usage()
    assert usage["label_transition"].calls == 1 and usage["write_code"].calls == 1
    assert usage["label_transition"].input_tokens == 100 and usage["label_transition"].output_tokens == 20
    assert usage["label_transition"].seconds > 0
    assert usage["propose_patch"].calls == 0
    assert [r.stage for r in reasoner.records()] == ["label_transition", "write_code"]


def test_each_record_keeps_the_prompt_as_sent_and_the_answer_for_the_episode_page(
    server: HTTPServer, fake: FakeVLM
) -> None:
    fake.queue(GOOD["label_transition"])
    reasoner = reasoner_for(settings_for(server))
    reasoner.label_transition(transition_request())
    record = reasoner.records()[0]
    sent = fake.bodies[0]["messages"]
    assert record.prompt.startswith("[system]\n") and "\n\n[user]\n" in record.prompt
    assert text_of(sent[1]).splitlines()[0] in record.prompt
    assert record.answer == GOOD["label_transition"]


def test_images_can_be_switched_off_for_text_only_models(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(GOOD["label_transition"])
    reasoner_for(settings_for(server, images=False)).label_transition(transition_request())
    assert isinstance(fake.bodies[0]["messages"][1]["content"], str)


def test_temperature_and_token_limit_are_passed_through(server: HTTPServer, fake: FakeVLM) -> None:
    fake.queue(GOOD["label_transition"])
    settings = settings_for(server, temperature=0.2, max_output_tokens=900, reasoning_effort=None)
    reasoner_for(settings).label_transition(transition_request())
    body = fake.bodies[0]
    assert body["temperature"] == 0.2 and body["max_completion_tokens"] == 900
    assert "reasoning_effort" not in body
