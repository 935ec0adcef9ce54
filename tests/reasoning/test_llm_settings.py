"""Settings from options and the environment, and the prompt files every stage loads."""

from __future__ import annotations

from pathlib import Path

import pytest

from nesycr.errors import ConfigError, ReasonerError
from nesycr.reasoning.llm import stages
from nesycr.reasoning.llm.prompts import COMMON, PLACEHOLDER, PromptBook, available_prompts, load_prompt, parse_template
from nesycr.reasoning.llm.schemas import TransitionAnswer, strict_schema
from nesycr.reasoning.llm.settings import CacheMode, LLMSettings, OutputMode
from nesycr.reasoning.registry import make_reasoner
from tests.reasoning.llm_testkit import (
    code_request,
    goal_request,
    observation_request,
    patch_request,
    transition_request,
)


def test_options_win_over_the_environment_which_wins_over_defaults() -> None:
    env = {"NESYCR_LLM_MODEL": "env-model", "OPENAI_BASE_URL": "http://env:1/v1", "NESYCR_LLM_TIMEOUT": "12"}
    settings = LLMSettings.from_options(env, model="flag-model", base_url=None)
    assert settings.model == "flag-model"
    assert settings.base_url == "http://env:1/v1"
    assert settings.timeout_s == 12.0
    assert LLMSettings.from_options({}).model == "gpt-5"
    assert LLMSettings.from_options(
        {"NESYCR_LLM_BASE_URL": "http://a/v1", "OPENAI_BASE_URL": "http://b/v1"}
    ).base_url == ("http://a/v1")


def test_bad_settings_are_config_errors_that_name_the_field() -> None:
    with pytest.raises(ConfigError, match=r"timeout_s"):
        LLMSettings.from_options({}, timeout_s=-1)
    with pytest.raises(ConfigError, match=r"needs a cache folder"):
        LLMSettings.from_options({}, cache_mode="replay")
    with pytest.raises(ConfigError, match=r"output_mode"):
        LLMSettings.from_options({}, output_mode="xml")
    with pytest.raises(ConfigError, match=r"unknown_option|Extra inputs"):
        LLMSettings.from_options({}, unknown_option=1)


def test_cache_mode_defaults_follow_the_folder(tmp_path: Path) -> None:
    assert LLMSettings().effective_cache_mode is CacheMode.OFF
    assert LLMSettings(cache_dir=tmp_path).effective_cache_mode is CacheMode.READ_WRITE
    assert LLMSettings(cache_dir=tmp_path, cache_mode="off").effective_cache_mode is CacheMode.OFF


def test_output_modes_weaken_in_order() -> None:
    assert OutputMode.JSON_SCHEMA.weaker() is OutputMode.JSON_OBJECT
    assert OutputMode.JSON_OBJECT.weaker() is OutputMode.TEXT
    assert OutputMode.TEXT.weaker() is None
    assert LLMSettings().first_output_mode is OutputMode.JSON_SCHEMA
    assert LLMSettings().effort_for("write_code") == "medium" and LLMSettings().effort_for("propose_patch") == "low"


def test_the_registry_builds_the_llm_reasoner() -> None:
    reasoner = make_reasoner("llm", model="x", base_url="http://127.0.0.1:9/v1")
    assert reasoner.name == "llm"


def test_every_stage_has_a_prompt_file_with_its_sections() -> None:
    names = set(available_prompts())
    stage_files = {
        "label_transition",
        "translate_observation",
        "translate_target",
        "propose_goal",
        "propose_patch",
        "write_code",
    }
    assert stage_files | {COMMON} <= names
    for name in stage_files:
        template = load_prompt(name)
        assert {"system", "user", "text answer"} <= set(template.sections), name
    assert {"json answer", "reask", "feedback"} <= set(load_prompt(COMMON).sections)


def test_every_placeholder_is_filled_by_its_stage() -> None:
    book = PromptBook()
    forms = book[COMMON]
    rendered = {
        "label_transition": stages.transition_values(transition_request(feedback="effects do not match"), forms),
        "translate_target": stages.observation_values(observation_request(), forms, show_reference=True),
        "translate_observation": stages.observation_values(observation_request(context="a kitchen"), forms, False),
        "propose_goal": stages.goal_values(goal_request()),
        "propose_patch": stages.patch_values(patch_request()),
        "write_code": stages.code_values(code_request(), forms),
    }
    for name, values in rendered.items():
        text = book[name].render("user", values)
        assert not PLACEHOLDER.search(text), name
        assert "{{" not in text
    assert "effects do not match" in book["label_transition"].render("user", rendered["label_transition"])


def test_the_demonstration_context_of_a_label_can_be_left_out() -> None:
    from tests.reasoning.llm_testkit import AFTER, BEFORE

    forms = PromptBook()[COMMON]
    request = transition_request(demonstration=(BEFORE, AFTER, BEFORE))
    shown = stages.transition_values(request, forms)["demonstration"]
    assert "Step 1: (+) (GripperClosed); (+) (GripperHolding red_cube); (-) (GripperOpen)" in shown
    assert "Step 2:" in shown
    assert stages.transition_values(request, forms, context=False)["demonstration"] == ""


def test_a_missing_value_or_section_is_an_error() -> None:
    template = parse_template("t", "<!-- system -->\nHello {{name}}\n<!-- user -->\nx")
    assert template.render("system", {"name": "you"}) == "Hello you"
    with pytest.raises(ReasonerError, match=r"no value for name"):
        template.render("system", {})
    with pytest.raises(ReasonerError, match=r"no '<!-- text answer -->' section"):
        template.section("text answer")
    with pytest.raises(ReasonerError, match=r"no sections"):
        parse_template("t", "just text")
    with pytest.raises(ReasonerError, match=r"no prompt file nonexistent.md"):
        load_prompt("nonexistent")


def test_the_strict_schema_requires_every_field() -> None:
    schema = strict_schema(TransitionAnswer)
    assert schema["additionalProperties"] is False
    assert set(schema["required"]) == {"rationale", "action", "preconditions", "effects"}
    assert schema["properties"]["effects"]["type"] == "array"


def test_patch_values_describe_a_plan_that_only_misses_its_goal() -> None:
    values = stages.patch_values(patch_request(executed=(), failing=None))
    assert values["failing"].startswith("None: every action can be executed")
