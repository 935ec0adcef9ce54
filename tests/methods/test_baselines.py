"""The five VLM-only baselines and LLM-DM's VLM stages, against a local OpenAI-compatible server.

Each method runs on a hand-built pick-and-place transfer (a stacked cube in the target) with
a fake model that knows NeSyCR's adapted plan. The tests check what each stage's prompt
carries (the views, the states, the deployment scene, as supplementary B.5 and E say), that
the plan the method ends with is the one the model gave, and that a malformed answer at any
stage is re-asked and, when it never improves, fails the stage with a clear error.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from nesycr.errors import AnswerError, ConfigError
from nesycr.methods.nesycr import NeSyCR
from nesycr.methods.problem import TransferProblem
from nesycr.methods.registry import make_method
from nesycr.methods.specification import TaskSpecification
from nesycr.reasoning.llm.reasoner import LLMReasoner
from nesycr.reasoning.protocol import Image
from nesycr.reasoning.registry import make_reasoner
from tests.methods.baseline_fake import HAS_PLANNER, VLM_METHODS, BaselineVLM, vlm_methods
from tests.methods.tabletop_demos import PICK_FACTS, pick_place_demo, problem
from tests.reasoning.llm_testkit import PNG, reasoner_for, running_server, settings_for

STAGES = {
    "demo2code": ("demo2code_observation", "demo2code_actions"),
    "gpt4v_robotics": ("describe_domain", "gpt4v_plan"),
    "critic_v": ("critic_initial_plan", "critic_feedback", "critic_correction"),
    "morevqa": (
        "morevqa_events",
        "describe_domain",
        "morevqa_verify_api",
        "morevqa_grounding",
        "morevqa_verify",
        "morevqa_vqa_api",
        "morevqa_vqa",
        "morevqa_plan",
    ),
    "statler": ("describe_domain", "statler_plan"),
    "llm_dm": (
        "describe_domain",
        "llm_dm_actions",
        "llm_dm_predicates",
        "llm_dm_action",
        "llm_dm_problem",
        "llm_dm_translate",
    ),
}
VIEWS = ("top", "front", "back")


def stacked() -> TransferProblem:
    p = problem(pick_place_demo(), [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"])
    demo_images = tuple(tuple(Image(f"keyframe {i} {v}", PNG) for v in VIEWS) for i in range(len(p.demo_states)))
    target_images = tuple(Image(f"target {v}", PNG[::-1]) for v in VIEWS)
    return TransferProblem(**{**p.__dict__, "demo_images": demo_images, "target_images": target_images})


@pytest.fixture(scope="module")
def oracle() -> TaskSpecification:
    return NeSyCR().specify(stacked())


def fake_for(oracle: TaskSpecification, **options: set[str]) -> BaselineVLM:
    return BaselineVLM(oracle.procedure, oracle.demonstrated, oracle.goal, **options)


@pytest.fixture
def server() -> Iterator[object]:
    with running_server() as running:
        yield running


def run(method: str, fake: BaselineVLM, server: object) -> tuple[TaskSpecification, LLMReasoner]:
    server.clear()  # type: ignore[attr-defined]
    fake.install(server)  # type: ignore[arg-type]
    reasoner = reasoner_for(settings_for(server, max_reasks=1))  # type: ignore[arg-type]
    spec = make_method(method, reasoner=reasoner).specify(stacked())
    return spec, reasoner


@pytest.mark.parametrize("method", vlm_methods())
def test_each_baseline_ends_with_the_model_s_plan_and_counts_every_stage(
    method: str, oracle: TaskSpecification, server: object
) -> None:
    fake = fake_for(oracle)
    spec, reasoner = run(method, fake, server)
    assert spec.method == method and spec.procedure
    assert set(STAGES[method]) <= set(fake.stages())
    if method == "llm_dm":
        assert spec.converged and spec.planner_seconds > 0
        assert all(op.effects for op in spec.procedure), "LLM-DM's plan keeps the PDDL actions' effects"
    else:
        assert [op.description for op in spec.procedure] == [op.name for op in oracle.procedure]
        assert all(not op.preconditions and not op.effects for op in spec.procedure)
    usage = reasoner.usage()
    assert {stage for stage in STAGES[method]} <= {s for s, u in usage.items() if u.calls}
    assert sum(u.calls for u in usage.values()) == len(fake.bodies)


def test_prompts_carry_what_the_paper_gives_each_stage(oracle: TaskSpecification, server: object) -> None:
    target_line = "(OnTopOf blue_cube red_cube)"
    fake = fake_for(oracle)
    run("demo2code", fake, server)
    observations = fake.user_texts("demo2code_observation")
    assert len(observations) == len(set(stacked().demo_states))
    assert all(n == 3 for n in fake.images("demo2code_observation"))
    assert all("State at this timestep:" in t and target_line not in t for t in observations)
    (actions,) = fake.user_texts("demo2code_actions")
    assert target_line in actions and "Timestep 1:" in actions and "GripperOpen" in actions
    assert fake.images("demo2code_actions") == [3]

    fake = fake_for(oracle)
    run("gpt4v_robotics", fake, server)
    (domain,) = fake.user_texts("describe_domain")
    assert "Timestep 1:" in domain and fake.images("describe_domain")[0] >= 6
    (plan,) = fake.user_texts("gpt4v_plan")
    assert "State of the end effector:" in plan and target_line not in plan, "GPT4V sees the target only in its views"
    assert fake.images("gpt4v_plan") == [3]

    fake = fake_for(oracle)
    run("critic_v", fake, server)
    assert all(target_line in t for t in fake.user_texts("critic_feedback"))
    assert set(fake.images("critic_feedback")) == {3} and set(fake.images("critic_correction")) == {0}
    assert len(fake.user_texts("critic_feedback")) == 2, "one critique, one correction, then no issues"

    fake = fake_for(oracle)
    run("morevqa", fake, server)
    assert fake.images("morevqa_events") == [0] and set(fake.images("morevqa_grounding")) == {3}
    groundings = fake.user_texts("morevqa_grounding")
    assert len(groundings) == 2 and "The previous grounding would fail:" in groundings[1]
    assert target_line in fake.user_texts("morevqa_plan")[0]

    fake = fake_for(oracle)
    run("statler", fake, server)
    rounds = fake.user_texts("statler_plan")
    assert target_line in rounds[0] and "Actions planned so far:\nNone" in rounds[0]
    assert "Goal reached" not in rounds[-1] and len(rounds) == -(-len(oracle.procedure) // 4) + 1


@pytest.mark.skipif(not HAS_PLANNER, reason="no Fast Downward")
def test_llm_dm_problem_prompt_shows_the_target_and_its_views(oracle: TaskSpecification, server: object) -> None:
    fake = fake_for(oracle)
    spec, _ = run("llm_dm", fake, server)
    (prompt,) = fake.user_texts("llm_dm_problem")
    assert "(OnTopOf blue_cube red_cube)" in prompt and fake.images("llm_dm_problem") == [3]
    assert len(fake.user_texts("llm_dm_action")) == len({op.name for op in oracle.procedure})
    (translate,) = fake.user_texts("llm_dm_translate")
    plan = translate.split("Plan:\n", 1)[1].split("\n\n", 1)[0].splitlines()
    assert len(spec.procedure) == len(plan) and all(line.startswith("(") for line in plan)
    assert [op.description for op in spec.procedure] == [line.strip("()").split()[0] for line in plan]


def every_stage() -> list[object]:
    return [
        pytest.param(m, s, id=f"{m}-{s}", marks=pytest.mark.skipif(m == "llm_dm" and not HAS_PLANNER, reason="no FD"))
        for m in VLM_METHODS
        for s in dict.fromkeys(STAGES[m])
    ]


@pytest.mark.parametrize(("method", "stage"), every_stage())
def test_a_malformed_answer_at_any_stage_is_asked_again(
    method: str, stage: str, oracle: TaskSpecification, server: object
) -> None:
    spec, reasoner = run(method, fake_for(oracle, garble={stage}), server)
    assert spec.procedure
    assert reasoner.usage()[stage].reasks >= 1
    assert any(r.problem for r in reasoner.records() if r.stage == stage)


@pytest.mark.parametrize(("method", "stage"), every_stage())
def test_an_answer_that_never_reads_fails_the_stage_by_name(
    method: str, stage: str, oracle: TaskSpecification, server: object
) -> None:
    with pytest.raises(AnswerError, match=f"stage {stage}: no usable answer in 2 tries"):
        run(method, fake_for(oracle, broken={stage}), server)


@pytest.mark.parametrize("method", VLM_METHODS[:5])
def test_vlm_only_baselines_refuse_the_offline_reasoner_at_once(method: str) -> None:
    with pytest.raises(ConfigError, match="--reasoner llm"):
        make_method(method, reasoner=make_reasoner("offline"))


def test_llm_dm_reads_proposed_predicates_refusing_only_real_repeats() -> None:
    from nesycr.methods.baselines.llm_dm_vlm import read_predicate_proposals
    from nesycr.symbolic.predicates import DEFAULT_PREDICATES

    read = read_predicate_proposals("- (IsRedCube ?x): the red cube.\n- (Is ?x): a prefix of it.", DEFAULT_PREDICATES)
    assert [d for d, _ in read] == ["(IsRedCube ?x)", "(Is ?x)"]
    with pytest.raises(AnswerError, match="predicate Is already exists"):
        read_predicate_proposals("- (Is ?x): one.\n- (Is ?y): again.", DEFAULT_PREDICATES)
    with pytest.raises(AnswerError, match="predicate OnTopOf already exists"):
        read_predicate_proposals("- (OnTopOf ?a ?b): NeSyCR's own.", DEFAULT_PREDICATES)
    assert read_predicate_proposals("- None", DEFAULT_PREDICATES) == ()
