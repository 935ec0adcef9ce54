"""The layout rules: what every side's initial layout must satisfy, checked without physics.

Four rules, each decided from the layout as data (the placed object trees at their
initial joint values) and the robot's kinematic chain:

* **workspace**: every free object lies inside the area the primitive API accepts
  (`api_rules.FLOOR_AABB`, with `WORKSPACE_MARGIN` to spare), every object on the table;
* **reach**: the tool reaches, pointing down, the grasp point of every free object and the
  centre of every handle, and a point `DROP_HEIGHT` above every container, each pushed
  `REACH_MARGIN` further from the robot's base, at one of the quarter-turn yaws;
* **no interpenetration**: no two parts of different objects overlap by more than
  `PENETRATION` (parts as oriented boxes, a separating-axis test);
* **obstruction**: the obstacles are what the subtask's `obst_level` says (the stack
  height, the closed lid and the fruit on it, the open top drawer over the bottom handle,
  the pieces in the wrong tray).

`layout_problems` lists every broken rule, each naming the rule, the objects and the
numbers; `check_layout` raises the first as a `LayoutError`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.api_rules import FLOOR_AABB
from nesycr.env.config import SubtaskConfig
from nesycr.env.geometry import inside, overlaps_xy, yaw_matrix
from nesycr.env.interfaces import ObjectKind
from nesycr.env.objects import Placed, link_aabbs, link_frames
from nesycr.env.robot.kinematics import PandaChain, tool_rotation
from nesycr.env.rules import CONTAINER_PADS, DEFAULT_PADS
from nesycr.env.stage import FLOOR_BOX, ROBOT_BASE
from nesycr.env.tasks.base import Task
from nesycr.env.tasks.composite import build_tasks
from nesycr.env.tasks.hinge import HingeTask
from nesycr.env.tasks.pick_place import STACK_HEIGHTS, PickPlaceTask
from nesycr.env.tasks.prismatic import DRAWER_VALUES, PrismaticTask
from nesycr.env.tasks.sweep import SweepTask
from nesycr.env.variation import PhysicsScales, physics_scales, vary_tasks
from nesycr.errors import EnvError, MotionError

WORKSPACE_MARGIN = 0.01
REACH_MARGIN = 0.01
DROP_HEIGHT = 0.10
PENETRATION = 0.001
QUARTER_YAWS = (0.0, math.pi / 2, math.pi, -math.pi / 2)
CONTAINERS = frozenset({ObjectKind.TOY_BOX, ObjectKind.CHESS_BOX, ObjectKind.HINGE_BODY, ObjectKind.DRAWER})


class LayoutError(EnvError):
    """A layout that breaks a layout rule: the message names the rule, the objects and the numbers."""


@dataclass(frozen=True)
class _Box:
    """An oriented box: a part of an object in the world."""

    owner: str
    part: str
    centre: np.ndarray
    rot: np.ndarray
    half: np.ndarray


def _parts(placed: Placed) -> Iterator[_Box]:
    frames = link_frames(placed.root, np.asarray(placed.pos, dtype=float), yaw_matrix(placed.yaw), placed, None)
    for link, origin, rot in frames:
        for index, part in enumerate(link.parts):
            size = part.size
            if part.shape == "sphere":
                size = (size[0],) * 3
            elif part.shape == "cylinder":
                size = (size[0], size[0], size[1])
            centre = origin + rot @ np.asarray(part.pos)
            yield _Box(placed.root.name, f"{link.name}/{index}", centre, rot, np.asarray(size, dtype=float))


def _penetrate(a: _Box, b: _Box) -> bool:
    """Separating-axis test of two oriented boxes, each shrunk by PENETRATION: True if they overlap."""
    ha, hb = np.maximum(a.half - PENETRATION, 0.0), np.maximum(b.half - PENETRATION, 0.0)
    axes = [*a.rot.T, *b.rot.T]
    axes += [np.cross(u, v) for u in a.rot.T for v in b.rot.T]
    gap = b.centre - a.centre
    for axis in axes:
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:
            continue
        n = axis / norm
        reach_a = float(np.sum(ha * np.abs(a.rot.T @ n)))
        reach_b = float(np.sum(hb * np.abs(b.rot.T @ n)))
        if abs(float(gap @ n)) > reach_a + reach_b:
            return False
    return True


def _interpenetrations(placed: Sequence[Placed]) -> list[str]:
    boxes = [box for p in placed for box in _parts(p)]
    spans = [np.abs(b.rot) @ b.half for b in boxes]
    problems: list[str] = []
    for i, a in enumerate(boxes):
        for j in range(i + 1, len(boxes)):
            b = boxes[j]
            if a.owner == b.owner or np.any(np.abs(a.centre - b.centre) > spans[i] + spans[j]):
                continue
            if _penetrate(a, b):
                where = f"{np.round(a.centre, 3).tolist()} and {np.round(b.centre, 3).tolist()}"
                problems.append(f"no interpenetration: {a.part} and {b.part} overlap (centres {where})")
    return problems


def _workspace(placed: Sequence[Placed]) -> list[str]:
    problems: list[str] = []
    low, high = FLOOR_AABB[0, :2] + WORKSPACE_MARGIN, FLOOR_AABB[1, :2] - WORKSPACE_MARGIN
    table = np.asarray(FLOOR_BOX, dtype=float)
    for p in placed:
        for name, box in link_aabbs(p).items():
            if p.free and (np.any(box[0, :2] < low) or np.any(box[1, :2] > high)):
                spans = f"x {np.round(box[:, 0], 3).tolist()}, y {np.round(box[:, 1], 3).tolist()}"
                allowed = f"x {np.round([low[0], high[0]], 3).tolist()}, y {np.round([low[1], high[1]], 3).tolist()}"
                problems.append(f"workspace: {name} spans {spans}, outside {allowed}")
            elif np.any(box[0, :2] < table[0, :2]) or np.any(box[1, :2] > table[1, :2]):
                problems.append(f"workspace: {name} hangs over the table's edge ({np.round(box, 3).tolist()})")
    return problems


@lru_cache(maxsize=8)
def _chain(embodiment: Embodiment) -> PandaChain:
    return PandaChain(embodiment, base_pos=ROBOT_BASE)


@lru_cache(maxsize=200_000)
def _reachable(embodiment: Embodiment, target: tuple[float, float, float]) -> bool:
    point = np.asarray(target, dtype=float)
    for yaw in QUARTER_YAWS:
        try:
            _chain(embodiment).ik(point, tool_rotation("down", yaw))
        except MotionError:
            continue
        return True
    return False


def _with_margin(point: np.ndarray) -> tuple[float, float, float]:
    """The point pushed REACH_MARGIN away from the base in the table plane, rounded to 1 mm (cache key)."""
    away = point[:2] - np.asarray(ROBOT_BASE[:2])
    length = float(np.linalg.norm(away))
    shifted = point.copy()
    if length > 1e-9:
        shifted[:2] += REACH_MARGIN * away / length
    x, y, z = (round(float(v), 3) for v in shifted)
    return (x, y, z)


def _reach_targets(placed: Sequence[Placed], embodiment: Embodiment) -> Iterator[tuple[str, np.ndarray]]:
    for p in placed:
        frames = {link.name: link for link, _, _ in link_frames(p.root, np.zeros(3), np.eye(3), p, None)}
        for name, box in link_aabbs(p).items():
            kind = frames[name].kind
            centre = box.mean(axis=0)
            if p.free:
                depth = (box[1, 2] - box[0, 2]) / 2.0 if embodiment is Embodiment.GRIPPER else 0.0
                yield f"grasp {name}", np.array([centre[0], centre[1], box[1, 2] - depth])
            elif kind.is_handle:
                yield f"hold {name}", centre
            elif kind in CONTAINERS:
                yield f"drop above {name}", np.array([centre[0], centre[1], box[1, 2] + DROP_HEIGHT])


def _reach(placed: Sequence[Placed], embodiment: Embodiment) -> list[str]:
    problems: list[str] = []
    for what, point in _reach_targets(placed, embodiment):
        target = _with_margin(point)
        if not _reachable(embodiment, target):
            problems.append(
                f"reach: the {embodiment.value} robot cannot {what} at {list(target)} pointing down "
                f"(with {1000 * REACH_MARGIN:.0f} mm to spare)"
            )
    return problems


def _resting_on(upper: np.ndarray, lower: np.ndarray) -> bool:
    return overlaps_xy(upper, lower) and lower[1, 2] - 0.002 <= upper[0, 2] <= lower[1, 2] + 0.01


def _obstruction(task: Task) -> list[str]:
    level = task.config.obst_level
    boxes = {name: box for p in task.placed for name, box in link_aabbs(p).items()}
    where = f"obstruction ({task.name}, obst_level {level})"
    if isinstance(task, PickPlaceTask):
        want = min(STACK_HEIGHTS[level], len(task.goal_objects))
        have = len(task.stack)
        if (have if have >= 2 else 0) != (want if want >= 2 else 0):
            return [f"{where}: a stack of {want} cubes, found {have}"]
        for below, above in zip(task.stack, task.stack[1:], strict=False):
            if not _resting_on(boxes[above], boxes[below]):
                return [f"{where}: {above} does not rest on {below}"]
    elif isinstance(task, HingeTask):
        if task.lid_starts_closed != (level >= 1):
            return [f"{where}: the lid should start {'closed' if level >= 1 else 'open'}"]
        if (task.fruit_on_lid is not None) != (level >= 2):
            return [f"{where}: a fruit on the lid at level 2 only"]
        if task.fruit_on_lid is not None and not _resting_on(boxes[task.fruit_on_lid], boxes[task.lid]):
            return [f"{where}: {task.fruit_on_lid} does not rest on {task.lid}"]
    elif isinstance(task, PrismaticTask):
        joints = {j: v for p in task.placed for j, v in p.joint_values.items()}
        values = (joints.get("bottom_drawer/joint", 0.0), joints.get("top_drawer/joint", 0.0))
        if values != DRAWER_VALUES[level]:
            return [f"{where}: drawers at {values}, expected {DRAWER_VALUES[level]}"]
        cover, handle = boxes[task.top_drawer], boxes[task.handle]
        overhangs = cover[1, 2] > handle[1, 2] and overlaps_xy(handle, cover, 0.005)
        if overhangs != (level >= 2):
            return [f"{where}: the top drawer {'should' if level >= 2 else 'should not'} overhang {task.handle}"]
    elif isinstance(task, SweepTask):
        for piece in task.misplaced:
            tray = task.right_box if piece.startswith("white") else task.left_box
            low, high = CONTAINER_PADS.get(ObjectKind.CHESS_BOX, DEFAULT_PADS)
            if not inside(boxes[piece], boxes[tray], low, high):
                return [f"{where}: {piece} should start inside the wrong tray {tray}"]
    return []


def layout_problems(tasks: Sequence[Task], embodiment: Embodiment, *, reach: bool = True) -> list[str]:
    """Every broken layout rule of one side (its subtasks, for its robot); empty when the layout is valid."""
    placed = [p for task in tasks for p in task.placed]
    problems = _workspace(placed) + _interpenetrations(placed)
    for task in tasks:
        problems += _obstruction(task)
    if reach:
        problems += _reach(placed, embodiment)
    return problems


def check_layout(tasks: Sequence[Task], embodiment: Embodiment) -> None:
    problems = layout_problems(tasks, embodiment)
    if problems:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise LayoutError(f"invalid layout: {problems[0]}{more}")


@dataclass(frozen=True)
class SideLayout:
    """One side's subtasks placed as its seed says, checked, with the free objects' physics factors."""

    tasks: tuple[Task, ...]
    physics: PhysicsScales


def lay_out(subtasks: Sequence[SubtaskConfig], episode_id: int, embodiment: Embodiment, seed: int) -> SideLayout:
    """The layout of one side: the reference's for seed 0, varied for any other seed; always valid.

    A variation is kept only if it is valid for both robots, so both sides of an episode
    vary alike; the result is checked for this side's robot, and an invalid one raises.
    """
    tasks = build_tasks(subtasks, episode_id)

    def valid(candidate: Sequence[Task]) -> bool:
        return all(not layout_problems(candidate, ee) for ee in Embodiment)

    varied = vary_tasks(tasks, seed, episode_id, valid)
    check_layout(varied, embodiment)
    return SideLayout(varied, physics_scales(varied, seed, episode_id))
