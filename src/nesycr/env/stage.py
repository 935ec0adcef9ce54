"""The stage every episode is set on: the table, the robot's pedestal and base, the three views.

These are facts of the benchmark (the reference's table and cameras), the same for any
simulator that realises it.
"""

from __future__ import annotations

from dataclasses import dataclass

from nesycr.env.interfaces import WorldView
from nesycr.env.rules import FLOOR_TOP

FLOOR_BOX = ((0.0, -1.0, 0.0), (1.0, 1.0, FLOOR_TOP))
"""The table top, the object named `floor`."""
PEDESTAL_BOX = ((-0.2, -0.2, 0.0), (0.1, 0.2, FLOOR_TOP))
ROBOT_BASE = (0.0, 0.0, FLOOR_TOP)

IMAGE_SIZE = 384
"""Side of every rendered view, in pixels."""
VIEWS: tuple[str, ...] = ("top", "front", "back")
"""The demonstration cameras, in the order every consumer lists them."""


@dataclass(frozen=True)
class CameraSpec:
    name: str
    pos: tuple[float, float, float]
    target: tuple[float, float, float]
    fovy: float


CAMERAS: tuple[CameraSpec, ...] = (
    CameraSpec("top", (0.5, 0.0, 2.5), (0.49, 0.0, 0.0), 25.0),
    CameraSpec("front", (2.0, 0.0, 1.0), (0.0, 0.0, 0.5), 30.0),
    CameraSpec("back", (-1.0, 0.0, 1.0), (1.0, 0.0, 0.5), 30.0),
)


@dataclass(frozen=True)
class OrbitCamera:
    """A camera aimed at `lookat` from `distance` metres, turned `azimuth` degrees about z, raised by `elevation`."""

    name: str
    lookat: tuple[float, float, float]
    distance: float
    azimuth: float
    elevation: float


OVERVIEW = OrbitCamera("overview", (0.45, 0.0, 0.56), 1.5, 205.0, -40.0)
"""The films' free camera: high above the far corner on the robot's left, facing the robot, so the whole
workspace is in view and the arm, standing behind it, hides little of it."""
FILM_CAMERAS: tuple[str, ...] = ("front", OVERVIEW.name)
"""The cameras every film is written from: the reference front view, then the overview."""


def tagged_names(world: WorldView) -> tuple[str, ...]:
    """The objects the tagged views name: every one but the table."""
    return tuple(name for name in world.object_names if name != "floor")
