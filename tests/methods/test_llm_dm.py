"""LLM-DM offline: the demonstration lifted into a domain, Fast Downward's plan, refinements on its failures."""

from __future__ import annotations

import importlib.util
from types import SimpleNamespace

import pytest

from nesycr.embodiment import Embodiment
from nesycr.errors import ConfigError, PlanningError, ReasonerError, SymbolicError
from nesycr.methods import fast_downward
from nesycr.methods.llm_dm import LLMDM
from nesycr.methods.registry import make_method
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.symbolic.atoms import Atom, Literal
from nesycr.symbolic.execution import Typing, rollout
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.pddl_model import GROUND_REQUIREMENTS, Problem, operator_domain
from nesycr.symbolic.pddl_read import read_domain, read_problem
from nesycr.symbolic.pddl_write import write_domain, write_problem
from nesycr.symbolic.predicates import DEFAULT_PREDICATES
from tests.methods.tabletop_demos import HINGE_FACTS, PICK, PICK_FACTS, hinge_demo, pick_place_demo, problem

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("up_fast_downward") is None, reason="Fast Downward (up-fast-downward) is not installed"
)


def _checked(p, spec):  # type: ignore[no-untyped-def]
    check = rollout(p.target_state, spec.procedure, spec.goal, Typing(objects=frozenset(p.target_objects)))
    assert spec.converged == check.success
    return spec


def test_the_demonstrated_task_is_planned_in_a_target_that_needs_no_change() -> None:
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube floor)"]
    p = problem(pick_place_demo(), target)
    spec = _checked(p, LLMDM().specify(p))
    assert spec.converged and spec.budget_used == 0 and not spec.trace
    assert spec.method == "llm_dm" and spec.planner_seconds > 0
    assert {Atom("InsideOf", (c, "toy_box")) for c in ("red_cube", "blue_cube")} <= set().union(
        *(op.add for op in spec.procedure)
    )


def test_an_obstacle_the_demonstration_never_met_is_planned_around_with_its_own_lifted_actions() -> None:
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"]
    p = problem(pick_place_demo(), target)
    spec = _checked(p, LLMDM().specify(p))
    assert spec.converged
    moved_blue = [i for i, op in enumerate(spec.procedure) if Atom("OnTopOf", ("blue_cube", "red_cube")) in op.delete]
    grasp_red = [i for i, op in enumerate(spec.procedure) if Atom("GripperHolding", ("red_cube",)) in op.add]
    assert moved_blue and grasp_red and moved_blue[0] < grasp_red[0]


def test_a_tool_swap_takes_a_refinement_that_names_fast_downwards_failure() -> None:
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube floor)"]
    p = problem(pick_place_demo(), target, embodiment=Embodiment.SUCTION)
    spec = _checked(p, LLMDM().specify(p))
    assert spec.converged and spec.budget_used >= 1
    assert spec.trace[0].verdict.startswith("no plan: Fast Downward: no plan")
    predicates = {lit.atom.predicate for op in spec.procedure for lit in op.effects}
    assert "VacuumAttached" in predicates and not {"GripperHolding", "GripperClosed"} & predicates


def test_no_plan_within_the_budget_is_a_planning_failure_with_the_planners_words() -> None:
    target = [*HINGE_FACTS, "(Closed hinge_lid)", "(OnTopOf apple floor)", "(OnTopOf orange floor)"]
    p = problem(hinge_demo(), target, embodiment=Embodiment.SUCTION, budget=0)
    with pytest.raises(PlanningError, match="no plan within 0 domain refinements; the last: Fast Downward"):
        LLMDM().specify(p)


def test_past_what_the_offline_reasoner_can_add_it_says_so() -> None:
    p = problem(pick_place_demo(), [*PICK_FACTS, "(OnTopOf red_cube floor)"])
    with pytest.raises(ReasonerError, match="no action left to add"):
        from nesycr.reasoning.protocol import DomainRequest

        OfflineReasoner().propose_domain(
            DomainRequest("i", p.target_objects, DEFAULT_PREDICATES, p.embodiment, (), p.target_state, (), 3)
        )


def test_a_ground_domain_is_pddl_that_reads_back_and_refuses_names_pddl_would_merge() -> None:
    grasp = Operator("Grasp", (Literal(Atom("GripperOpen", ())),), (Literal(Atom("GripperHolding", ("red_cube",))),))
    domain = operator_domain("d", (grasp,), PICK, DEFAULT_PREDICATES)
    task = Problem("t", "d", GROUND_REQUIREMENTS, (), frozenset({Atom("GripperOpen", ())}), grasp.effects)
    assert read_domain(write_domain(domain)).schemas == domain.schemas
    assert read_problem(write_problem(task)).init == task.init
    assert [str(s) for s in fast_downward.plan(domain, task)] == ["(grasp)"]
    with pytest.raises(SymbolicError, match="several actions are called grasp"):
        operator_domain("d", (grasp, Operator("GRASP", (), grasp.effects)), PICK, DEFAULT_PREDICATES)


def test_without_fast_downward_or_with_a_reasoner_that_cannot_model_domains_llm_dm_is_refused(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    mute = SimpleNamespace(name="mute", reads_images=False)  # neither proposes domains nor answers questions
    with pytest.raises(ConfigError, match="needs a reasoner that proposes planning domains; 'mute' does not"):
        make_method("llm_dm", reasoner=mute)
    monkeypatch.setattr(fast_downward.importlib.util, "find_spec", lambda name: None)
    with pytest.raises(ConfigError, match=r"pip install 'nesycr\[planner\]'"):
        make_method("llm_dm")
