"""Relations read at rest: flickers of objects nobody handles are read as their neighbours say, real changes stay."""

from __future__ import annotations

from nesycr.methods.relation_filter import steady_relations
from nesycr.symbolic.atoms import State
from tests.methods.tabletop_demos import atoms, composite_demo, drawer_demo, hinge_demo, pick_place_demo, sweep_demo

ON = "(OnTopOf apple floor)"
BOX = "(OnTopOf apple hinge_body)"


def _states(*keyframes: tuple[str, ...]) -> list[State]:
    return [frozenset(atoms(*k)) for k in keyframes]


def test_a_clean_demonstration_is_left_as_it_is() -> None:
    for demo in (pick_place_demo(), hinge_demo(), drawer_demo(), sweep_demo(), composite_demo()):
        states = tuple(frozenset(s) for s in demo.states)
        steady, changed = steady_relations(states)
        assert changed == 0 and steady == states


def test_a_missing_or_a_stray_reading_inside_a_rest_is_overruled() -> None:
    gap = _states((ON,), (ON,), (), (ON,), (ON,))
    steady, changed = steady_relations(gap)
    assert changed == 1 and all(atoms(ON) <= s for s in steady)
    stray = _states((), (), ("(InsideOf apple toy_box)",), (), ())
    steady, changed = steady_relations(stray)
    assert changed == 1 and not any(steady)


def test_the_first_and_the_last_keyframe_are_judged_by_their_two_neighbours() -> None:
    steady, _ = steady_relations(_states((), (ON,), (ON,), (ON,)))
    assert atoms(ON) <= steady[0]
    steady, _ = steady_relations(_states((ON,), (ON,), (ON,), ()))
    assert atoms(ON) <= steady[-1]


def test_a_change_that_lasts_or_that_the_robot_made_is_kept() -> None:
    lasting = _states((ON,), (ON,), (BOX,), (BOX,), (BOX,))
    assert steady_relations(lasting) == (tuple(lasting), 0)
    held = "(GripperHolding apple)"
    carried = _states((ON,), (ON, "(GripperSurrounding apple)"), (held,), (ON,), (ON,))
    assert steady_relations(carried)[1] == 0


def test_an_object_above_another_without_contact_must_be_held() -> None:
    over = "(OverOf apple toy_box)"
    steady, changed = steady_relations(_states((ON, over), (over, "(GripperHolding apple)"), (ON,), (ON,)))
    assert changed == 1 and atoms(over) & steady[0] == set() and atoms(over) <= steady[1]


def test_two_misreadings_in_a_row_inside_a_rest_are_read_as_it_says() -> None:
    """10% of relations dropped at random misses one relation in two keyframes in a row in about
    one demonstration in two; read one keyframe at a time, that was the object moving twice."""
    double = _states((ON,), (ON,), (ON,), (), (), (ON,), (ON,), (ON,))
    steady, changed = steady_relations(double)
    assert changed == 2 and all(atoms(ON) <= s for s in steady)
    dense = _states(*[(ON,) if c == "1" else () for c in "1110101101111"])
    steady, changed = steady_relations(dense)
    assert all(atoms(ON) <= s for s in steady)
    # an apple the lid knocked onto the hinged box and, later, off it again: both changes last
    knocked = _states(*[(ON,)] * 4, *[(BOX,)] * 3, *[(ON,)] * 4)
    assert steady_relations(knocked)[1] == 0


HELD = "(GripperHolding apple)"


def test_a_relation_read_in_one_keyframe_while_the_object_is_carried_is_overruled() -> None:
    """Noise=0.1 on affo_high episode 0: the world model learned `MoveRedCylinderIntoOrange`."""
    lift = ("(OnTopOf apple floor)", "(GripperSurrounding apple)")
    carry = _states(
        (ON,), lift, (HELD, ON), (HELD,), (HELD, "(InsideOf apple lemon)"), (HELD, "(OverOf apple toy_box)"),
        ("(InsideOf apple toy_box)",), ("(InsideOf apple toy_box)",),
    )
    steady, changed = steady_relations(carry)
    assert changed == 1 and not any(atoms("(InsideOf apple lemon)") <= s for s in steady)
    assert atoms("(OverOf apple toy_box)") <= steady[5]


def test_a_held_object_touching_where_it_goes_for_one_keyframe_is_kept() -> None:
    """The expert lowers a fruit onto the hinged box's floor, then lets it go into the box."""
    inside = "(InsideOf apple hinge_body)"
    lowered = _states((ON,), (HELD, ON), (HELD,), (HELD, BOX), (inside,), (inside,))
    assert steady_relations(lowered)[1] == 0


def test_a_free_object_read_resting_on_nothing_lies_where_it_lay() -> None:
    """Drop=0.1: three keyframes in a row missing a box's support, which no vote of two neighbours mends."""
    still = "(OnTopOf toy_box floor)"
    missed = _states(*[(still,)] * 4, (), (), (), *[(still,)] * 4)
    steady, changed = steady_relations(missed)
    assert changed == 3 and all(atoms(still) <= s for s in steady)
    # the first keyframe takes what the next one shows; a lid hangs on its joint and stays as read
    first = _states((), (still,), (still,), (still,))
    assert atoms(still) <= steady_relations(first)[0][0]
    lid = _states(*[("(OnTopOf lid body)", "(Closed lid)")] * 3, ("(Open lid)",), ("(Open lid)",), ("(Open lid)",))
    assert steady_relations(lid)[1] == 0


def test_a_stray_reading_does_not_make_a_handle_rest_anywhere() -> None:
    """Noise=0.1 on affo_high episode 1: one reading of a handle on an orange must not spread to every
    later keyframe (the handle rests nowhere in most keyframes, so no support is owed to it)."""
    stray, rest = "(OnTopOf handle orange)", "(OnTopOf orange floor)"
    states = _states(*[(rest,)] * 3, (stray, rest), *[(rest,)] * 4)
    steady, changed = steady_relations(states)
    assert changed == 1 and not any(atoms(stray) <= s for s in steady)


def test_a_held_object_is_over_one_thing() -> None:
    """Noise=0.1 on obst_high episode 1: `MoveGreenCubeOverApple`, the cube read over the apple too."""
    over, stray, inside = "(OverOf apple toy_box)", "(OverOf apple lemon)", "(InsideOf apple toy_box)"
    states = _states((ON,), (HELD, ON), (HELD,), (HELD, over, stray), (inside,), (inside,))
    steady, changed = steady_relations(states)
    assert changed == 1 and atoms(over) <= steady[3] and not atoms(stray) & steady[3]


def test_a_held_handle_is_over_nothing() -> None:
    """Noise=0.1 on vacu_high 1001 of stress grid 4669: `MoveBottomDrawerHandle`, whose only effect was
    a stray `(not (OverOf bottom_drawer_handle left_chess_box))`, refused by the code writer."""
    grip, stray = "(GripperHolding handle)", "(OverOf handle tray)"
    states = _states((ON,), (grip, ON, "(Closed drawer)"), (grip, ON, stray, "(Open drawer)"), (ON, "(Open drawer)"))
    steady, changed = steady_relations(states)
    assert changed == 1 and not any(atoms(stray) <= s for s in steady)


def test_a_handle_rests_on_in_and_over_nothing() -> None:
    """Noise=0.1 on grip_low 4 and four more reference episodes: a wrong relation of a handle in the
    last keyframe, which no neighbour judges, became part of the last step (`Detach...IntoBottomDrawer`)."""
    grip, stray = "(GripperHolding handle)", "(InsideOf handle drawer)"
    overhang = "(OnTopOf drawer handle)"
    states = _states(
        (ON, "(Closed drawer)"), (ON, grip, "(Closed drawer)"), (ON, grip, "(Open drawer)", overhang),
        (ON, "(Open drawer)", overhang, stray),
    )
    steady, changed = steady_relations(states)
    assert changed == 1 and not atoms(stray) & steady[-1] and atoms(overhang) <= steady[-1]


def test_a_run_of_missed_supports_from_the_first_keyframe_takes_the_first_reading_after_it() -> None:
    """Drop=0.1 on obst_medium 0: an orange read on nothing in the first four keyframes."""
    rest = "(OnTopOf orange floor)"
    steady, changed = steady_relations(_states((), (), (), (), *[(rest,)] * 6))
    assert changed == 4 and all(atoms(rest) <= s for s in steady)
