"""Leaner conversations (issue #14, item 2): each request carries what the model needs once.

The patch request shows the plan once: a demonstrated kind the plan still holds is named,
not repeated, and an applied proposal is summarised by its actions (the plan shows it).
Images that fit a vision model's low-detail thumbnail go at low detail, which loses nothing.
The code request carries the target's views and how its lids and drawers move.
"""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from nesycr.reasoning.llm import standin
from nesycr.reasoning.llm.prompts import COMMON, load_prompt
from nesycr.reasoning.llm.request import image_detail, user_message
from nesycr.reasoning.llm.settings import LLMSettings
from nesycr.reasoning.llm.stages import KINDS_LABEL, UNCHANGED_STATE, code_values, patch_values
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.reasoning.protocol import APPLIED, Image, PatchAttempt
from nesycr.symbolic.patch import Patch
from nesycr.symbolic.text import format_operator, format_operators, format_state
from tests.reasoning.llm_testkit import PROCEDURE, code_request, patch_request, png_of_size, reasoner_for


def test_a_demonstrated_kind_the_plan_holds_unchanged_is_named_not_repeated() -> None:
    values = patch_values(patch_request())
    assert values["demonstration"] == "\n".join(op.name for op in PROCEDURE), "names alone, one a line"
    changed = replace(PROCEDURE[1], preconditions=PROCEDURE[1].preconditions[:1])
    request = patch_request(remaining=(changed, *PROCEDURE[2:]))
    kinds = patch_values(request)["demonstration"].split("\n\n")
    assert kinds[0] == PROCEDURE[0].name and kinds[1] == format_operator(PROCEDURE[1]), "the plan's block differs"
    assert kinds[2] == "\n".join(op.name for op in PROCEDURE[2:])


def test_a_name_is_shortened_only_when_every_block_of_that_name_in_the_plan_is_the_demonstrated_one() -> None:
    changed = replace(PROCEDURE[0], preconditions=())
    request = patch_request(executed=(changed,), failing=PROCEDURE[0], remaining=PROCEDURE[1:])
    assert patch_values(request)["demonstration"].split("\n\n")[0] == format_operator(PROCEDURE[0])


def test_the_standin_reads_the_named_kinds_back_from_the_plan() -> None:
    text = f"{KINDS_LABEL}\n{patch_values(patch_request())['demonstration']}"
    plan = (*patch_request().executed, PROCEDURE[0], *PROCEDURE[1:])
    assert standin._kinds(standin.section(text, KINDS_LABEL), plan) == PROCEDURE
    with pytest.raises(standin.StandInError, match="named alone"):
        standin._kinds("NoSuchAction", plan)


def test_the_state_is_printed_once_when_no_action_has_run_and_the_standin_reads_it_back() -> None:
    initial = patch_request().state
    values = patch_values(patch_request(states=(initial,)))
    assert values["state"] == UNCHANGED_STATE and values["initial_state"] == format_state(initial)
    user = load_prompt("propose_patch").render("user", {**values, "history": ""})
    answer = standin._patch(OfflineReasoner(), user, as_json=True)
    assert json.loads(answer)["replace"], "the stand-in saw the stacked cube in the failing state"
    after_one = patch_request(executed=PROCEDURE[:1], failing=PROCEDURE[1], remaining=PROCEDURE[2:])
    assert patch_values(replace(after_one, states=(initial, initial)))["state"] == format_state(initial)


def test_applied_proposals_are_summarised_and_only_the_last_refused_one_is_shown_in_full() -> None:
    blocks = format_operators(PROCEDURE)
    extra = "\n\n" + format_operators(PROCEDURE[:2])
    many = Patch(search=blocks, replace=blocks + extra, rationale="")
    one = Patch(search=format_operator(PROCEDURE[0]), replace="", rationale="")
    history = (
        PatchAttempt(many, f"{APPLIED}; now fails at action 4 (GraspRedCube)"),
        PatchAttempt(one, "rejected: the SEARCH blocks are not in the plan"),
        PatchAttempt(one, "rejected: the SEARCH blocks are not in the plan again"),
    )
    text = patch_values(patch_request(history=history))["history"]
    names = [op.name for op in PROCEDURE]
    assert (
        f"1. replaced {', '.join(names)} with {len(names) + 2} actions ({names[0]} ... {names[1]}) -> applied" in text
    )
    assert f"2. replaced {names[0]} with nothing -> rejected" in text
    assert text.count("- Preconditions:") == 1, "only the last, refused proposal in full"
    assert "3. SEARCH:\n" + format_operator(PROCEDURE[0]) + "\nREPLACE:\nNone" in text


def test_images_that_fit_the_low_detail_thumbnail_go_at_low_detail_and_cost_its_tokens() -> None:
    assert image_detail(png_of_size(384, 384)) == "low" and image_detail(png_of_size(512, 300)) == "low"
    assert image_detail(png_of_size(513, 100)) == "high" and image_detail(b"not a png") == "high"
    message = user_message("look", (Image("top", png_of_size(384, 384)), Image("wide", png_of_size(1024, 1024))))
    details = [part["image_url"]["detail"] for part in message["content"] if part["type"] == "image_url"]
    assert details == ["low", "high"]
    body = {"model": "standin", "messages": [message]}
    assert standin.request_tokens(body) == 4 + standin.estimate_tokens("look top wide") + 85 + (85 + 4 * 170)


def test_the_code_request_shows_the_target_s_views_and_how_its_lids_and_drawers_move() -> None:
    scene = "- hinge_lid: a lid on a hinge through [0.7, 0.1, 0.6] along [0.0, 1.0, 0.0]"
    request = replace(code_request(), images=(Image("target top", png_of_size(384, 384)),), scene=scene)
    llm = reasoner_for(LLMSettings(model=standin.STANDIN_MODEL, output_mode="text"))
    values = code_values(request, llm.prompts[COMMON])
    assert values["scene"] == f"\nHow the lids and drawers of this scene move (the API does not say):\n{scene}\n"
    assert code_values(code_request(), llm.prompts[COMMON])["scene"] == ""
    llm.write_code(request)
    (record,) = llm.records()
    assert scene in record.prompt and "target top\n[image]" in record.prompt


def test_a_text_only_model_gets_no_views_rendered(monkeypatch: pytest.MonkeyPatch) -> None:
    assert reasoner_for(LLMSettings(model="standin")).reads_images
    monkeypatch.setenv("NESYCR_LLM_IMAGES", "0")
    settings = LLMSettings.from_options(model="standin")
    assert not settings.images and not reasoner_for(settings).reads_images


def test_a_label_request_shows_the_steps_around_it_not_the_whole_demonstration() -> None:
    from nesycr.reasoning.llm.prompts import PromptBook
    from nesycr.reasoning.llm.stages import transition_values
    from tests.reasoning.llm_testkit import AFTER, BEFORE, transition_request

    states = (BEFORE, AFTER) * 10 + (BEFORE,)  # 20 steps
    request = transition_request(index=10, before=BEFORE, after=AFTER, demonstration=states)
    forms = PromptBook()[COMMON]
    shown = transition_values(request, forms, window=3)["demonstration"]
    assert "What steps 7 to 13 of the demonstration's 20 changed, for context:" in shown
    assert [line.split(":")[0] for line in shown.splitlines() if line.startswith("Step ")] == [
        f"Step {i}" for i in range(7, 14)
    ]
    assert transition_values(request, forms, window=0)["demonstration"].count("\nStep ") == 20
    edge = transition_values(transition_request(index=1, demonstration=states), forms, window=3)["demonstration"]
    assert "steps 1 to 4 of the demonstration's 20" in edge
    assert LLMSettings().label_window == 0, "the whole demonstration unless a window is asked for"


def test_the_standin_rebuilds_the_shown_steps_states_from_a_window() -> None:
    from nesycr.reasoning.llm.stages import demonstration_changes
    from tests.reasoning.llm_testkit import AFTER, BEFORE

    states = (BEFORE, AFTER) * 10 + (BEFORE,)
    text = demonstration_changes(states, 10, 3)
    assert standin._demonstration(text, 10, states[9]) == states[6:14]
    assert standin._demonstration(demonstration_changes(states), 10, states[9]) == states
