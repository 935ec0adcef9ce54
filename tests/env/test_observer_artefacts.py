"""Artefacts the observer used to report mid-motion, each a case that must not come back (#11).

A person looking at the scene at rest would not say a lid that left its seat but never
swung up is "neither open nor closed", nor that a handle swung over a fruit rests on it.
"""

from __future__ import annotations

from nesycr.env.interfaces import ObjectKind
from nesycr.env.observer import observe
from tests.env.fake_world_view import FakeWorld, box, cube_at

HINGE = (-0.785, 0.8)
"""The lid's joint range: Closed up to progress 0.3 (q <= -0.31), Open from 0.7 (q >= 0.32)."""
AJAR = 0.0
"""Half way: neither threshold."""


def _lid(q: float) -> FakeWorld:
    w = FakeWorld()
    w.add("hinge_body", ObjectKind.HINGE_BODY, box((0.6, 0.1, 0.505), (0.75, 0.25, 0.585)), group="hinge")
    w.add("hinge_lid", ObjectKind.HINGE_LID, box((0.6, 0.1, 0.585), (0.75, 0.25, 0.595)), q=q, joint_range=HINGE)
    return w


def _joint(state: frozenset[object]) -> set[str]:
    return {str(a) for a in state if str(a).startswith(("(Open", "(Closed"))}


def test_a_lid_that_left_closed_but_never_reached_open_is_still_closed() -> None:
    closed = observe(_lid(-0.785), embodiment_atom=False)
    assert _joint(closed) == {"(Closed hinge_lid)"}
    assert _joint(observe(_lid(AJAR), embodiment_atom=False, previous=closed)) == {"(Closed hinge_lid)"}


def test_an_open_lid_that_sagged_part_way_is_still_open() -> None:
    opened = observe(_lid(0.8), embodiment_atom=False)
    assert _joint(opened) == {"(Open hinge_lid)"}
    assert _joint(observe(_lid(AJAR), embodiment_atom=False, previous=opened)) == {"(Open hinge_lid)"}


def test_hysteresis_still_lets_the_thresholds_switch_the_reading() -> None:
    opened = observe(_lid(0.8), embodiment_atom=False)
    assert _joint(observe(_lid(-0.785), embodiment_atom=False, previous=opened)) == {"(Closed hinge_lid)"}


def test_without_a_previous_reading_a_lid_half_way_is_neither() -> None:
    assert _joint(observe(_lid(AJAR), embodiment_atom=False)) == set()


def test_a_handle_swung_over_a_fruit_neither_rests_on_it_nor_is_inside_it() -> None:
    w = FakeWorld()
    w.add("apple", ObjectKind.FRUIT, cube_at(0.5, 0.0, 0.505, half=0.03))
    for bottom in (0.545, 0.565):
        low, high = (0.49, -0.01, bottom), (0.51, 0.01, bottom + 0.01)
        w.add("hinge_handle", ObjectKind.HINGE_HANDLE, box(low, high), group="hinge")
        state = {str(a) for a in observe(w, embodiment_atom=False)}
        assert not any(a.startswith(("(OnTopOf hinge_handle", "(InsideOf hinge_handle")) for a in state), state


def test_a_toppled_piece_is_not_inside_the_piece_it_leans_on() -> None:
    w = FakeWorld()
    w.add("black_knight", ObjectKind.PIECE, box((0.48, -0.02, 0.505), (0.52, 0.02, 0.575)))
    w.add("black_bishop", ObjectKind.PIECE, box((0.485, -0.015, 0.51), (0.515, 0.015, 0.56)))
    assert not any(str(a).startswith("(InsideOf black_bishop") for a in observe(w, embodiment_atom=False))


def test_a_lid_closed_on_a_fruit_does_not_rest_on_it_but_a_fruit_on_a_lid_does() -> None:
    w = _lid(-0.785)
    w.add("apple", ObjectKind.FRUIT, cube_at(0.675, 0.175, 0.595, half=0.03))
    state = {str(a) for a in observe(w, embodiment_atom=False)}
    assert "(OnTopOf apple hinge_lid)" in state
    w2 = FakeWorld()
    w2.add("orange", ObjectKind.FRUIT, cube_at(0.675, 0.175, 0.505, half=0.03))
    w2.add("hinge_lid", ObjectKind.HINGE_LID, box((0.6, 0.1, 0.565), (0.75, 0.25, 0.575)), q=-0.785, joint_range=HINGE)
    assert not any(str(a).startswith("(OnTopOf hinge_lid") for a in observe(w2, embodiment_atom=False))
