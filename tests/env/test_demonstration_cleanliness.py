"""The side-effect check of a demonstration, on keyframes made by hand."""

from __future__ import annotations

from nesycr.embodiment import Embodiment
from nesycr.env.config import ScenarioSide, Side, SubtaskConfig
from nesycr.env.demonstration import Demonstration, ExpertResult, Keyframe, ObjectState
from nesycr.env.demonstration.cleanliness import side_effects
from nesycr.symbolic.atoms import Atom

SIDE = ScenarioSide(0, Side.SOURCE, 0, (SubtaskConfig(task="pick_place", variant=0, obst_level=0, multi_level=0),),
                    Embodiment.GRIPPER, False)
RESULT = ExpertResult(True, (), (), (), None, 0, 0.0, 0.0)


def at(x: float, joint: float | None = None) -> ObjectState:
    return ObjectState(pos=(x, 0.0, 0.5), bbox=((x, 0.0, 0.5), (x, 0.0, 0.5)), joint=joint)


def frame(index: int, action: str, state: set[str], **objects: ObjectState) -> Keyframe:
    atoms = frozenset(Atom(p, tuple(args)) for p, *args in (s.split() for s in state))
    return Keyframe(index=index, action=action, sim_step=index, objects=objects, state=atoms)


def demo(*keyframes: Keyframe) -> Demonstration:
    return Demonstration("do it", tuple(keyframes[0].objects), keyframes, RESULT, SIDE)


def test_carrying_the_held_object_and_what_rests_on_it_is_clean() -> None:
    start = frame(0, "reset", {"GripperHolding red_cube", "OnTopOf blue_cube red_cube"},
                  red_cube=at(0.3), blue_cube=at(0.3), apple=at(0.6))
    carried = frame(1, "move_to_position(pos=[0.4, 0, 0.6])", {"GripperHolding red_cube", "OnTopOf blue_cube red_cube"},
                    red_cube=at(0.4), blue_cube=at(0.4), apple=at(0.6))
    assert side_effects(demo(start, carried)) == ()


def test_a_brushed_neighbour_and_a_lid_knocked_ajar_are_reported() -> None:
    start = frame(0, "reset", {"GripperSurrounding red_cube"}, red_cube=at(0.3), apple=at(0.5),
                  hinge_lid=at(0.7, joint=0.0))
    after = frame(1, "close_gripper()", {"GripperHolding red_cube"}, red_cube=at(0.3), apple=at(0.53),
                  hinge_lid=at(0.7, joint=0.1))
    found = side_effects(demo(start, after))
    assert any("apple moved 0.030 m, not handled" in f for f in found)
    assert any("hinge_lid moved its joint by 0.100, not handled" in f for f in found)


def test_a_lid_moved_by_its_held_handle_and_a_pushed_piece_are_handled() -> None:
    start = frame(0, "reset", {"GripperHolding hinge_handle"}, hinge_handle=at(0.7, 0.0), hinge_lid=at(0.7, 0.0))
    opened = frame(1, "move_to_position(pos=[0.8, 0, 0.8])", {"GripperHolding hinge_handle"},
                   hinge_handle=at(0.75, 1.2), hinge_lid=at(0.72, 1.2))
    assert side_effects(demo(start, opened)) == ()
    push = frame(0, "reset", {"GripperClosed"}, white_rook=at(0.3), black_rook=at(0.4))
    pushed = frame(1, "move_parallel(move_dir='left', offset=0.1)", {"GripperClosed"},
                   white_rook=at(0.4), black_rook=at(0.42))
    assert [f.split(": ", 1)[1] for f in side_effects(demo(push, pushed))] == ["black_rook moved 0.020 m, not handled"]


def test_an_achieved_goal_that_is_undone_is_reported() -> None:
    objects = {"red_cube": at(0.3)}
    frames = (
        frame(0, "reset", {"OnTopOf red_cube floor"}, **objects),
        frame(1, "open_gripper()", {"InsideOf red_cube toy_box"}, **objects),
        frame(2, "close_gripper()", {"GripperHolding red_cube"}, **objects),
    )
    assert side_effects(demo(*frames)) == (
        "keyframe 2 (close_gripper()): undid (InsideOf red_cube toy_box), achieved at keyframe 1",
    )
