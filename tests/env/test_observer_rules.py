"""Each observer rule holds on a hand-built pose and fails on a near miss."""

from __future__ import annotations

import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.interfaces import ObjectKind
from nesycr.env.observer import observe
from nesycr.env.rules import is_closed, is_open, progress
from nesycr.symbolic import DEFAULT_PREDICATES
from tests.env.fake_world_view import FakeWorld, box, cube_at

TOY_BOX = box((0.33, 0.225, 0.505), (0.47, 0.375, 0.55))
HINGE = (-0.785, 0.8)
DRAWER = (0.0, 0.123)


def atoms(world: FakeWorld, embodiment_atom: bool = False) -> set[str]:
    return {str(a) for a in observe(world, embodiment_atom=embodiment_atom)}


def test_every_atom_is_in_the_predicate_set() -> None:
    w = FakeWorld().add("red_cube", ObjectKind.CUBE, cube_at(0.4, 0.0, 0.505))
    w.add("hinge_lid", ObjectKind.HINGE_LID, box((0.6, 0.1, 0.58), (0.7, 0.2, 0.59)), q=-0.785, joint_range=HINGE)
    for atom in observe(w, embodiment_atom=True):
        DEFAULT_PREDICATES.check_atom(atom)


@pytest.mark.parametrize(
    ("embodiment", "closed", "expected"),
    [
        (Embodiment.GRIPPER, False, "(GripperOpen)"),
        (Embodiment.GRIPPER, True, "(GripperClosed)"),
        (Embodiment.SUCTION, False, "(VacuumInactive)"),
        (Embodiment.SUCTION, True, "(VacuumActive)"),
    ],
)
def test_effector_status(embodiment: Embodiment, closed: bool, expected: str) -> None:
    got = atoms(FakeWorld(embodiment=embodiment, gripper_closed=closed))
    status = {"(GripperOpen)", "(GripperClosed)", "(VacuumInactive)", "(VacuumActive)"}
    assert got & status == {expected}


def test_embodiment_atom_only_when_asked() -> None:
    assert "(FingerGripper)" in atoms(FakeWorld(), embodiment_atom=True)
    assert "(VacuumSuction)" in atoms(FakeWorld(embodiment=Embodiment.SUCTION), embodiment_atom=True)
    assert not atoms(FakeWorld(), embodiment_atom=False) & {"(FingerGripper)", "(VacuumSuction)"}


def test_holding_needs_closed_and_takes_the_first_name() -> None:
    w = FakeWorld(gripper_closed=True, welded="red_cube", grasped_handle="bottom_drawer_handle")
    w.add("red_cube", ObjectKind.CUBE, cube_at(0.4, 0.0, 0.6))
    w.add("bottom_drawer_handle", ObjectKind.DRAWER_HANDLE, box((0.6, 0.1, 0.55), (0.62, 0.16, 0.56)))
    assert "(GripperHolding bottom_drawer_handle)" in atoms(w)
    assert "(GripperHolding red_cube)" not in atoms(w)
    w.gripper_closed = False
    assert not any(a.startswith("(GripperHolding") for a in atoms(w))
    s = FakeWorld(embodiment=Embodiment.SUCTION, gripper_closed=True, welded="red_cube")
    s.add("red_cube", ObjectKind.CUBE, cube_at(0.4, 0.0, 0.6))
    assert "(VacuumAttached red_cube)" in atoms(s)


def test_surrounding_only_while_open_and_skips_handles_and_bodies() -> None:
    w = FakeWorld(hand={"red_cube", "bottom_drawer_handle", "hinge_body"})
    w.add("red_cube", ObjectKind.CUBE, cube_at(0.4, 0.0, 0.505))
    w.add("bottom_drawer_handle", ObjectKind.DRAWER_HANDLE, box((0.6, 0.1, 0.55), (0.62, 0.16, 0.56)))
    w.add("hinge_body", ObjectKind.HINGE_BODY, box((0.6, -0.3, 0.505), (0.75, -0.1, 0.585)))
    got = atoms(w)
    assert "(GripperSurrounding red_cube)" in got
    assert not got & {"(GripperSurrounding bottom_drawer_handle)", "(GripperSurrounding hinge_body)"}
    w.gripper_closed = True
    assert not any(a.startswith("(GripperSurrounding") for a in atoms(w))
    s = FakeWorld(embodiment=Embodiment.SUCTION, hand={"red_cube"})
    s.add("red_cube", ObjectKind.CUBE, cube_at(0.4, 0.0, 0.505))
    assert "(VacuumAligned red_cube)" in atoms(s)


def test_surrounding_is_dropped_while_holding() -> None:
    w = FakeWorld(gripper_closed=True, welded="red_cube", hand={"red_cube"})
    w.add("red_cube", ObjectKind.CUBE, cube_at(0.4, 0.0, 0.7))
    assert not any(a.startswith("(GripperSurrounding") for a in atoms(w))


@pytest.mark.parametrize(
    ("q", "joint_range", "closed", "opened"),
    [
        (-0.785, HINGE, True, False),
        (-0.47, HINGE, True, False),
        (-0.46, HINGE, False, False),
        (0.3, HINGE, False, False),
        (0.33, HINGE, False, True),
        (0.785, HINGE, False, True),
        (0.0, DRAWER, True, False),
        (0.024, DRAWER, True, False),
        (0.026, DRAWER, False, False),
        (0.087, DRAWER, False, True),
        (0.12, DRAWER, False, True),
    ],
)
def test_open_closed_rule_shared_with_success(
    q: float, joint_range: tuple[float, float], closed: bool, opened: bool
) -> None:
    assert is_closed(q, joint_range) is closed
    assert is_open(q, joint_range) is opened
    kind = ObjectKind.HINGE_LID if joint_range == HINGE else ObjectKind.DRAWER
    name = "hinge_lid" if kind is ObjectKind.HINGE_LID else "bottom_drawer"
    w = FakeWorld().add(name, kind, box((0.6, 0.1, 0.6), (0.7, 0.2, 0.61)), q=q, joint_range=joint_range)
    got = atoms(w)
    assert (f"(Closed {name})" in got) is closed
    assert (f"(Open {name})" in got) is opened


def test_progress_clips() -> None:
    assert progress(-2.0, HINGE) == 0.0
    assert progress(2.0, HINGE) == 1.0


def test_inside_with_toy_box_pads() -> None:
    w = FakeWorld().add("toy_box", ObjectKind.TOY_BOX, TOY_BOX)
    w.add("red_cube", ObjectKind.CUBE, cube_at(0.40, 0.30, 0.51))
    assert "(InsideOf red_cube toy_box)" in atoms(w)
    w.boxes["red_cube"] = cube_at(0.40, 0.30, 0.58)
    assert "(InsideOf red_cube toy_box)" not in atoms(w), "top 0.61 is above box top + 0.05"
    w.boxes["red_cube"] = cube_at(0.335, 0.30, 0.51)
    assert "(InsideOf red_cube toy_box)" in atoms(w), "1 cm past the wall is within the 2 cm pad"
    w.boxes["red_cube"] = cube_at(0.30, 0.30, 0.51)
    assert "(InsideOf red_cube toy_box)" not in atoms(w)


def test_inside_keeps_the_smallest_container_and_skips_own_assembly() -> None:
    w = FakeWorld()
    w.add("drawer_body", ObjectKind.DRAWER_BODY, box((0.58, 0.17, 0.505), (0.72, 0.33, 0.785)), group="drawer")
    w.add(
        "bottom_drawer",
        ObjectKind.DRAWER,
        box((0.59, 0.17, 0.515), (0.71, 0.315, 0.637)),
        group="drawer",
        q=0.0,
        joint_range=DRAWER,
    )
    w.add("red_cylinder", ObjectKind.CYLINDER, cube_at(0.65, 0.25, 0.521))
    got = atoms(w)
    assert "(InsideOf red_cylinder bottom_drawer)" in got
    assert "(InsideOf red_cylinder drawer_body)" not in got
    assert "(InsideOf bottom_drawer drawer_body)" not in got


def test_on_top_of_rules() -> None:
    w = FakeWorld().add("red_cube", ObjectKind.CUBE, cube_at(0.4, 0.0, 0.505))
    w.add("blue_cube", ObjectKind.CUBE, cube_at(0.4, 0.0, 0.54))
    got = atoms(w)
    assert {"(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)"} <= got
    assert "(OnTopOf blue_cube floor)" not in got, "only the highest support is kept"
    w.boxes["blue_cube"] = cube_at(0.4, 0.0, 0.552)
    assert "(OnTopOf blue_cube red_cube)" not in atoms(w), "a 17 mm gap is not resting"
    w.boxes["blue_cube"] = cube_at(0.429, 0.0, 0.54)
    assert "(OnTopOf blue_cube red_cube)" not in atoms(w), "1 mm of overlap is not support"


def test_on_top_of_is_skipped_for_contained_objects() -> None:
    w = FakeWorld().add("toy_box", ObjectKind.TOY_BOX, TOY_BOX)
    w.add("red_cube", ObjectKind.CUBE, cube_at(0.40, 0.30, 0.51))
    got = atoms(w)
    assert "(InsideOf red_cube toy_box)" in got
    assert not any(a.startswith("(OnTopOf red_cube") for a in got)
    assert "(OnTopOf toy_box floor)" in got


def test_over_of_only_for_the_welded_object() -> None:
    w = FakeWorld(gripper_closed=True, welded="red_cube")
    w.add("toy_box", ObjectKind.TOY_BOX, TOY_BOX)
    w.add("red_cube", ObjectKind.CUBE, cube_at(0.40, 0.30, 0.62))
    w.add("blue_cube", ObjectKind.CUBE, cube_at(0.40, 0.0, 0.62))
    got = atoms(w)
    assert "(OverOf red_cube toy_box)" in got
    assert not any(a.startswith("(OverOf blue_cube") for a in got)
    w.boxes["red_cube"] = cube_at(0.40, 0.30, 0.90)
    assert not any(a.startswith("(OverOf red_cube") for a in atoms(w)), "35 cm above is out of range"


def test_over_of_names_what_lies_nearest_below_never_the_table_under_it() -> None:
    """The reference's 2 cm minimum gap named the table under a box a fruit was held 1.5 cm above."""
    w = FakeWorld(gripper_closed=True, welded="red_cube")
    w.add("blue_cube", ObjectKind.CUBE, cube_at(0.40, 0.30, 0.505))
    w.add("red_cube", ObjectKind.CUBE, cube_at(0.40, 0.30, 0.55))
    over = [a for a in atoms(w) if a.startswith("(OverOf red_cube")]
    assert over == ["(OverOf red_cube blue_cube)"]
    w.boxes["red_cube"] = cube_at(0.40, 0.30, 0.54)
    got = atoms(w)
    assert not any(a.startswith("(OverOf red_cube") for a in got), "5 mm above, it rests: no OverOf"
    assert "(OnTopOf red_cube blue_cube)" in got


def test_top_drawer_overhanging_the_bottom_handle() -> None:
    w = FakeWorld()
    w.add(
        "bottom_drawer_handle", ObjectKind.DRAWER_HANDLE, box((0.62, 0.154, 0.57), (0.68, 0.17, 0.582)), group="drawer"
    )
    w.add(
        "top_drawer",
        ObjectKind.DRAWER,
        box((0.589, 0.05, 0.651), (0.711, 0.195, 0.773)),
        group="drawer",
        q=0.12,
        joint_range=DRAWER,
    )
    assert "(OnTopOf top_drawer bottom_drawer_handle)" in atoms(w)
    w.boxes["top_drawer"] = box((0.589, 0.17, 0.651), (0.711, 0.315, 0.773))
    w.joints["top_drawer"] = 0.0
    assert "(OnTopOf top_drawer bottom_drawer_handle)" not in atoms(w), "a closed drawer only touches it"
