"""Each adaptation case of the paper, end to end through NeSyCR with the offline reasoner."""

from __future__ import annotations

import pytest

from nesycr.embodiment import Embodiment
from nesycr.methods.nesycr import NeSyCR
from nesycr.methods.problem import TransferProblem
from nesycr.methods.specification import TaskSpecification
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.reasoning.protocol import GoalRequest
from nesycr.symbolic.atoms import Atom, Literal
from nesycr.symbolic.execution import Typing, rollout
from nesycr.symbolic.predicates import FINGER_PREDICATES, VACUUM_PREDICATES
from tests.methods.tabletop_demos import (
    COMPOSITE_OBSTACLES,
    DRAWER,
    HINGE_FACTS,
    PICK,
    PICK_FACTS,
    SWEEP_FACTS,
    Scene,
    composite_demo,
    drawer_demo,
    hinge_demo,
    pick_place_demo,
    problem,
    suction,
    sweep_demo,
)


def solve(p: TransferProblem) -> TaskSpecification:
    spec = NeSyCR().specify(p)
    check = rollout(p.target_state, spec.procedure, spec.goal, Typing(objects=frozenset(p.target_objects)))
    assert spec.converged == check.success
    return spec


def names(spec: TaskSpecification) -> list[str]:
    return [op.name for op in spec.procedure]


def first(spec: TaskSpecification, name: str) -> int:
    return names(spec).index(name)


def opens(spec: TaskSpecification, part: str) -> list[int]:
    return [i for i, op in enumerate(spec.procedure) if Atom("Open", (part,)) in op.add]


def test_missing_prerequisite_closed_lid_is_opened_before_the_first_drop() -> None:
    target = [*HINGE_FACTS, "(Closed hinge_lid)", "(OnTopOf apple floor)", "(OnTopOf orange floor)"]
    spec = solve(problem(hinge_demo(), target))
    assert spec.converged and spec.budget_used == 1
    assert opens(spec, "hinge_lid") and opens(spec, "hinge_lid")[0] < first(spec, "ReleaseAppleIntoHingeBody")
    assert spec.trace[0].violated[0].atom == Atom("Closed", ("hinge_lid",))
    assert "missing prerequisite" in spec.trace[0].patch.rationale  # type: ignore[union-attr]


def test_missing_prerequisite_fruit_on_the_closed_lid_is_cleared_then_the_lid_opened() -> None:
    target = [*HINGE_FACTS, "(Closed hinge_lid)", "(OnTopOf apple hinge_lid)", "(OnTopOf orange floor)"]
    spec = solve(problem(hinge_demo(), target))
    assert spec.converged
    placed = [i for i, op in enumerate(spec.procedure) if Atom("OnTopOf", ("apple", "floor")) in op.add]
    assert placed and placed[0] < opens(spec, "hinge_lid")[0]


def test_missing_prerequisite_closed_drawer_is_opened() -> None:
    target = ["(OnTopOf drawer_body floor)", "(Closed top_drawer)", "(OnTopOf cyl floor)", "(Closed bottom_drawer)"]
    spec = solve(problem(drawer_demo(), target))
    assert spec.converged and spec.budget_used == 1
    assert opens(spec, "bottom_drawer")[0] < first(spec, "ReleaseCylIntoBottomDrawer")


def test_missing_prerequisite_open_top_drawer_blocking_the_bottom_handle_is_closed_first() -> None:
    target = [
        "(OnTopOf drawer_body floor)",
        "(Open top_drawer)",
        "(OnTopOf top_drawer bottom_drawer_handle)",
        "(OnTopOf cyl floor)",
        "(Closed bottom_drawer)",
    ]
    spec = solve(problem(drawer_demo(), target))
    assert spec.converged
    closing = [i for i, op in enumerate(spec.procedure) if Atom("Closed", ("top_drawer",)) in op.add]
    assert closing and closing[0] < opens(spec, "bottom_drawer")[0]
    assert "top_drawer_handle" in DRAWER  # paired with the top drawer as the only unused handle-like object


def test_missing_prerequisite_stacked_blocks_are_cleared() -> None:
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"]
    spec = solve(problem(pick_place_demo(), target))
    assert spec.converged and spec.budget_used == 1
    assert names(spec)[:4] == ["ApproachBlueCube", "GraspBlueCube", "MoveBlueCubeOverFloor", "ReleaseBlueCubeOntoFloor"]


def test_missing_prerequisite_three_high_stack_takes_two_rounds() -> None:
    cubes = ("floor", "toy_box", "red_cube", "blue_cube", "green_cube")
    demo = Scene(cubes, [*PICK_FACTS, *(f"(OnTopOf {c} floor)" for c in cubes[2:])])
    for cube in cubes[2:]:
        demo.put(cube, "toy_box")
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)", "(OnTopOf green_cube blue_cube)"]
    spec = solve(problem(demo, target))
    assert spec.converged and spec.budget_used == 2
    assert first(spec, "ReleaseGreenCubeOntoFloor") < first(spec, "ReleaseBlueCubeOntoFloor")


def test_missing_prerequisite_piece_in_the_wrong_box_goes_back_to_the_board() -> None:
    target = [*SWEEP_FACTS, "(InsideOf white_rook right_chess_box)"]
    spec = solve(problem(sweep_demo(), target))
    assert spec.converged
    assert names(spec)[-1] == "SweepWhiteRookIntoLeftChessBox"
    assert "ReleaseWhiteRookOntoBoard" in names(spec)


def test_redundant_action_already_inside_is_removed() -> None:
    target = [*PICK_FACTS, "(InsideOf red_cube toy_box)", "(OnTopOf blue_cube floor)"]
    spec = solve(problem(pick_place_demo(), target))
    assert spec.converged and spec.budget_used == 1
    assert names(spec) == ["ApproachBlueCube", "GraspBlueCube", "MoveBlueCubeOverToyBox", "ReleaseBlueCubeIntoToyBox"]
    assert spec.trace[0].patch is not None and spec.trace[0].patch.replace == ""


def test_redundant_action_already_open_drawer_loses_the_whole_opening_chunk() -> None:
    target = ["(OnTopOf drawer_body floor)", "(Closed top_drawer)", "(OnTopOf cyl floor)", "(Open bottom_drawer)"]
    demo = drawer_demo(start_closed=True)
    spec = solve(problem(demo, target))
    assert spec.converged and spec.budget_used == 1
    assert not opens(spec, "bottom_drawer")
    assert names(spec)[0] == "ApproachCyl"  # the grasp and release of the handle went with the opening


def _families(spec: TaskSpecification) -> set[str]:
    used = {lit.atom.predicate for op in spec.procedure for lit in op.effects}
    return {"finger" for p in used if p in FINGER_PREDICATES} | {"vacuum" for p in used if p in VACUUM_PREDICATES}


def test_embodiment_mismatch_fingers_to_suction() -> None:
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube floor)"]
    spec = solve(problem(pick_place_demo(), target, embodiment=Embodiment.SUCTION))
    assert spec.converged and spec.budget_used == 1
    assert _families(spec) == {"vacuum"}
    assert names(spec)[:2] == ["AlignWithRedCube", "AttachToRedCube"]


def test_embodiment_mismatch_suction_to_fingers() -> None:
    demo = pick_place_demo()
    demo.states = [suction(s) for s in demo.states]
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube floor)"]
    spec = solve(problem(demo, target))
    assert spec.converged and _families(spec) == {"finger"}
    assert names(spec)[:2] == ["ApproachRedCube", "GraspRedCube"]


def test_embodiment_and_obstruction_combined() -> None:
    target = [*HINGE_FACTS, "(Closed hinge_lid)", "(OnTopOf apple floor)", "(OnTopOf orange floor)"]
    spec = solve(problem(hinge_demo(), target, embodiment=Embodiment.SUCTION, budget=15))
    assert spec.converged and _families(spec) == {"vacuum"}
    assert opens(spec, "hinge_lid")


def test_budget_that_runs_out_is_reported() -> None:
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"]
    spec = solve(problem(pick_place_demo(), target, embodiment=Embodiment.SUCTION, budget=1))
    assert not spec.converged
    assert spec.budget_used == spec.budget == 1
    assert spec.trace[-1].verdict.startswith("applied; now fails")


def test_repair_out_of_reach_spends_the_whole_budget_on_recorded_errors() -> None:
    # The ball starts inside a closed crate that the demonstration never opened: no known handle opens it.
    objects = ("floor", "box", "crate", "ball")
    demo = Scene(objects, ["(OnTopOf box floor)", "(OnTopOf crate floor)", "(Closed crate)", "(OnTopOf ball floor)"])
    demo.put("ball", "box")
    target = ["(OnTopOf box floor)", "(OnTopOf crate floor)", "(Closed crate)", "(InsideOf ball crate)"]
    spec = solve(problem(demo, target, budget=3))
    assert not spec.converged and spec.budget_used == 3
    assert all(step.verdict.startswith("reasoner error") for step in spec.trace)
    assert "(OnTopOf ball floor)" in spec.trace[0].verdict


@pytest.mark.parametrize("budget", [0])
def test_zero_budget_passes_the_procedure_through(budget: int) -> None:
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"]
    spec = solve(problem(pick_place_demo(), target, budget=budget))
    assert spec.budget_used == 0 and not spec.converged and not spec.trace


@pytest.mark.parametrize("embodiment", [Embodiment.GRIPPER, Embodiment.SUCTION])
def test_high_density_episode_with_every_obstacle_converges_within_table_5s_budget(embodiment: Embodiment) -> None:
    spec = solve(problem(composite_demo(), COMPOSITE_OBSTACLES, embodiment=embodiment, budget=30))
    assert spec.converged and spec.budget_used <= 10
    assert all(step.applied for step in spec.trace)


class WantsBothCubes(OfflineReasoner):
    """Overrides the goal: the demonstration moved one cube, the task asks for both."""

    def propose_goal(self, request: GoalRequest) -> tuple[Literal, ...] | None:
        return (*request.default_goal, Literal(Atom("InsideOf", ("blue_cube", "toy_box"))))


def test_valid_procedure_that_misses_the_goal_gets_the_missing_steps_appended() -> None:
    demo = Scene(PICK, [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube floor)"]).put(
        "red_cube", "toy_box"
    )
    p = problem(demo, [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube floor)"])
    spec = NeSyCR(reasoner=WantsBothCubes()).specify(p)
    assert spec.converged and spec.budget_used == 1
    assert spec.trace[0].failing is None and spec.trace[0].unmet_goal
    assert names(spec)[4:] == [
        "ApproachBlueCube",
        "GraspBlueCube",
        "MoveBlueCubeOverToyBox",
        "ReleaseBlueCubeIntoToyBox",
    ]


def test_a_source_specific_step_is_replaced_by_one_with_the_same_outcome() -> None:
    # The demonstration unstacked blue from red; in the target blue sits on yellow instead.
    cubes = ("floor", "toy_box", "red_cube", "blue_cube", "yellow_cube")
    demo = Scene(cubes, [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)",
                         "(OnTopOf yellow_cube floor)"])  # fmt: skip
    demo.clear("blue_cube", "floor").put("red_cube", "toy_box")
    target = [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube yellow_cube)", "(OnTopOf yellow_cube floor)"]
    spec = solve(problem(demo, target))
    assert spec.converged and spec.budget_used == 1
    assert "equivalent outcome" in spec.trace[0].patch.rationale  # type: ignore[union-attr]
    assert names(spec)[2] == "MoveBlueCubeOverFloor"  # off yellow, by the library's lift-off


def test_a_repair_longer_than_max_depth_is_found_by_the_deeper_pass() -> None:
    # Opening the closed lid takes four actions (approach, take and swing its handle, let go).
    target = [*HINGE_FACTS, "(Closed hinge_lid)", "(OnTopOf apple floor)", "(OnTopOf orange floor)"]
    shallow = NeSyCR(OfflineReasoner(max_depth=2, deep_depth=2)).specify(problem(hinge_demo(), target, budget=1))
    assert not shallow.converged and "at most 2 action(s)" in shallow.trace[0].verdict
    deep = solve(problem(hinge_demo(), target, budget=1))
    assert solve_with(OfflineReasoner(max_depth=2, deep_depth=4), target).procedure == deep.procedure


def test_the_deeper_pass_never_replaces_a_repair_the_first_pass_finds() -> None:
    target = [*HINGE_FACTS, "(Closed hinge_lid)", "(OnTopOf apple hinge_lid)", "(OnTopOf orange floor)"]
    assert (
        solve_with(OfflineReasoner(max_depth=4, deep_depth=8), target).procedure
        == solve_with(OfflineReasoner(max_depth=4, deep_depth=4), target).procedure
    )


def solve_with(reasoner: OfflineReasoner, target: list[str]) -> TaskSpecification:
    spec = NeSyCR(reasoner).specify(problem(hinge_demo(), target))
    assert spec.converged
    return spec
