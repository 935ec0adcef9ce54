"""PDDL domains, problems and plans in and out through the `pddl` library."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from hypothesis import given, settings

from nesycr.errors import ParseError, SymbolicError
from nesycr.symbolic import (
    Atom,
    Forall,
    Literal,
    Operator,
    PlanStep,
    ground_plan,
    operator_to_pddl_action,
    parse_plan,
    read_domain,
    read_problem,
    rollout,
    write_domain,
    write_problem,
)
from nesycr.symbolic.text import parse_operators
from tests.symbolic.planning_tools import tools_or_skip, validate_with_val
from tests.symbolic.symbolic_strategies import operators

TIDY = """(define (domain tidy)
  (:requirements :strips :typing :negative-preconditions :universal-preconditions)
  (:types block - thing thing place)
  (:constants table - place)
  (:predicates (on ?a - block ?b - thing) (holding ?b - block) (handempty) (at ?b - block ?p - place))
  (:action pick
    :parameters (?b - block ?p - place)
    :precondition (and (handempty) (at ?b ?p) (forall (?o - block) (not (on ?o ?b))))
    :effect (and (holding ?b) (not (handempty)) (not (at ?b ?p))))
  (:action unstack
    :parameters (?b - block ?c - block ?p - place)
    :precondition (and (handempty) (on ?b ?c) (at ?b ?p))
    :effect (and (holding ?b) (not (handempty)) (not (on ?b ?c)) (not (at ?b ?p))))
  (:action put
    :parameters (?b - block)
    :precondition (and (holding ?b) (not (handempty)))
    :effect (and (handempty) (at ?b table) (not (holding ?b)))))
"""

TIDY_PROBLEM = """(define (problem two) (:domain tidy)
  (:objects a b - block shelf - place)
  (:init (handempty) (at a shelf) (at b shelf) (on b a))
  (:goal (and (at a table) (not (holding b)))))
"""


def ipc_domains() -> list[Path]:
    tools = tools_or_skip()
    return sorted(p / "domain.pddl" for p in tools.ipc.iterdir() if (p / "domain.pddl").exists())


def test_reads_types_constants_predicates_and_schemas() -> None:
    domain = read_domain(TIDY)
    assert domain.name == "tidy"
    assert ":negative-preconditions" in domain.requirements and ":typing" in domain.requirements
    assert dict(domain.types) == {"block": "thing", "thing": "object", "place": "object"}
    assert domain.constants == (("table", "place"),)
    assert [p.name for p in domain.predicates] == ["at", "handempty", "holding", "on"]
    assert domain.predicates["on"].arity == 2
    pick = domain.schema("PICK")
    assert [(p.name, p.type_name) for p in pick.parameters] == [("?b", "block"), ("?p", "place")]
    assert pick.preconditions[2] == Forall("?o", "block", (Literal(Atom("on", ("?o", "?b")), False),))
    assert domain.is_subtype("block", "thing") and not domain.is_subtype("place", "thing")


def test_problem_typing_makes_forall_range_over_pddl_objects() -> None:
    domain, problem = read_domain(TIDY), read_problem(TIDY_PROBLEM)
    assert problem.objects == (("a", "block"), ("b", "block"), ("shelf", "place"))
    assert Atom("on", ("b", "a")) in problem.init
    by_type = problem.objects_by_type(domain)
    assert by_type["thing"] == {"a", "b"} and by_type["place"] == {"shelf", "table"}
    plan = parse_plan("(pick a shelf)\n")
    blocked = rollout(problem.init, ground_plan(domain, problem, plan), problem.goal, problem.typing(domain))
    assert blocked.failed_index == 0 and blocked.violated == (Literal(Atom("on", ("b", "a")), False),)
    plan = parse_plan("(unstack b a shelf)\n(put b)\n(pick a shelf)\n(put a)\n")
    done = rollout(problem.init, ground_plan(domain, problem, plan), problem.goal, problem.typing(domain))
    assert done.success


def test_forall_domain_agrees_with_val(tmp_path: Path) -> None:
    tools = tools_or_skip()
    domain, problem = read_domain(TIDY), read_problem(TIDY_PROBLEM)
    (tmp_path / "d.pddl").write_text(TIDY)
    (tmp_path / "p.pddl").write_text(TIDY_PROBLEM)
    plans = [
        "(unstack b a shelf)\n(put b)\n(pick a shelf)\n(put a)\n",
        "(pick a shelf)\n(put a)\n",
        "(unstack b a shelf)\n(put b)\n(pick a shelf)\n",
        "(unstack b a shelf)\n(pick a shelf)\n",
        "(pick b shelf)\n(put b)\n(pick a shelf)\n(put a)\n",
    ]
    for i, text in enumerate(plans):
        (tmp_path / f"{i}.txt").write_text(text)
        val = validate_with_val(tools, tmp_path / "d.pddl", tmp_path / "p.pddl", tmp_path / f"{i}.txt")
        ours = rollout(
            problem.init, ground_plan(domain, problem, parse_plan(text)), problem.goal, problem.typing(domain)
        )
        assert (ours.valid, ours.failed_index, ours.goal_satisfied) == (
            val.executable,
            val.failed_index,
            val.goal_satisfied,
        ), text


def test_domain_and_problem_round_trip_through_the_library() -> None:
    domain, problem = read_domain(TIDY), read_problem(TIDY_PROBLEM)
    assert read_domain(write_domain(domain)) == domain
    assert read_problem(write_problem(problem)) == problem
    assert write_domain(read_domain(write_domain(domain))) == write_domain(domain)


def test_every_supported_ipc_domain_round_trips_and_the_rest_is_refused_clearly() -> None:
    supported = refused = 0
    for path in ipc_domains():
        try:
            domain = read_domain(path)
        except ParseError as err:
            assert err.source == str(path)
            assert re.search(r"unsupported PDDL construct|invalid PDDL", err.reason), err
            refused += 1
            continue
        assert read_domain(write_domain(domain)) == domain, path
        supported += 1
    assert supported >= 20 and refused >= 20, (supported, refused)


def test_generated_problems_round_trip() -> None:
    from tests.symbolic.planning_tools import generator

    for name, kwargs in [
        ("gripper", {"num_balls": 3}),
        ("childsnack", {"num_children": 2, "num_trays": 1, "gluten_factor": 0.5, "seed": 3}),
    ]:
        problem = read_problem(generator(name)(**kwargs))
        assert read_problem(write_problem(problem)) == problem


def test_ground_operator_exports_as_a_parameterless_action_that_reads_back() -> None:
    [op] = parse_operators(
        "GraspRedCube\n- Preconditions:\n\t(GripperSurrounding red_cube)\n"
        "\t(forall (?x - thing) (not (OnTopOf ?x red_cube)))\n"
        "- Effects:\n\t(GripperHolding red_cube)\n\t(not (GripperOpen))"
    )
    action = operator_to_pddl_action(op)
    assert action.startswith("(:action GraspRedCube\n") and ":parameters ()" in action
    domain_text = (
        "(define (domain d) (:requirements :strips :typing :negative-preconditions :universal-preconditions)\n"
        "(:types thing) (:constants red_cube - thing)\n"
        "(:predicates (GripperSurrounding ?x - thing) (OnTopOf ?a - thing ?b - thing) (GripperHolding ?x - thing)"
        " (GripperOpen))\n" + action + ")"
    )
    [schema] = read_domain(domain_text).schemas
    assert schema.ground([], name=op.name) == op
    empty = Operator("Reset", (), (Literal(Atom("GripperOpen")),))
    assert ":precondition (and )" in operator_to_pddl_action(empty)


def test_parse_plan_and_its_errors() -> None:
    assert parse_plan("; a plan\n(move a b)\n\n  (noop) ; comment\n; cost = 2\n") == (
        PlanStep("move", ("a", "b")),
        PlanStep("noop", ()),
    )
    for text, line, column in [
        ("(move a b)\nmove a b\n", 2, 1),
        ("  (move (a) b)", 1, 3),
        ("()", 1, 1),
        ("(move 1a)", 1, 1),
    ]:
        with pytest.raises(ParseError) as info:
            parse_plan(text, source="plan.txt")
        assert (info.value.line, info.value.column, info.value.source) == (line, column, "plan.txt")


def test_ground_plan_refuses_unknown_actions_objects_arity_and_types() -> None:
    domain, problem = read_domain(TIDY), read_problem(TIDY_PROBLEM)
    for text, message in [
        ("(fly a)", "no action 'fly'"),
        ("(put a b)", "takes 1 argument"),
        ("(put zz)", "unknown object 'zz'"),
        ("(put shelf)", "shelf is a place, ?b needs a block"),
    ]:
        with pytest.raises(SymbolicError, match=re.escape(message)):
            ground_plan(domain, problem, parse_plan(text))
    [op] = ground_plan(domain, problem, parse_plan("(PUT A)"))
    assert op.name == "put_a"


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("(define (domain x)\n  (:predicates (p)))\n  (:action a :parameters () :effect (p)))", 3, 3, "syntax error"),
        ("(define (domain x) (:requirements :strips) (:predicates (p))", 1, 1, "ends early"),
        (
            "(define (domain x) (:requirements :strips :equality) (:predicates (p ?x))\n"
            "(:action a :parameters (?x ?y) :precondition (= ?x ?y) :effect (p ?x)))",
            2,
            46,
            "equality (=)",
        ),
        (
            "(define (domain x) (:requirements :strips :disjunctive-preconditions) (:predicates (p) (q))\n"
            "(:action a :parameters () :precondition (or (p) (q)) :effect (p)))",
            2,
            41,
            "disjunction (or)",
        ),
        (
            "(define (domain x) (:requirements :strips :conditional-effects) (:predicates (p) (q))\n"
            "(:action a :parameters () :precondition (p) :effect (when (p) (q))))",
            2,
            53,
            "conditional effect",
        ),
        (
            "(define (domain x) (:requirements :strips) (:predicates (p))\n (:action a :parameters ()\n"
            " :precondition (q) :effect (p)))",
            3,
            17,
            "unknown predicate 'q'",
        ),
        (
            "(define (domain x) (:requirements :strips) (:predicates (p))\n (:action a :parameters ()\n"
            " :precondition (p a) :effect (p)))",
            3,
            19,
            "Constant 'a' not defined",
        ),
    ],
)
def test_bad_pddl_names_line_and_column(text: str, line: int, column: int, message: str) -> None:
    with pytest.raises(ParseError, match=re.escape(message)) as info:
        read_domain(text)
    assert (info.value.line, info.value.column) == (line, column)
    assert info.value.text == text.splitlines()[line - 1]


def test_bad_problems_and_sources(tmp_path: Path) -> None:
    with pytest.raises(ParseError, match=r"pass a pathlib\.Path"):
        read_domain("domain.pddl")
    with pytest.raises(ParseError, match="cannot read PDDL file"):
        read_domain(tmp_path / "missing.pddl")
    with pytest.raises(ParseError, match=r"unsupported PDDL construct: numeric fluent or action cost \(:metric\)"):
        read_problem(
            "(define (problem p) (:domain d) (:objects a) (:init (p a) (= (total-cost) 0))\n"
            " (:goal (p a)) (:metric minimize (total-cost)))"
        )
    path = tmp_path / "p.pddl"
    path.write_text(TIDY_PROBLEM)
    assert read_problem(path).name == "two"


def test_written_domain_is_accepted_by_val(tmp_path: Path) -> None:
    tools = tools_or_skip()
    parser = tools.validate.parent / "Parser"
    (tmp_path / "d.pddl").write_text(write_domain(read_domain(TIDY)))
    (tmp_path / "p.pddl").write_text(write_problem(read_problem(TIDY_PROBLEM)))
    result = subprocess.run(
        [str(parser), str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert "Errors: 0" in result.stdout, result.stdout


@settings(max_examples=60, deadline=None)
@given(operators())
def test_exported_ground_operators_read_back_equal(op: Operator) -> None:
    atoms = [lit.atom for c in op.preconditions for lit in (c.body if isinstance(c, Forall) else (c,))]
    atoms += [e.atom for e in op.effects]
    if any("." in a.predicate for a in atoms):
        with pytest.raises(SymbolicError, match="cannot be written as PDDL"):
            operator_to_pddl_action(op)
        return
    arity = {a.predicate: len(a.args) for a in atoms}
    predicates = " ".join(f"({p} {' '.join(f'?v{i}' for i in range(n))})" for p, n in sorted(arity.items()))
    constants = " ".join(sorted(op.objects)) or ""
    domain_text = (
        "(define (domain generated)\n"
        "(:requirements :strips :typing :negative-preconditions :universal-preconditions)\n"
        "(:types thing block)\n"
        + (f"(:constants {constants})\n" if constants else "")
        + f"(:predicates {predicates})\n"
        + operator_to_pddl_action(op)
        + ")"
    )
    [schema] = read_domain(domain_text).schemas
    # PDDL conjunctions are sets: a repeated literal comes back once.
    pre = [
        Forall(c.variable, c.type_name, tuple(dict.fromkeys(c.body))) if isinstance(c, Forall) else c
        for c in op.preconditions
    ]
    unique = Operator(op.name, tuple(dict.fromkeys(pre)), tuple(dict.fromkeys(op.effects)))
    assert schema.ground([], name=op.name) == unique
