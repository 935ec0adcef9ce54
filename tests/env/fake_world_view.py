"""A WorldView with hand-set boxes, speeds, joints and hand state, for rule tests."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.interfaces import ObjectKind, SceneObject
from nesycr.env.objects import link_aabbs
from nesycr.env.tasks import Task


def box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> np.ndarray:
    return np.array([lo, hi], dtype=float)


def cube_at(x: float, y: float, z_bottom: float, half: float = 0.015) -> np.ndarray:
    return box((x - half, y - half, z_bottom), (x + half, y + half, z_bottom + 2 * half))


FLOOR = box((0.0, -1.0, 0.0), (1.0, 1.0, 0.5))


@dataclass
class FakeWorld:
    embodiment: Embodiment = Embodiment.GRIPPER
    objects: dict[str, SceneObject] = field(default_factory=dict)
    boxes: dict[str, np.ndarray] = field(default_factory=dict)
    speeds: dict[str, float] = field(default_factory=dict)
    joints: dict[str, float] = field(default_factory=dict)
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    hand: set[str] = field(default_factory=set)
    gripper_closed: bool = False
    welded: str | None = None
    grasped_handle: str | None = None
    step_count: int = 0

    def __post_init__(self) -> None:
        if "floor" not in self.objects:
            self.add("floor", ObjectKind.FLOOR, FLOOR)

    def add(
        self,
        name: str,
        kind: ObjectKind,
        aabb: np.ndarray,
        *,
        group: str | None = None,
        joint: str | None = None,
        q: float | None = None,
        joint_range: tuple[float, float] | None = None,
    ) -> FakeWorld:
        self.objects[name] = SceneObject(name, kind, name, (f"{name}/0",), joint, group)
        self.boxes[name] = np.asarray(aabb, dtype=float)
        if q is not None and joint_range is not None:
            self.joints[name] = q
            self.ranges[name] = joint_range
        return self

    @property
    def object_names(self) -> tuple[str, ...]:
        return tuple(self.objects)

    def scene_object(self, name: str) -> SceneObject:
        return self.objects[name]

    def aabb(self, name: str) -> np.ndarray:
        return self.boxes[name].copy()

    def linear_speed(self, name: str) -> float:
        return self.speeds.get(name, 0.0)

    def joint_position(self, name: str) -> float:
        return self.joints[name]

    def joint_range(self, name: str) -> tuple[float, float]:
        return self.ranges[name]

    def in_hand(self, name: str) -> bool:
        return name in self.hand

    @property
    def held(self) -> str | None:
        return self.welded or self.grasped_handle


def from_tasks(tasks: tuple[Task, ...], embodiment: Embodiment = Embodiment.GRIPPER) -> FakeWorld:
    """A world posed as the tasks' layout: every link's analytic AABB, joints at their initial values."""
    world = FakeWorld(embodiment=embodiment)
    for task in tasks:
        for placed in task.placed:
            boxes = link_aabbs(placed)
            for link in placed.root.walk():
                joint = link.joint
                world.add(
                    link.name,
                    link.kind,
                    boxes[link.name],
                    group=placed.group,
                    joint=joint.name if joint else None,
                    q=placed.joint_value(joint) if joint else None,
                    joint_range=joint.range if joint else None,
                )
            for link in placed.root.walk():
                for child in link.children:
                    if child.joint is None and link.joint is not None:
                        world.joints[child.name] = world.joints[link.name]
                        world.ranges[child.name] = world.ranges[link.name]
    return world


def move_into(world: FakeWorld, obj: str, container: str) -> None:
    """Pose `obj` resting on the middle of the container's floor (5 mm above its AABB bottom)."""
    size = world.boxes[obj][1] - world.boxes[obj][0]
    c = world.boxes[container]
    centre = (c[0] + c[1]) / 2
    lo = np.array([centre[0] - size[0] / 2, centre[1] - size[1] / 2, c[0, 2] + 0.005])
    world.boxes[obj] = np.stack([lo, lo + size])
