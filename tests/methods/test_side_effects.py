"""Side effects in a demonstrated step: what the action did not handle is no effect of it (#11).

The artefacts are those of stress grid 24601's comb_high cell: a drawer pushed shut knocked a
fruit off the hinged box's lid (episode 1016), and the cup's approach to a cube toppled a
stack beside it (episode 1008). Each became an effect of the step's operator, and the
adapted procedure relied on it in a target where it did not happen.
"""

from __future__ import annotations

from nesycr.methods.side_effects import brushed, handled
from nesycr.methods.world_model import build_world_model
from nesycr.reasoning.offline import OfflineReasoner
from nesycr.symbolic.atoms import State
from tests.methods.tabletop_demos import COMPOSITE, COMPOSITE_FACTS, Scene, atoms


def _state(*texts: str) -> State:
    return frozenset(atoms(*texts))


def _knocked_off_the_lid() -> Scene:
    """The bottom drawer is pushed shut by its handle; the push knocks the orange off the closed lid."""
    s = Scene(COMPOSITE, [*COMPOSITE_FACTS, "(Closed hinge_lid)", "(Open bottom_drawer)", "(Closed top_drawer)",
                          "(OnTopOf orange hinge_lid)", "(InsideOf c1 bottom_drawer)"])
    s._step(["(GripperClosed)", "(GripperHolding bottom_drawer_handle)"], ["(GripperOpen)"])
    s._step(["(Closed bottom_drawer)", "(OnTopOf orange floor)"],
            ["(Open bottom_drawer)", "(OnTopOf orange hinge_lid)"])
    s._step(["(GripperOpen)"], ["(GripperClosed)", "(GripperHolding bottom_drawer_handle)"])
    s.clear("orange", "floor")
    return s


def test_a_fruit_knocked_off_a_lid_by_a_drawer_push_is_brushed() -> None:
    before = _state("(GripperClosed)", "(GripperHolding bottom_drawer_handle)", "(Open bottom_drawer)",
                    "(OnTopOf orange hinge_lid)", "(InsideOf c1 bottom_drawer)")
    after = _state("(GripperClosed)", "(GripperHolding bottom_drawer_handle)", "(Closed bottom_drawer)",
                   "(OnTopOf orange floor)", "(InsideOf c1 bottom_drawer)")
    assert handled(before, after) == {"bottom_drawer_handle", "bottom_drawer", "c1"}
    assert brushed(before, after) == atoms("(OnTopOf orange hinge_lid)", "(OnTopOf orange floor)")


def test_a_stack_toppled_by_the_cups_approach_is_brushed() -> None:
    before = _state("(VacuumInactive)", "(OnTopOf yellow_cube green_cube)", "(OnTopOf green_cube floor)")
    after = _state("(VacuumInactive)", "(VacuumAligned red_cube)", "(OnTopOf yellow_cube floor)",
                   "(OnTopOf green_cube floor)")
    assert brushed(before, after) == atoms("(OnTopOf yellow_cube green_cube)", "(OnTopOf yellow_cube floor)")


def test_what_the_action_carries_opens_or_pushes_is_not_brushed() -> None:
    lid_opened = (
        _state("(GripperHolding hinge_handle)", "(Closed hinge_lid)", "(OnTopOf apple hinge_lid)"),
        _state("(GripperHolding hinge_handle)", "(Open hinge_lid)", "(OnTopOf apple floor)"),
    )
    top_drawer_shut = (
        _state("(GripperHolding top_drawer_handle)", "(Open top_drawer)", "(OnTopOf top_drawer bottom_drawer_handle)"),
        _state("(GripperHolding top_drawer_handle)", "(Closed top_drawer)"),
    )
    swept = (
        _state("(GripperClosed)", "(OnTopOf white_rook board)", "(OnTopOf black_knight board)"),
        _state("(GripperClosed)", "(InsideOf white_rook left_chess_box)", "(InsideOf black_knight left_chess_box)"),
    )
    carried = (
        _state("(GripperHolding apple)", "(OverOf apple floor)"),
        _state("(GripperHolding apple)", "(OverOf apple hinge_body)"),
    )
    for before, after in (lid_opened, top_drawer_shut, swept, carried):
        assert brushed(before, after) == frozenset()


def test_the_world_model_relabels_a_brushed_step_and_says_why() -> None:
    demo = _knocked_off_the_lid()
    model = build_world_model(tuple(demo.states), demo.objects, "do the task", OfflineReasoner())
    push = model.operators[1]
    assert atoms("(Closed bottom_drawer)") <= push.add
    assert not any("orange" in a.args for a in push.add | push.delete)
    assert [r.kind for r in model.repairs] == ["relabelled"]
    assert "side effect" in model.repairs[0].reason and "orange" in model.repairs[0].reason
    assert len(model.states) == len(model.operators) + 1
