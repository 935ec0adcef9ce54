"""The geometric notions of the benchmark, each decided by exactly one rule.

The state observer and the success checks both read these, so "the drawer is closed" or
"the cube is in the box" can never be true for one and false for the other (the reference
used 0.1 m vs 0.04 m for a closed drawer). Numbers follow the reference observer except
where a single value had to be chosen for a notion the reference decided twice:

* closed / open: progress along the joint range <= 0.2 is closed, >= 0.7 is open, in
  between neither (hinge: closed for q <= -0.468 rad; drawer: closed for travel <= 0.025 m);
* inside: the observer's per-container pads, also used by every success check;
* at rest: linear speed <= 0.02 m/s, required by every success check;
* xy overlap: more than 5 mm on both axes, for OverOf, the drawer-overhang atom and the
  primitive API's "covered" test.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from nesycr.env.geometry import inside
from nesycr.env.interfaces import ObjectKind, WorldView

FLOOR_TOP = 0.5
"""Height of the table top (the `floor` box), on which every subtask is grounded."""
CHECK_INTERVAL = 30
"""Simulation steps between two success checks, during any stepping, as in the reference."""
STACK_TOLERANCE = 0.004
"""A cube rests on another when their footprints overlap by more than this and its bottom is above the other's."""

CLOSED_FRACTION = 0.2
OPEN_FRACTION = 0.7
REST_SPEED = 0.02
XY_TOLERANCE = 0.005
GROUND_CLEARANCE = 0.005
"""Layout: a grounded object's AABB bottom sits this far above its support's AABB top."""

ON_TOP_MIN_OVERLAP = 0.002
ON_TOP_GAP = (-0.003, 0.01)
ON_TOP_BELOW_TOLERANCE = 0.01
OVER_GAP = (ON_TOP_GAP[1], 0.30)
"""A held object is over what lies nearest below it, from where resting on it ends (the reference
starts at 2 cm, so a fruit held 1.5 cm above the hinged box was "over" the table beneath)."""

Pads = tuple[tuple[float, float, float], tuple[float, float, float]]
DEFAULT_PADS: Pads = ((0.01, 0.01, 0.01), (0.01, 0.01, 0.02))
CONTAINER_PADS: Mapping[ObjectKind, Pads] = {
    ObjectKind.HINGE_BODY: ((0.02, 0.02, 0.02), (0.02, 0.02, 0.05)),
    ObjectKind.TOY_BOX: ((0.02, 0.02, 0.01), (0.02, 0.02, 0.05)),
    ObjectKind.CHESS_BOX: ((0.01, 0.01, 0.01), (0.01, 0.01, 0.05)),
}


def progress(q: float, joint_range: tuple[float, float]) -> float:
    """How far along its range a joint is, 0 at the closed end (the range's low end)."""
    lo, hi = joint_range
    return float(np.clip((q - lo) / (hi - lo), 0.0, 1.0))


def is_closed(q: float, joint_range: tuple[float, float]) -> bool:
    return progress(q, joint_range) <= CLOSED_FRACTION


def is_open(q: float, joint_range: tuple[float, float]) -> bool:
    return progress(q, joint_range) >= OPEN_FRACTION


def joint_closed(world: WorldView, name: str) -> bool:
    return is_closed(world.joint_position(name), world.joint_range(name))


def joint_open(world: WorldView, name: str) -> bool:
    return is_open(world.joint_position(name), world.joint_range(name))


def pads_for(kind: ObjectKind) -> Pads:
    return CONTAINER_PADS.get(kind, DEFAULT_PADS)


def inside_aabb(inner: np.ndarray, outer: np.ndarray, container_kind: ObjectKind) -> bool:
    low, high = pads_for(container_kind)
    return inside(inner, outer, low, high)


def is_inside(world: WorldView, obj: str, container: str) -> bool:
    """InsideOf as the observer decides it, with the container's pads."""
    return inside_aabb(world.aabb(obj), world.aabb(container), world.scene_object(container).kind)


def at_rest(world: WorldView, name: str) -> bool:
    return world.linear_speed(name) <= REST_SPEED


def held_closed(world: WorldView, name: str) -> bool:
    """In the hand with the gripper closed (or the vacuum on): a goal object there is not placed."""
    return world.gripper_closed and world.in_hand(name)


def placed_in(world: WorldView, obj: str, container: str) -> bool:
    """The success test for one goal object: inside its container, at rest, not held."""
    return is_inside(world, obj, container) and at_rest(world, obj) and not held_closed(world, obj)
