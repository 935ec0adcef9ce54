"""Drops go where nothing overhangs the container: the code writer's helper and the expert's rule agree.

The scene is the open bottom drawer of the reference cabinet (boxes measured in a reference
episode): the cabinet and the closed upper drawer's handle stand above the drawer's back.
"""

from __future__ import annotations

from typing import Any

import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.experts.space import open_part
from nesycr.reasoning.offline.codegen_helpers import HELPERS, helper_source

BOXES = {
    "floor": [[0.0, -1.0, 0.0], [1.0, 1.0, 0.5]],
    "bottom_drawer": [[0.589, 0.05, 0.515], [0.711, 0.195, 0.637]],
    "drawer_body": [[0.58, 0.17, 0.505], [0.72, 0.33, 0.785]],
    "top_drawer_handle": [[0.62, 0.154, 0.706], [0.68, 0.17, 0.718]],
    "bottom_drawer_handle": [[0.62, 0.034, 0.57], [0.68, 0.05, 0.582]],
    "red_cylinder": [[0.63, 0.08, 0.75], [0.672, 0.122, 0.78]],
    "blue_cylinder": [[0.60, 0.07, 0.52], [0.63, 0.10, 0.55]],
}


class FakeApi:
    def get_obj_names(self) -> list[str]:
        return list(BOXES)

    def get_obj_bbox(self, name: str) -> list[list[float]]:
        return [list(corner) for corner in BOXES[name]]

    def get_obj_size(self, name: str) -> list[float]:
        low, high = BOXES[name]
        return [h - lo for lo, h in zip(low, high, strict=True)]

    def get_obj_pos(self, name: str) -> list[float]:
        low, high = BOXES[name]
        return [(lo + h) / 2 for lo, h in zip(low, high, strict=True)]

    def get_empty_floor_xy(self, name: str) -> list[float]:
        raise AssertionError("the drawer is not the table")


def _program_helpers() -> dict[str, Any]:
    api = FakeApi()
    scope: dict[str, Any] = {name: getattr(api, name) for name in dir(api) if name.startswith("get_")}
    for name in HELPERS:
        exec(helper_source(name, Embodiment.GRIPPER), scope)
    return scope


def test_the_covered_back_of_an_open_drawer_is_left_out() -> None:
    low, high = _program_helpers()["open_part"]("bottom_drawer", "red_cylinder")
    assert low == pytest.approx([0.589, 0.05])
    assert high == pytest.approx([0.711, 0.154]), "the cabinet and then the upper handle cut the back"


def test_the_expert_and_the_code_writer_agree() -> None:
    helpers = _program_helpers()
    for container in ("bottom_drawer", "drawer_body"):
        expert_low, expert_high = open_part(FakeApi(), container, "red_cylinder")
        program_low, program_high = helpers["open_part"](container, "red_cylinder")
        assert [*expert_low, *expert_high] == pytest.approx([*program_low, *program_high])


@pytest.mark.parametrize("slot", range(8))
def test_every_drop_slot_keeps_the_held_cylinder_clear_of_the_overhang(slot: int) -> None:
    x, y, z = _program_helpers()["drop_position"]("red_cylinder", "bottom_drawer", slot)
    radius = 0.021  # half the box of a cylinder turned 45 degrees, as the reference draws them
    assert 0.589 + radius <= x <= 0.711 - radius
    assert 0.05 + radius <= y <= 0.154 - radius, f"slot {slot} drops at y {y:.3f}, under the upper handle"
    assert z > 0.637
