"""Success checks, latching, full vs partial success and goal events, on hand-built poses."""

from __future__ import annotations

from nesycr.env.config import SubtaskConfig
from nesycr.env.tasks import CompositeTracker, Outcome, SubtaskTracker, Task, build_tasks
from tests.env.fake_world_view import FakeWorld, from_tasks, move_into


def tasks_of(*specs: tuple[str, int, int, int], episode: int = 0) -> tuple[Task, ...]:
    return build_tasks([SubtaskConfig(task=t, variant=v, obst_level=o, multi_level=m) for t, v, o, m in specs], episode)


def at(world: FakeWorld, step: int) -> FakeWorld:
    world.step_count = step
    return world


def test_pick_place_full_in_goal_order() -> None:
    (task,) = tasks_of(("pick_place", 1, 0, 0))
    w = from_tasks((task,))
    tr = SubtaskTracker(task)
    assert tr.update(w) is None
    for i, cube in enumerate(task.goal_objects):
        move_into(w, cube, "toy_box")
        outcome = tr.update(at(w, 30 * (i + 1)))
    assert outcome is Outcome.FULL_SUCCESS
    assert tr.goal_events == tuple((c, 30 * (i + 1)) for i, c in enumerate(task.goal_objects))
    assert task.goal_label == task.goal_objects


def test_pick_place_partial_out_of_order() -> None:
    (task,) = tasks_of(("pick_place", 1, 0, 0))
    w = from_tasks((task,))
    tr = SubtaskTracker(task)
    for i, cube in enumerate(reversed(task.goal_objects)):
        move_into(w, cube, "toy_box")
        tr.update(at(w, 30 * (i + 1)))
    assert tr.outcome is Outcome.PARTIAL_SUCCESS
    assert tr.outcome.succeeded


def test_pick_place_refuses_moving_held_or_outside_cubes() -> None:
    (task,) = tasks_of(("pick_place", 1, 0, 0))
    w = from_tasks((task,))
    first = task.goal_objects[0]
    move_into(w, first, "toy_box")
    w.speeds[first] = 0.05
    assert not task.object_placed(w, first), "still moving"
    w.speeds[first] = 0.0
    w.hand, w.gripper_closed = {first}, True
    assert not task.object_placed(w, first), "held with the gripper closed"
    w.gripper_closed = False
    assert task.object_placed(w, first), "in the open hand, at rest, inside: placed"
    w.boxes[first] = w.boxes[first] + [0.0, 0.3, 0.0]
    assert not task.object_placed(w, first)


def test_satisfaction_latches_and_pending_fails_at_the_end() -> None:
    (task,) = tasks_of(("pick_place", 1, 0, 0))
    w = from_tasks((task,))
    tr = SubtaskTracker(task)
    first = task.goal_objects[0]
    saved = w.boxes[first].copy()
    move_into(w, first, "toy_box")
    tr.update(at(w, 30))
    w.boxes[first] = saved
    tr.update(at(w, 60))
    assert tr.goal_events == ((first, 30),)
    assert tr.finalize() is Outcome.FAIL
    assert tr.update(w) is Outcome.FAIL


def test_sweep_needs_the_right_colour_and_ignores_order() -> None:
    (task,) = tasks_of(("sweep", 2, 0, 1))
    w = from_tasks((task,))
    white = next(p for p in task.goal_objects if p.startswith("white"))
    black = next(p for p in task.goal_objects if p.startswith("black"))
    move_into(w, white, "right_chess_box")
    assert not task.object_placed(w, white)
    move_into(w, white, "left_chess_box")
    assert task.object_placed(w, white)
    move_into(w, black, "right_chess_box")
    tr = SubtaskTracker(task)
    for piece in reversed(task.goal_objects):
        move_into(w, piece, task.container_for(piece))
    assert tr.update(at(w, 30)) is Outcome.FULL_SUCCESS


def test_hinge_waits_for_the_lid_and_records_the_closing_step() -> None:
    (task,) = tasks_of(("put_in_hinge", 0, 0, 1))
    w = from_tasks((task,))
    tr = SubtaskTracker(task)
    for i, fruit in enumerate(task.goal_objects):
        move_into(w, fruit, "hinge_body")
        assert tr.update(at(w, 30 * (i + 1))) is None, "the lid is still open"
    w.joints["hinge_lid"] = -0.3
    assert tr.update(at(w, 90)) is None, "-0.3 rad is not closed"
    w.joints["hinge_lid"] = -0.78
    assert tr.update(at(w, 120)) is Outcome.FULL_SUCCESS
    assert tr.goal_events[-1] == ("hinge", 120)
    assert task.goal_label == (*task.goal_objects, "hinge")


def test_hinge_goal_counts_when_the_lid_starts_closed() -> None:
    (task,) = tasks_of(("put_in_hinge", 0, 1, 0))
    assert task.lid_starts_closed
    w = from_tasks((task,))
    tr = SubtaskTracker(task)
    assert tr.update(at(w, 30)) is None, "closed but empty"
    w.joints["hinge_lid"] = 0.785
    (fruit,) = task.goal_objects
    move_into(w, fruit, "hinge_body")
    assert tr.update(at(w, 60)) is None
    w.joints["hinge_lid"] = -0.785
    assert tr.update(at(w, 90)) is Outcome.FULL_SUCCESS
    assert tr.goal_events == ((fruit, 60), ("hinge", 90))


def test_prismatic_uses_the_shared_closed_rule() -> None:
    (task,) = tasks_of(("put_in_prismatic", 0, 0, 0))
    w = from_tasks((task,))
    (cyl,) = task.goal_objects
    tr = SubtaskTracker(task)
    move_into(w, cyl, "bottom_drawer")
    assert tr.update(at(w, 30)) is None, "drawer open at 0.12"
    w.joints["bottom_drawer"] = 0.03
    assert tr.update(at(w, 60)) is None, "3 cm out is not closed for the observer either"
    w.joints["bottom_drawer"] = 0.01
    assert tr.update(at(w, 90)) is Outcome.FULL_SUCCESS
    assert tr.goal_events == ((cyl, 30), ("bottom_drawer", 90))
    move_into(w, cyl, "drawer_body")
    w.boxes[cyl][:, 2] += 0.3
    assert not task.object_placed(w, cyl)


def test_composite_resolution_order_and_goal_sequence() -> None:
    tasks = tasks_of(("put_in_prismatic", 0, 0, 0), ("pick_place", 1, 0, 0), episode=4)
    w = from_tasks(tasks)
    tracker = CompositeTracker(tasks)
    prismatic, pick = tasks
    for i, cube in enumerate(pick.goal_objects):
        move_into(w, cube, "toy_box")
        tracker.update(at(w, 30 * (i + 1)))
    (cyl,) = prismatic.goal_objects
    move_into(w, cyl, "bottom_drawer")
    tracker.update(at(w, 120))
    assert not tracker.done
    w.joints["bottom_drawer"] = 0.0
    assert tracker.update(at(w, 150))
    assert tracker.resolved == (("pick_place", Outcome.FULL_SUCCESS), ("put_in_prismatic", Outcome.FULL_SUCCESS))
    assert tracker.goal_label == (cyl, "bottom_drawer", *pick.goal_objects)
    assert tracker.goal_sequence == (*pick.goal_objects, cyl, "bottom_drawer")


def test_composite_finalize_fails_pending_after_resolved() -> None:
    tasks = tasks_of(("sweep", 0, 0, 0), ("pick_place", 1, 0, 0))
    w = from_tasks(tasks)
    tracker = CompositeTracker(tasks)
    (piece,) = tasks[0].goal_objects
    move_into(w, piece, tasks[0].container_for(piece))
    tracker.update(at(w, 30))
    assert tracker.finalize() == (("sweep", Outcome.FULL_SUCCESS), ("pick_place", Outcome.FAIL))
    assert tracker.results == (Outcome.FULL_SUCCESS, Outcome.FAIL)
