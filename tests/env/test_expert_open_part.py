"""The expert drops cylinders where nothing overhangs the open drawer.

The boxes are the open bottom drawer of the reference cabinet, measured in a reference
episode: the cabinet and the closed upper drawer (with its handle) stand over the drawer's back.
"""

from __future__ import annotations

import pytest

from nesycr.env.experts.space import open_part

BOXES = {
    "floor": [[0.0, -1.0, 0.0], [1.0, 1.0, 0.5]],
    "bottom_drawer": [[0.589, 0.05, 0.515], [0.711, 0.195, 0.637]],
    "top_drawer": [[0.589, 0.17, 0.651], [0.711, 0.315, 0.773]],
    "drawer_body": [[0.58, 0.17, 0.505], [0.72, 0.33, 0.785]],
    "top_drawer_handle": [[0.62, 0.154, 0.706], [0.68, 0.17, 0.718]],
    "bottom_drawer_handle": [[0.62, 0.034, 0.57], [0.68, 0.05, 0.582]],
    "red_cylinder": [[0.63, 0.08, 0.75], [0.672, 0.122, 0.78]],
    "blue_cylinder": [[0.60, 0.07, 0.52], [0.63, 0.10, 0.55]],
}


class BoxApi:
    def __init__(self) -> None:
        self.boxes = BOXES

    def get_obj_names(self) -> list[str]:
        return list(self.boxes)

    def get_obj_bbox(self, name: str) -> list[list[float]]:
        return [list(corner) for corner in self.boxes[name]]


def test_the_covered_back_of_an_open_drawer_is_left_out() -> None:
    low, high = open_part(BoxApi(), "bottom_drawer", "red_cylinder")  # type: ignore[arg-type]
    assert low == pytest.approx([0.589, 0.05])
    assert high == pytest.approx([0.711, 0.154]), "the upper drawer and then its handle cut the back"


def test_the_held_object_itself_cuts_nothing() -> None:
    """Carried over the drawer's front edge, the cylinder would otherwise cut its own drop spot."""
    boxes = dict(BOXES, red_cylinder=[[0.63, 0.04, 0.75], [0.672, 0.082, 0.78]])
    api = BoxApi()
    api.boxes = boxes
    held_low, _ = open_part(api, "bottom_drawer", "red_cylinder")  # type: ignore[arg-type]
    other_low, _ = open_part(api, "bottom_drawer", "blue_cylinder")  # type: ignore[arg-type]
    assert held_low[1] == pytest.approx(0.05)
    assert other_low[1] == pytest.approx(0.082)
