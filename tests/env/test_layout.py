"""The layout rules: every generated layout obeys them, and each rule catches what it names."""

from __future__ import annotations

import dataclasses
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nesycr.embodiment import Embodiment
from nesycr.env.config import SubtaskConfig
from nesycr.env.layout import LayoutError, check_layout, lay_out, layout_problems
from nesycr.env.tasks import build_tasks
from nesycr.env.tasks.base import Task
from nesycr.vocabulary import TASK_NAMES


def random_side(rng: random.Random) -> tuple[tuple[SubtaskConfig, ...], int, Embodiment]:
    tasks = rng.sample(TASK_NAMES, rng.randint(1, 4))
    multi = rng.randrange(3)
    subtasks = tuple(
        SubtaskConfig(task=t, variant=rng.randrange(100_000), obst_level=rng.randrange(3), multi_level=multi)
        for t in tasks
    )
    return subtasks, rng.randrange(100_000), rng.choice(list(Embodiment))


def test_thousands_of_random_layouts_obey_the_rules_but_reach() -> None:
    rng = random.Random(20261218)
    for _ in range(2000):
        subtasks, episode_id, embodiment = random_side(rng)
        problems = layout_problems(build_tasks(subtasks, episode_id), embodiment, reach=False)
        assert not problems, (subtasks, episode_id, problems)


def test_random_layouts_are_within_reach() -> None:
    rng = random.Random(7)
    for _ in range(150):
        subtasks, episode_id, embodiment = random_side(rng)
        problems = layout_problems(build_tasks(subtasks, episode_id), embodiment)
        assert not problems, (subtasks, episode_id, problems)


@settings(max_examples=60, deadline=None)
@given(
    task=st.sampled_from(TASK_NAMES),
    variant=st.integers(0, 10**6),
    obst=st.integers(0, 2),
    multi=st.integers(0, 2),
    episode_id=st.integers(0, 10**6),
    seed=st.integers(0, 50),
)
def test_any_variant_and_seed_lays_out_validly(
    task: str, variant: int, obst: int, multi: int, episode_id: int, seed: int
) -> None:
    sub = SubtaskConfig(task=task, variant=variant, obst_level=obst, multi_level=multi)  # type: ignore[arg-type]
    layout = lay_out((sub,), episode_id, Embodiment.GRIPPER, seed)
    assert not layout_problems(layout.tasks, Embodiment.SUCTION)


def _one(task: str, obst: int = 0, multi: int = 2) -> tuple[Task, ...]:
    return build_tasks((SubtaskConfig(task=task, variant=3, obst_level=obst, multi_level=multi),), 0)  # type: ignore[arg-type]


def _move(tasks: tuple[Task, ...], name: str, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> tuple[Task, ...]:
    task = tasks[0]
    placed = tuple(
        dataclasses.replace(p, pos=(p.pos[0] + dx, p.pos[1] + dy, p.pos[2] + dz)) if p.root.name == name else p
        for p in task.placed
    )
    return (dataclasses.replace(task, placed=placed),)


def test_an_object_outside_the_workspace_is_named() -> None:
    tasks = _move(_one("pick_place"), "red_cube", dx=0.6)
    with pytest.raises(LayoutError, match=r"workspace: red_cube spans x"):
        check_layout(tasks, Embodiment.GRIPPER)


def test_two_objects_in_one_another_are_named() -> None:
    tasks = _one("pick_place")
    first, second = tasks[0].goal_objects[:2]
    by_name = {p.root.name: p for p in tasks[0].placed}
    dx = by_name[second].pos[0] - by_name[first].pos[0]
    dy = by_name[second].pos[1] - by_name[first].pos[1]
    problems = layout_problems(_move(tasks, first, dx=dx, dy=dy), Embodiment.GRIPPER, reach=False)
    assert any(p.startswith("no interpenetration") and first in p and second in p for p in problems)


def test_a_target_out_of_reach_is_named() -> None:
    tasks = _move(_one("sweep"), "right_chess_box", dz=0.9)
    problems = layout_problems(tasks, Embodiment.SUCTION)
    assert any(p.startswith("reach: the suction robot cannot drop above right_chess_box") for p in problems), problems


def test_an_obstacle_that_does_not_obstruct_is_named() -> None:
    tasks = _one("pick_place", obst=2)
    top = tasks[0].stack[-1]  # type: ignore[attr-defined]
    problems = layout_problems(_move(tasks, top, dx=0.1), Embodiment.GRIPPER, reach=False)
    assert any(p.startswith("obstruction (pick_place, obst_level 2)") for p in problems), problems
    hinge = _one("put_in_hinge", obst=2)
    fruit = hinge[0].fruit_on_lid  # type: ignore[attr-defined]
    assert any("does not rest on hinge_lid" in p for p in layout_problems(_move(hinge, fruit, dz=0.2),
                                                                          Embodiment.GRIPPER, reach=False))
