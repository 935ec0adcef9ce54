"""End to end in the simulator: demonstration -> operators -> written program -> sandbox -> task success.

The operators come from the expert's recorded states exactly as world-model construction
labels them (one per transition that changes an atom, effects = the state difference), so
the writer meets the observer's real quirks: an object that settles a keyframe late, the
drawer link reported around the fingers instead of its handle, a handle approach no atom
shows. The program then runs through the policy sandbox in a fresh copy of the scene.
"""

from __future__ import annotations

import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.demonstration import Demonstration, record_demonstration
from nesycr.policy.outcome import PolicyOutcome
from nesycr.policy.sandbox import run_policy
from nesycr.reasoning.offline.codegen import write_program
from nesycr.reasoning.offline.families import family_of, translate_literal
from nesycr.reasoning.protocol import CodeRequest
from nesycr.symbolic import Literal, Operator

G, S = Embodiment.GRIPPER, Embodiment.SUCTION


def side(task: str, obst: int, embodiment: Embodiment, multi: int = 0, role: Side = Side.SOURCE) -> ScenarioSide:
    config = SubtaskConfig(task=task, variant=0, obst_level=obst, multi_level=multi)
    return ScenarioSide(0, role, 0, (config,), embodiment, False)


def demonstrated_procedure(demo: Demonstration, target: Embodiment) -> tuple[Operator, ...]:
    """One operator per state change, in the target's predicate family."""
    family = family_of(target)
    ops: list[Operator] = []
    for index, (before, after) in enumerate(zip(demo.states, demo.states[1:], strict=False)):
        effects = [Literal(a) for a in sorted(after - before)] + [Literal(a, False) for a in sorted(before - after)]
        if effects:
            ops.append(Operator(f"Step{index}", (), tuple(translate_literal(e, family) for e in effects)))
    return tuple(ops)


def solve_with_written_code(
    task: str, obst: int, source: Embodiment, target: Embodiment, multi: int = 0
) -> tuple[Demonstration, list[PolicyOutcome]]:
    demo = record_demonstration(side(task, obst, source, multi))
    if not demo.result.success:
        pytest.skip(f"the expert itself fails {task} obst {obst} on the {source.value} robot: {demo.result}")
    procedure = demonstrated_procedure(demo, target)
    program = write_program(CodeRequest(demo.instruction, demo.objects, target, procedure, api_reference=""))
    outcomes: list[PolicyOutcome] = []

    def policy(api, tasks, rng) -> None:  # type: ignore[no-untyped-def]
        outcomes.append(run_policy(program, api.functions()))

    run = record_demonstration(side(task, obst, target, multi, Side.TARGET), expert=policy)
    return run, outcomes


def assert_solved(run: Demonstration, outcomes: list[PolicyOutcome]) -> None:
    (outcome,) = outcomes
    assert outcome.ok, outcome.message
    assert run.result.success, run.result.subtask_results


@pytest.mark.parametrize("embodiment", [G, S], ids=["gripper", "suction"])
@pytest.mark.parametrize(
    ("task", "obst"),
    [("pick_place", 1), ("sweep", 1), ("put_in_hinge", 1), ("put_in_prismatic", 2)],
)
def test_written_program_solves_the_demonstrated_subtask(task: str, obst: int, embodiment: Embodiment) -> None:
    assert_solved(*solve_with_written_code(task, obst, embodiment, embodiment))


@pytest.mark.parametrize("source", [G, S], ids=["from_gripper", "from_suction"])
def test_three_cubes_into_the_box_on_the_other_robot(source: Embodiment) -> None:
    """pick_place with 3 cubes: the procedure's predicates are swapped to the other family, nothing else."""
    assert_solved(*solve_with_written_code("pick_place", 0, source, source.other))


@pytest.mark.slow
@pytest.mark.parametrize("embodiment", [G, S], ids=["gripper", "suction"])
@pytest.mark.parametrize("task", ["pick_place", "sweep", "put_in_hinge", "put_in_prismatic"])
@pytest.mark.parametrize("obst", [0, 1, 2])
@pytest.mark.parametrize("multi", [0, 2])
def test_written_program_solves_every_level(task: str, obst: int, multi: int, embodiment: Embodiment) -> None:
    assert_solved(*solve_with_written_code(task, obst, embodiment, embodiment, multi))


@pytest.mark.slow
@pytest.mark.parametrize("source", [G, S], ids=["from_gripper", "from_suction"])
@pytest.mark.parametrize("task", ["pick_place", "put_in_hinge", "put_in_prismatic"])
@pytest.mark.parametrize("obst", [0, 1, 2])
def test_renamed_family_carries_over_where_the_motions_agree(task: str, obst: int, source: Embodiment) -> None:
    """Where both robots use the same motions (all but sweep), swapping predicate families suffices."""
    assert_solved(*solve_with_written_code(task, obst, source, source.other))
