"""The success checks hold in simulation: objects put where they belong register as placed."""

from __future__ import annotations

import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.config import SubtaskConfig
from nesycr.env.mujoco.scene import build_scene
from nesycr.env.observer import observe
from nesycr.env.rules import CHECK_INTERVAL
from nesycr.env.tasks import Outcome, SubtaskTracker, Task
from tests.env.scene_view import SceneView


def setup(name: str, variant: int, obst: int, multi: int) -> tuple[SceneView, Task]:
    sub = SubtaskConfig(task=name, variant=variant, obst_level=obst, multi_level=multi)
    scene = build_scene([sub], 0, Embodiment.GRIPPER, with_robot=False)
    return SceneView(scene, 100), scene.tasks[0]


def run_checks(view: SceneView, tracker: SubtaskTracker, steps: int) -> Outcome | None:
    for _ in range(steps // CHECK_INTERVAL):
        view.step(CHECK_INTERVAL)
        tracker.update(view)
    return tracker.outcome


def test_cubes_dropped_in_the_toy_box_succeed_in_order() -> None:
    view, task = setup("pick_place", 2, 0, 2)
    tracker = SubtaskTracker(task)
    box = view.aabb("toy_box")
    centre = (box[0] + box[1]) / 2
    grid = [(-1, -1), (-1, 1), (1, -1), (1, 1), (0, 0)]
    for i, cube in enumerate(task.goal_objects):
        dx, dy = grid[i]
        level = 0.6 if i < 4 else 0.64
        view.teleport(cube, (centre[0] + 0.03 * dx, centre[1] + 0.03 * dy, level))
        run_checks(view, tracker, 300)
    assert tracker.outcome is Outcome.FULL_SUCCESS
    got = {str(a) for a in observe(view, embodiment_atom=False)}
    assert all(f"(InsideOf {c} toy_box)" in got for c in task.goal_objects)


def test_a_piece_pushed_off_the_board_lands_in_its_tray() -> None:
    view, task = setup("sweep", 0, 0, 0)
    (piece,) = task.goal_objects
    target = task.container_for(piece)
    direction = np.sign(view.aabb(target).mean(axis=0)[1] - view.aabb(piece).mean(axis=0)[1])
    tracker = SubtaskTracker(task)
    view.slide(piece, (0.0, 0.2 * direction), 300)
    assert run_checks(view, tracker, 900) is Outcome.FULL_SUCCESS
    assert f"(InsideOf {piece} {target})" in {str(a) for a in observe(view, embodiment_atom=False)}


def test_fruits_in_the_hinge_box_with_the_lid_closed() -> None:
    view, task = setup("put_in_hinge", 0, 0, 2)
    tracker = SubtaskTracker(task)
    body = view.aabb("hinge_body")
    c = (body[0] + body[1]) / 2
    spots = [(-0.035, -0.037), (0.035, -0.035), (0.0, 0.04)]
    for fruit, (dx, dy) in zip(task.goal_objects, spots, strict=False):
        view.teleport(fruit, (c[0] + dx, c[1] + dy, body[1, 2] + 0.04))
        view.step(300)
    assert run_checks(view, tracker, 300) is None, "the lid is open"
    view.push("hinge_handle", (-6.0, 0.0, -6.0), 1000)
    assert run_checks(view, tracker, 600) is Outcome.FULL_SUCCESS
    assert tracker.goal_events[-1][0] == "hinge"
    got = {str(a) for a in observe(view, embodiment_atom=False)}
    assert "(Closed hinge_lid)" in got
    assert all(f"(InsideOf {f} hinge_body)" in got for f in task.goal_objects)


def test_cylinder_in_the_bottom_drawer_then_closed() -> None:
    view, task = setup("put_in_prismatic", 0, 0, 1)
    tracker = SubtaskTracker(task)
    drawer = view.aabb("bottom_drawer")
    front = drawer[0, 1] + 0.035
    for i, cyl in enumerate(task.goal_objects):
        view.teleport(cyl, (drawer.mean(axis=0)[0] + 0.03 * (2 * i - 1), front, drawer[0, 2] + 0.05))
        view.step(300)
    assert run_checks(view, tracker, 300) is None, "the drawer is open"
    view.push("bottom_drawer_handle", (0.0, 8.0, 0.0), 600)
    assert run_checks(view, tracker, 300) is Outcome.FULL_SUCCESS
    got = {str(a) for a in observe(view, embodiment_atom=False)}
    assert "(Closed bottom_drawer)" in got
    assert all(f"(InsideOf {c} bottom_drawer)" in got for c in task.goal_objects)
