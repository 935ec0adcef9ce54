"""Relations read at rest: flickers of objects nobody handles are read as their neighbours say, real changes stay."""

from __future__ import annotations

from nesycr.methods.relation_filter import steady_relations
from nesycr.symbolic.atoms import State
from tests.methods.tabletop_demos import atoms, composite_demo, drawer_demo, hinge_demo, pick_place_demo, sweep_demo

ON = "(OnTopOf apple floor)"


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
    lasting = _states((ON,), (ON,), (), (), ())
    assert steady_relations(lasting) == (tuple(lasting), 0)
    held = "(GripperHolding apple)"
    carried = _states((ON,), (ON, "(GripperSurrounding apple)"), (held,), (ON,), (ON,))
    assert steady_relations(carried)[1] == 0


def test_an_object_above_another_without_contact_must_be_held() -> None:
    over = "(OverOf apple toy_box)"
    steady, changed = steady_relations(_states((over,), (over, "(GripperHolding apple)")))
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
    knocked = _states(*[()] * 4, *[(ON,)] * 3, *[()] * 4)
    assert steady_relations(knocked)[1] == 0
