"""What a careful model asked about the prompts (issue #14, item 1), each point checked in the rendered text."""

from __future__ import annotations

import pytest

from nesycr.reasoning.llm.prompts import COMMON
from nesycr.reasoning.llm.reasoner import LLMReasoner
from nesycr.reasoning.llm.schemas import Answer, CodeAnswer, GoalAnswer, PatchAnswer, StateAnswer, TransitionAnswer
from nesycr.reasoning.llm.settings import LLMSettings, OutputMode
from nesycr.reasoning.llm.stages import code_values, patch_values
from tests.reasoning.llm_testkit import code_request, patch_request


@pytest.fixture(scope="module")
def reasoner() -> LLMReasoner:
    return LLMReasoner(LLMSettings(model="careful", base_url="http://127.0.0.1:9/v1"))


def system(reasoner: LLMReasoner, prompt: str, model: type[Answer], mode: OutputMode = OutputMode.TEXT) -> str:
    return " ".join(reasoner._system(prompt, model, mode).split())


@pytest.mark.parametrize(
    ("prompt", "model"),
    [("label_transition", TransitionAnswer), ("propose_patch", PatchAnswer), ("write_code", CodeAnswer)],
)
def test_the_forall_type_thing_is_defined_where_it_is_used(
    reasoner: LLMReasoner, prompt: str, model: type[Answer]
) -> None:
    """The label stage writes foralls; the patch and code stages read them in the plan they are shown."""
    text = system(reasoner, prompt, model)
    assert "(forall (?" in text and "`thing` is the type of every object in the scene" in text


def test_a_deleted_atom_is_not_made_a_precondition_by_the_effect_rule(reasoner: LLMReasoner) -> None:
    text = system(reasoner, "label_transition", TransitionAnswer)
    assert "should be true before it" not in text
    assert "That alone does not make the atom a precondition" in text


def test_the_patch_prompt_allows_the_tool_s_counterparts_and_several_cases_at_once(reasoner: LLMReasoner) -> None:
    text = system(reasoner, "propose_patch", PatchAnswer)
    assert "are the kind of actions the plan or the demonstration already contains" not in text
    assert "their counterparts for the robot's actual tool" in text
    assert "More than one case can apply at once" in text and "in one patch over consecutive blocks" in text
    assert "Fix the first failure only. Change as little as possible." not in text


def test_the_patch_prompt_says_redundancy_is_read_from_the_state_and_names_may_change(reasoner: LLMReasoner) -> None:
    text = system(reasoner, "propose_patch", PatchAnswer)
    assert "compare its effects with the state when it fails" in text
    assert "may keep its name or take a new one" in text


def test_the_patch_prompt_says_how_far_a_search_may_run_and_which_copy_it_replaces(reasoner: LLMReasoner) -> None:
    text = system(reasoner, "propose_patch", PatchAnswer)
    assert "a SEARCH may run across them" in text and "the occurrence nearest the failing action" in text
    values = patch_values(patch_request())
    assert {"executed", "failing", "remaining"} <= set(values)


def test_the_goal_prompt_allows_a_demonstration_that_only_partly_succeeded(reasoner: LLMReasoner) -> None:
    assert "may have succeeded only in part" in system(reasoner, "propose_goal", GoalAnswer)


def test_the_code_prompt_lets_one_action_take_several_calls(reasoner: LLMReasoner) -> None:
    text = system(reasoner, "write_code", CodeAnswer)
    assert "Add no step the procedure" not in text
    assert "One procedure action may take several function calls" in text
    assert code_values(code_request(), reasoner.prompts[COMMON])["procedure"].startswith("1. ApproachRedCube")


@pytest.mark.parametrize("mode", [OutputMode.JSON_SCHEMA, OutputMode.JSON_OBJECT])
def test_only_answers_made_of_literals_are_told_how_to_write_a_literal(reasoner: LLMReasoner, mode: OutputMode) -> None:
    note = "Every literal is one string"
    assert note not in system(reasoner, "write_code", CodeAnswer, mode), "the code prompt ends with the code's form"
    assert note not in system(reasoner, "propose_patch", PatchAnswer, mode)
    for prompt, model in (("label_transition", TransitionAnswer), ("translate_target", StateAnswer)):
        assert note in system(reasoner, prompt, model, mode)


def test_a_step_s_images_are_captioned_with_the_step_not_only_the_recording_s_keyframe() -> None:
    from nesycr.methods.world_model import build_world_model
    from nesycr.reasoning.offline import OfflineReasoner
    from nesycr.reasoning.protocol import Image, TransitionRequest
    from nesycr.symbolic.operators import Operator
    from nesycr.symbolic.predicates import DEFAULT_PREDICATES
    from tests.methods.tabletop_demos import pick_place_demo

    seen: list[TransitionRequest] = []

    class Looking(OfflineReasoner):
        def label_transition(self, request: TransitionRequest) -> Operator:
            seen.append(request)
            return super().label_transition(request)

    demo = pick_place_demo()
    images = [(Image(f"keyframe {i} top", b"png"),) for i in range(len(demo.states))]
    build_world_model(demo.states, demo.objects, "do the task", Looking(), DEFAULT_PREDICATES, images=images)
    captions = [tuple(image.caption for image in request.images) for request in seen]
    assert captions and all(len(c) == 2 for c in captions)
    for request, (before, after) in zip(seen, captions, strict=True):
        assert before.startswith(f"step {request.index}, before the action (keyframe ")
        assert after.startswith(f"step {request.index}, after the action (keyframe ")
    text = LLMReasoner(LLMSettings(model="careful", base_url="http://127.0.0.1:9/v1"))._system(
        "label_transition", TransitionAnswer, OutputMode.TEXT
    )
    assert "a keyframe number in a caption need not match the step number" in text


def test_the_code_prompt_says_the_demonstration_s_descriptions_may_be_stale(reasoner: LLMReasoner) -> None:
    text = system(reasoner, "write_code", CodeAnswer)
    assert "may not fit this scene" in text and "these say what holds here" in text


def test_the_label_prompt_lets_a_step_be_no_robot_action(reasoner: LLMReasoner) -> None:
    for mode in (OutputMode.TEXT, OutputMode.JSON_SCHEMA):
        text = system(reasoner, "label_transition", TransitionAnswer, mode)
        assert "Some steps are no action of the robot's" in text and "give None as the action" in text
    assert 'write "- None" under Action' in system(reasoner, "label_transition", TransitionAnswer)


def test_open_and_closed_name_the_lid_or_drawer_not_the_container() -> None:
    """The paper's "Container ?x is fully open" read as if (Open hinge_body) were meant, while the
    observer says (Open hinge_lid) and (InsideOf apple hinge_body)."""
    from nesycr.symbolic.predicates import DEFAULT_PREDICATES

    glossary = DEFAULT_PREDICATES.glossary()
    assert "(Open ?x): ?x, the lid or drawer of a container, is fully open." in glossary
    assert "Container ?x" not in glossary


@pytest.mark.parametrize("mode", [OutputMode.JSON_SCHEMA, OutputMode.JSON_OBJECT])
def test_the_literal_form_points_at_the_predicate_list(reasoner: LLMReasoner, mode: OutputMode) -> None:
    """The system message ends with the answer's form; the predicates come after it, in the request."""
    text = system(reasoner, "propose_goal", GoalAnswer, mode)
    assert "form used above" not in text
    assert "the parenthesised form of the predicate list" in text and '"(not (GripperOpen))"' in text
