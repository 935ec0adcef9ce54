"""LLM-DM's VLM stages (supplementary B.5, figure 17, Table 9): the domain and problem written by the model.

The model recommends actions from a description of the demonstrated task, proposes the
predicates they need beyond NeSyCR's, and writes each action in PDDL; it then writes the
target's problem from its views and state. Fast Downward searches it; when it finds no
plan, the model repairs the whole domain from the planner's words, within the cell's
budget. The plan, translated into words, is the specification the code writer receives.

Every PDDL text the model writes is read by the symbolic tool's own PDDL reader before it
is used, so a malformed action, problem or domain is sent back to the model with the
reader's message, and never reaches the planner.
"""

from __future__ import annotations

import re
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import partial

from nesycr.errors import AnswerError, PlanningError
from nesycr.methods import fast_downward
from nesycr.methods.adaptation import AdaptationStep
from nesycr.methods.baselines.common import VLMBaseline, describe_domain, objects_text, state_text
from nesycr.methods.baselines.reading import dashed_items, fenced_text, numbered_steps
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification
from nesycr.reasoning.llm.answer_text import Line, clean, list_items, sections
from nesycr.symbolic.atoms import check_name, condition_literals
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.pddl_model import Domain, Problem
from nesycr.symbolic.pddl_plan import ground_plan
from nesycr.symbolic.pddl_read import read_domain, read_problem
from nesycr.symbolic.pddl_write import write_domain, write_problem
from nesycr.symbolic.predicates import PredicateSet

DOMAIN_NAME = "demonstrated"
REQUIREMENTS = "(:requirements :strips :negative-preconditions)"
DECLARATION = re.compile(r"^\((?P<name>[A-Za-z][A-Za-z0-9_-]*)(?P<params>(?:\s+\?[A-Za-z][A-Za-z0-9_-]*)*)\s*\)")
ACTION_HEADERS = {
    "name": ("action name",),
    "parameters": ("parameter", "params"),
    "preconditions": ("precondition",),
    "effects": ("effect",),
}
PROBLEM_HEADERS = {
    "objects": ("object",),
    "init": ("initial state", "init"),
    "goal": ("goal state", "goal"),
}


@dataclass(frozen=True)
class ActionIdea:
    """One recommended action, before it is written in PDDL."""

    name: str
    description: str


def read_action_ideas(answer: str) -> tuple[ActionIdea, ...]:
    ideas: list[ActionIdea] = []
    for number, step in enumerate(numbered_steps(answer), start=1):
        name, colon, description = step.partition(":")
        name = name.strip().strip("*`")
        if not colon or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name):
            raise AnswerError(f"action {number} ({step[:80]!r}) is not 'CamelCaseName: what it does'")
        if any(i.name.lower() == name.lower() for i in ideas):
            raise AnswerError(f"action name {name} is given twice; give each action once")
        ideas.append(ActionIdea(name, description.strip()))
    return tuple(ideas)


def read_predicate_proposals(answer: str, existing: PredicateSet) -> tuple[tuple[str, str], ...]:
    """(declaration, meaning) pairs; an empty tuple for '- None'."""
    items = dashed_items(answer)
    if len(items) == 1 and items[0].strip().lower().rstrip(".") in {"none", "(none)"}:
        return ()
    out: list[tuple[str, str]] = []
    named: set[str] = set()
    for number, item in enumerate(items, start=1):
        match = DECLARATION.match(item.strip().strip("`"))
        if match is None:
            raise AnswerError(f"predicate {number} ({item[:80]!r}) is not '(Name ?x ?y): meaning'")
        name = match.group("name")
        if name in existing or name in named:
            raise AnswerError(f"predicate {name} already exists; propose only predicates that are missing")
        named.add(name)
        declaration = f"({name}{match.group('params')})"
        out.append((declaration, item[match.end() :].lstrip(" :-").strip()))
    return tuple(out)


def predicate_lines(base: PredicateSet, proposed: Sequence[tuple[str, str]]) -> str:
    """Every predicate with its meaning, NeSyCR's first, for the prompts."""
    lines = [f"{p.signature}: {p.definition}" for p in base]
    return "\n".join([*lines, *(f"{d}: {m}" for d, m in proposed)])


def domain_text(base: PredicateSet, proposed: Sequence[tuple[str, str]], actions: Sequence[str]) -> str:
    declarations = [p.signature for p in base] + [d for d, _ in proposed]
    body = "\n  ".join(declarations)
    return f"(define (domain {DOMAIN_NAME})\n  {REQUIREMENTS}\n  (:predicates\n  {body})\n" + "\n".join(actions) + "\n)"


def _section_text(lines: Sequence[Line]) -> str:
    """A section's text without its code fences."""
    return "\n".join(line.text for line in lines if not line.text.strip().startswith("```")).strip()


def read_action(answer: str, base: PredicateSet, proposed: Sequence[tuple[str, str]]) -> str:
    """The action as PDDL text, read back through the PDDL reader in a domain of the given predicates."""
    parts = sections(clean(answer), ACTION_HEADERS)
    missing = [name for name in ACTION_HEADERS if not parts.get(name)]
    if missing:
        raise AnswerError(
            f"the answer lacks the section(s) {', '.join(missing)}; give Name, Parameters, Preconditions and Effects"
        )
    names = list_items(parts["name"])
    name = (names[0].body if names else _section_text(parts["name"])).strip().strip("`*")
    check_name(name, "action name")
    parameters = []
    for item in list_items(parts["parameters"]):
        variable = item.body.split()[0].strip(",") if item.body.split() else ""
        if not variable.startswith("?"):
            raise AnswerError(f"parameter {item.body!r} is not a ?variable; write each as '1. ?obj'")
        parameters.append(variable)
    pre = _section_text(parts["preconditions"]) or "(and)"
    eff = _section_text(parts["effects"])
    if not eff:
        raise AnswerError("the Effects block is empty: an action must change something")
    action = f"  (:action {name}\n    :parameters ({' '.join(parameters)})\n    :precondition {pre}\n    :effect {eff})"
    read_domain(domain_text(base, proposed, [action]))
    return action


def read_problem_answer(answer: str, domain: Domain, objects: Sequence[str]) -> Problem:
    parts = sections(clean(answer), PROBLEM_HEADERS)
    missing = [name for name in PROBLEM_HEADERS if not parts.get(name)]
    if missing:
        raise AnswerError(
            f"the answer lacks the section(s) {', '.join(missing)}; give Objects, Initial state and Goal state"
        )
    blocks = {name: _section_text(parts[name]) for name in PROBLEM_HEADERS}
    text = (
        f"(define (problem target) (:domain {DOMAIN_NAME})\n  {REQUIREMENTS}\n  {blocks['objects']}\n"
        f"  {blocks['init']}\n  {blocks['goal']})"
    )
    problem = read_problem(text)
    known = set(objects)
    strangers = sorted({name for name, _ in problem.objects} - known)
    if strangers:
        raise AnswerError(f"objects {', '.join(strangers)} are not in the scene; use only: {', '.join(objects)}")
    for atom in problem.init:
        domain.predicates.check_atom(atom)
    for condition in problem.goal:
        for literal in condition_literals(condition):
            domain.predicates.check_atom(literal.atom)
    if not problem.goal:
        raise AnswerError("the goal is empty: say what must hold when the task is done")
    return problem


def read_refined_domain(answer: str) -> Domain:
    domain = read_domain(fenced_text(clean(answer), "refined domain"))
    if domain.name.lower() != DOMAIN_NAME:
        raise AnswerError(f"the refined domain is called {domain.name!r}; keep its name {DOMAIN_NAME!r}")
    return domain


def read_translation(answer: str, length: int) -> tuple[str, ...]:
    steps = numbered_steps(answer)
    if len(steps) != length:
        raise AnswerError(
            f"the plan has {length} actions but the translation {len(steps)} lines; give one line per action"
        )
    return steps


def specify_with_vlm(method: VLMBaseline, problem: TransferProblem, planner_time_s: float) -> TaskSpecification:
    base = method.predicates
    domain_description = describe_domain(method, problem)
    ideas = method.ask(
        "llm_dm_actions",
        read_action_ideas,
        domain=domain_description,
        instruction=problem.instruction,
        objects=objects_text(problem.demo_objects),
    )
    proposed = method.ask(
        "llm_dm_predicates",
        lambda text: read_predicate_proposals(text, base),
        predicates=base.glossary(),
        domain=domain_description,
        actions="\n".join(f"- {i.name}: {i.description}" for i in ideas),
    )
    glossary = predicate_lines(base, proposed)
    actions = [
        method.ask(
            "llm_dm_action",
            lambda text: read_action(text, base, proposed),
            action=f"{idea.name}: {idea.description}",
            predicates=glossary,
        )
        for idea in ideas
    ]
    domain = read_domain(domain_text(base, proposed, actions))
    task = method.ask(
        "llm_dm_problem",
        lambda text: read_problem_answer(text, domain, problem.target_objects),
        problem.target_images,
        domain=domain_description,
        predicates=glossary,
        instruction=problem.instruction,
        objects=objects_text(problem.target_objects),
        state=state_text(problem.target_state),
    )
    trace: list[AdaptationStep] = []
    planner_seconds = 0.0
    for refinement in range(problem.budget + 1):
        started = time.perf_counter()
        try:
            found = fast_downward.plan(domain, task, time_limit_s=planner_time_s)
        except PlanningError as exc:
            failure = str(exc)
            trace.append(AdaptationStep(refinement + 1, None, None, (), (), None, f"no plan: {failure}"))
            if refinement == problem.budget:
                break
            domain = method.ask(
                "llm_dm_refine",
                read_refined_domain,
                predicates=glossary,
                domain_pddl=write_domain(domain),
                problem_pddl=write_problem(task),
                failure=failure,
            )
            continue
        finally:
            planner_seconds += time.perf_counter() - started
        grounded = ground_plan(domain, task, found)
        words = method.ask(
            "llm_dm_translate",
            partial(read_translation, length=len(found)),
            plan="\n".join(str(step) for step in found),
        )
        procedure = tuple(
            Operator(op.name, op.preconditions, op.effects, description=text)
            for op, text in zip(grounded, words, strict=True)
        )
        spec = method.specification(problem, words, trace=tuple(trace), used=refinement)
        return replace(spec, procedure=procedure, planner_seconds=planner_seconds)
    raise PlanningError(f"llm_dm: no plan within {problem.budget} domain refinements; the last: {trace[-1].verdict}")
