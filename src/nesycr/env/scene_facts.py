"""The geometry a code writer must decide on and cannot read from the Perception API.

The API gives every object's box, but not how a lid or a drawer moves: which line a lid
turns about, how far its handle swings from it, which way a drawer slides out and how far.
A program that guesses these drags a handle off its arc or out of reach. So the code stage
is told them, for the target scene as it is at reset, in the API's own units and frame.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from nesycr.env.interfaces import ObjectKind, WorldView
from nesycr.env.rules import CLOSED_FRACTION, OPEN_FRACTION, progress

MOVING_PARTS = (ObjectKind.HINGE_LID, ObjectKind.DRAWER)


def _vec(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{round(float(x), 3) + 0.0:.3f}" for x in v) + "]"


def _direction(v: np.ndarray) -> str:
    """A unit vector in the API's words: +x away from the robot, 'left' is -y, 'right' is +y."""
    words = {0: ("front (+x)", "back (-x)"), 1: ("right (+y)", "left (-y)"), 2: ("up (+z)", "down (-z)")}
    axis = int(np.argmax(np.abs(v)))
    return words[axis][0 if v[axis] > 0 else 1]


def _reading(q: float, joint_range: tuple[float, float]) -> str:
    share = progress(q, joint_range)
    if share <= CLOSED_FRACTION:
        return "closed"
    if share >= OPEN_FRACTION:
        return "open"
    return "partly open"


def scene_facts(world: WorldView, name: Callable[[str], str] = str) -> str:
    """One paragraph per lid or drawer of the scene; '' when it has none. `name` maps each object's
    name to the one the program uses (aliases when names are hidden)."""
    handles = {world.scene_object(n).joint: n for n in world.object_names if world.scene_object(n).kind.is_handle}
    lines = []
    for part in world.object_names:
        obj = world.scene_object(part)
        if obj.kind not in MOVING_PARTS:
            continue
        anchor, axis = world.joint_frame(part)
        low, high = world.joint_range(part)
        q = world.joint_position(part)
        handle = handles.get(obj.joint)
        now = f"now {_reading(q, (low, high))}"
        if obj.kind is ObjectKind.HINGE_LID:
            lines.append(
                f"- {name(part)}: a lid on a hinge through {_vec(anchor)} along {_vec(axis)}; it turns through "
                f"{np.degrees(high - low):.0f} degrees from closed to open, lifting its free edge; {now}."
            )
            if handle is not None:
                centre = world.aabb(handle).mean(axis=0)
                offset = centre - anchor
                radius = float(np.linalg.norm(offset - np.dot(offset, axis) * axis))
                lines.append(
                    f"- {name(handle)}: at {_vec(centre)}, {radius:.3f} m from the hinge line, so the lid moves it "
                    "on a circle of that radius about the hinge; a straight pull leaves the circle."
                )
        else:
            lines.append(
                f"- {name(part)}: a drawer that slides out {_direction(axis)}, by {high - low:.3f} m from closed to "
                f"fully open; {now}."
            )
            if handle is not None:
                centre = world.aabb(handle).mean(axis=0)
                lines.append(f"- {name(handle)}: at {_vec(centre)}; it moves with the drawer, along the same line.")
    if lines:
        lines.append(
            f"A lid or drawer counts as closed within {CLOSED_FRACTION:.0%} of its travel from the closed end, "
            f"and as open from {OPEN_FRACTION:.0%} of it."
        )
    return "\n".join(lines)
