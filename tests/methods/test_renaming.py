"""The offline pipeline never reads names: renaming every object renames the answer, nothing else."""

from __future__ import annotations

import pytest

from nesycr.embodiment import Embodiment
from nesycr.methods.nesycr import NeSyCR
from nesycr.methods.problem import TransferProblem
from nesycr.reasoning.offline.naming import action_name
from nesycr.symbolic.operators import Operator
from tests.methods.tabletop_demos import (
    COMPOSITE_OBSTACLES,
    HINGE_FACTS,
    PICK_FACTS,
    SWEEP_FACTS,
    composite_demo,
    drawer_demo,
    hinge_demo,
    pick_place_demo,
    problem,
    renamed,
    sweep_demo,
)

CASES = {
    "stack": problem(pick_place_demo(), [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"]),
    "inside": problem(pick_place_demo(), [*PICK_FACTS, "(InsideOf red_cube toy_box)", "(OnTopOf blue_cube floor)"]),
    "lid": problem(
        hinge_demo(),
        [*HINGE_FACTS, "(Closed hinge_lid)", "(OnTopOf apple hinge_lid)", "(OnTopOf orange floor)"],
        embodiment=Embodiment.SUCTION,
    ),
    "drawer": problem(
        drawer_demo(),
        [
            "(OnTopOf drawer_body floor)",
            "(Open top_drawer)",
            "(OnTopOf top_drawer bottom_drawer_handle)",
            "(OnTopOf cyl floor)",
            "(Closed bottom_drawer)",
        ],
    ),
    "sweep": problem(sweep_demo(), [*SWEEP_FACTS, "(InsideOf white_rook right_chess_box)"]),
    "composite": problem(composite_demo(), COMPOSITE_OBSTACLES, embodiment=Embodiment.SUCTION, budget=30),
}


def rename_operator(op: Operator, mapping: dict[str, str]) -> Operator:
    pre = tuple(c.substitute(mapping) for c in op.preconditions)
    eff = tuple(e.substitute(mapping) for e in op.effects)
    return Operator(action_name(pre, eff), pre, eff)


def scrambled(p: TransferProblem) -> dict[str, str]:
    # Reverse alphabetical order and meaningless names, so no tie can be broken by a name.
    return {o: f"zz{len(p.target_objects) - i:02d}_q" for i, o in enumerate(p.target_objects)}


@pytest.mark.parametrize("case", sorted(CASES))
def test_renamed_scene_gives_the_renamed_specification(case: str) -> None:
    p = CASES[case]
    mapping = scrambled(p)
    plain = NeSyCR().specify(p)
    other = NeSyCR().specify(renamed(p, mapping))
    assert plain.converged and other.converged
    assert other.budget_used == plain.budget_used
    assert other.procedure == tuple(rename_operator(op, mapping) for op in plain.procedure)
    assert set(other.goal) == {g.substitute(mapping) for g in plain.goal}
    assert [s.verdict.split(";")[0] for s in other.trace] == [s.verdict.split(";")[0] for s in plain.trace]
