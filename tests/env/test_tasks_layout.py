"""Layouts follow the reference's counts, names, RNG call order and placement rules."""

from __future__ import annotations

import itertools
import math
import random
from pathlib import Path

import numpy as np
import pytest

from nesycr.env.config import SubtaskConfig, load_config_dir
from nesycr.env.objects import COLOURS, assembly_aabb, link_aabbs, root_aabb
from nesycr.env.rules import GROUND_CLEARANCE
from nesycr.env.tasks import HingeTask, PickPlaceTask, PrismaticTask, SweepTask, build_tasks
from nesycr.env.tasks.composite import HIGH_OFFSETS, LOW_OFFSETS, composite_offsets
from nesycr.env.tasks.hinge import build_hinge
from nesycr.env.tasks.pick_place import build_pick_place
from nesycr.env.tasks.prismatic import build_prismatic
from nesycr.env.tasks.sweep import build_sweep
from nesycr.errors import ConfigError


def sub(task: str, variant: int = 0, obst: int = 0, multi: int = 0) -> SubtaskConfig:
    return SubtaskConfig(task=task, variant=variant, obst_level=obst, multi_level=multi)


@pytest.mark.parametrize("variant", range(5))
@pytest.mark.parametrize("multi", range(3))
def test_pick_place_names_follow_the_rng_order(variant: int, multi: int) -> None:
    task = build_pick_place(sub("pick_place", variant, 0, multi), (0.35, 0.2))
    rng = random.Random(variant)
    rng.shuffle(list(range(5)))
    colours = list(COLOURS)
    rng.shuffle(colours)
    n = (3, 4, 5)[multi]
    assert task.goal_objects == tuple(f"{c}_cube" for c in colours[:n])
    assert task.object_names == ("toy_box", *task.goal_objects)
    for p in task.placed[1:]:
        assert root_aabb(p)[0, 2] == pytest.approx(0.5 + GROUND_CLEARANCE)
        assert abs(p.yaw) <= math.radians(45.0)
        centre = np.asarray(p.pos[:2]) - (0.40, 0.1)
        assert np.linalg.norm(centre) == pytest.approx(0.05)


@pytest.mark.parametrize(("obst", "multi", "height"), [(1, 0, 2), (2, 0, 3), (2, 2, 3), (0, 2, 0)])
def test_pick_place_stacks(obst: int, multi: int, height: int) -> None:
    task = build_pick_place(sub("pick_place", 3, obst, multi), (0.35, -0.2))
    assert len(task.stack) == height
    chosen = sorted(random.Random(3).sample(range(len(task.goal_objects)), height)) if height else []
    assert task.stack == tuple(task.goal_objects[i] for i in chosen)
    by_name = {p.root.name: p for p in task.placed}
    for below, above in zip(task.stack, task.stack[1:], strict=False):
        assert by_name[above].pos[:2] == by_name[below].pos[:2]
        gap = root_aabb(by_name[above])[0, 2] - root_aabb(by_name[below])[1, 2]
        assert gap == pytest.approx(GROUND_CLEARANCE)
    if height:
        assert task.covering(task.stack[0]) == tuple(reversed(task.stack[1:]))
        assert task.covering(task.stack[-1]) == ()


@pytest.mark.parametrize("variant", range(6))
@pytest.mark.parametrize("multi", range(3))
def test_sweep_pieces(variant: int, multi: int) -> None:
    task = build_sweep(sub("sweep", variant, 0, multi), (0.35, 0.2))
    n = multi + 1
    assert len(task.goal_objects) == n == len(set(task.goal_objects))
    if n >= 2:
        assert any(p.startswith("white") for p in task.goal_objects)
        assert any(p.startswith("black") for p in task.goal_objects)
    assert task.object_names[:3] == ("board", "right_chess_box", "left_chess_box")
    xs = sorted(p.pos[0] for p in task.placed[3:])
    assert xs == pytest.approx([0.35 - 0.085 + 0.17 * (i + 0.5) / n for i in range(n)])
    assert not task.ordered


def test_sweep_obstacles_put_pieces_in_the_wrong_tray() -> None:
    one = build_sweep(sub("sweep", 1, 1, 2), (0.35, 0.2))
    (wrong,) = one.misplaced
    right_y = 0.2 + 0.087 if wrong.startswith("white") else 0.2 - 0.087
    placed = {p.root.name: p for p in one.placed}
    assert placed[wrong].pos[1:] == pytest.approx((right_y, 0.52))
    two = build_sweep(sub("sweep", 1, 2, 2), (0.35, 0.2))
    colours = sorted(p.split("_")[0] for p in two.misplaced)
    assert colours == ["black", "white"]


def test_hinge_layout_and_reflection() -> None:
    plain = build_hinge(sub("put_in_hinge", 2, 0, 2), (0.65, 0.2))
    mirrored = build_hinge(sub("put_in_hinge", 2, 0, 2), (0.65, -0.2))
    assert isinstance(plain, HingeTask)
    assert plain.placed[0].pos[:2] == pytest.approx((0.65, 0.18))
    assert mirrored.placed[0].pos[:2] == pytest.approx((0.65, -0.18))
    assert mirrored.reflected and not plain.reflected
    assert plain.goal_objects == mirrored.goal_objects
    for a, b in zip(plain.placed[1:], mirrored.placed[1:], strict=True):
        assert a.pos[0] == pytest.approx(0.51) == b.pos[0]
        assert b.yaw - a.yaw == pytest.approx(math.pi)
    assert plain.object_names[:3] == ("hinge_body", "hinge_lid", "hinge_handle")
    assert not plain.lid_starts_closed and plain.fruit_on_lid is None


def test_hinge_obstacles_close_the_lid_and_load_it() -> None:
    task = build_hinge(sub("put_in_hinge", 1, 2, 1), (0.65, 0.2))
    box = task.placed[0]
    assert box.joint_values == {"hinge_lid/joint": -0.785}
    assert task.fruit_on_lid == random.Random(1).choice(task.goal_objects)
    fruit = next(p for p in task.placed if p.root.name == task.fruit_on_lid)
    lid_top = link_aabbs(box)["hinge_lid"][1, 2]
    assert root_aabb(fruit)[0, 2] == pytest.approx(lid_top + GROUND_CLEARANCE)
    assert lid_top == pytest.approx(assembly_aabb(box)[1, 2])


@pytest.mark.parametrize(("obst", "bottom", "top"), [(0, 0.12, 0.0), (1, 0.0, 0.0), (2, 0.0, 0.12)])
def test_prismatic_drawers_per_obstacle_level(obst: int, bottom: float, top: float) -> None:
    task = build_prismatic(sub("put_in_prismatic", 0, obst, 2), (0.65, 0.2))
    assert isinstance(task, PrismaticTask)
    assert task.placed[0].joint_values == {"bottom_drawer/joint": bottom, "top_drawer/joint": top}
    assert task.object_names[:5] == (
        "drawer_body",
        "bottom_drawer",
        "bottom_drawer_handle",
        "top_drawer",
        "top_drawer_handle",
    )
    for p in task.placed[1:]:
        assert p.pos[2] == 0.815
        assert np.hypot(p.pos[0] - 0.65, p.pos[1] - 0.25) == pytest.approx(0.055)


def test_prismatic_reflection_turns_the_cabinet() -> None:
    plain = build_prismatic(sub("put_in_prismatic", 0, 0, 0), (0.65, 0.2))
    mirrored = build_prismatic(sub("put_in_prismatic", 0, 0, 0), (0.65, -0.2))
    assert (plain.open_direction, plain.close_direction) == ("left", "right")
    assert (mirrored.open_direction, mirrored.close_direction) == ("right", "left")
    assert mirrored.placed[0].pos[:2] == pytest.approx((0.65, -0.25))
    assert mirrored.placed[0].yaw == pytest.approx(math.radians(270))
    open_plain = link_aabbs(plain.placed[0])["bottom_drawer"]
    open_mirrored = link_aabbs(mirrored.placed[0])["bottom_drawer"]
    assert open_plain[0, 1] < 0.2 - 0.03 + 1e-9, "opens toward -y"
    assert open_mirrored[1, 1] > -0.2 + 0.03 - 1e-9, "opens toward +y"


def test_drawer_travel_is_085_of_the_drawer_depth() -> None:
    task = build_prismatic(sub("put_in_prismatic", 0, 1, 0), (0.65, 0.2))
    closed = link_aabbs(task.placed[0])["bottom_drawer"]
    assert 0.85 * (closed[1, 1] - closed[0, 1]) == pytest.approx(0.123, abs=0.002)


def test_composite_offsets() -> None:
    subs = [sub("pick_place"), sub("put_in_hinge"), sub("sweep"), sub("put_in_prismatic")]
    for episode in range(10):
        offsets = composite_offsets(subs, episode)
        assert {offsets[0], offsets[2]} == set(LOW_OFFSETS)
        assert {offsets[1], offsets[3]} == set(HIGH_OFFSETS)
        assert composite_offsets(subs, episode) == offsets
    rng = random.Random(7)
    low, high = list(LOW_OFFSETS), list(HIGH_OFFSETS)
    rng.shuffle(low)
    rng.shuffle(high)
    assert composite_offsets(subs, 7) == (low[0], high[0], low[1], high[1])
    only_far = composite_offsets([sub("put_in_hinge"), sub("pick_place")], 3)
    assert only_far[0] in HIGH_OFFSETS and only_far[1] in LOW_OFFSETS


def test_composite_refuses_duplicate_subtasks() -> None:
    with pytest.raises(ConfigError, match="repeat"):
        build_tasks([sub("sweep"), sub("sweep", 1)], 0)


def test_layouts_are_deterministic() -> None:
    subs = [sub(t, 2, 1, 2) for t in ("pick_place", "sweep", "put_in_hinge", "put_in_prismatic")]
    first, second = build_tasks(subs, 5), build_tasks(subs, 5)
    assert [p.pos for t in first for p in t.placed] == [p.pos for t in second for p in t.placed]
    assert [type(t) for t in first] == [PickPlaceTask, SweepTask, HingeTask, PrismaticTask]


OFFICIAL = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"
WORKSPACE_XY = ((0.11, -0.60), (0.73, 0.61))


@pytest.mark.skipif(not OFFICIAL.is_dir(), reason="../shared/benchmark/official-configs missing")
def test_every_official_side_lays_out_without_collisions() -> None:
    """All 440 sides build; objects of different assemblies never intersect, except a piece
    spawned inside the wrong tray; every movable object starts inside the workspace."""
    lo, hi = np.array(WORKSPACE_XY[0]), np.array(WORKSPACE_XY[1])
    sides = 0
    for config in load_config_dir(OFFICIAL):
        for ep in config.episodes:
            for subtasks in (ep.source_subtasks, ep.target_subtasks):
                tasks = build_tasks(subtasks, ep.episode_id)
                sides += 1
                boxes, owner, kinds = {}, {}, {}
                for task in tasks:
                    for placed in task.placed:
                        for name, aabb in link_aabbs(placed).items():
                            boxes[name], owner[name] = aabb, placed.group or placed.root.name
                        for link in placed.root.walk():
                            kinds[link.name] = link.kind
                allowed = {
                    (p, b)
                    for t in tasks
                    if isinstance(t, SweepTask)
                    for p in t.misplaced
                    for b in (t.left_box, t.right_box)
                }
                for a, b in itertools.combinations(boxes, 2):
                    if owner[a] == owner[b] or (a, b) in allowed or (b, a) in allowed:
                        continue
                    overlap = np.minimum(boxes[a][1], boxes[b][1]) - np.maximum(boxes[a][0], boxes[b][0])
                    assert not np.all(overlap > 1e-6), f"{config.name} ep {ep.episode_id}: {a} meets {b}"
                for name, aabb in boxes.items():
                    if kinds[name].movable:
                        assert np.all(aabb[0, :2] >= lo) and np.all(aabb[1, :2] <= hi), (config.name, name)
    assert sides == 440


def test_obstacles_name_what_is_in_the_way() -> None:
    pick = build_pick_place(sub("pick_place", 3, 2, 2), (0.35, 0.2))
    assert pick.obstacles == pick.stack[1:]
    assert build_pick_place(sub("pick_place", 3, 0, 2), (0.35, 0.2)).obstacles == ()
    sweep = build_sweep(sub("sweep", 1, 1, 2), (0.35, 0.2))
    assert sweep.obstacles == sweep.misplaced
    hinge = build_hinge(sub("put_in_hinge", 1, 2, 1), (0.65, 0.2))
    assert hinge.obstacles == (hinge.fruit_on_lid,)
    assert build_hinge(sub("put_in_hinge", 1, 1, 1), (0.65, 0.2)).obstacles == ()
    drawer = build_prismatic(sub("put_in_prismatic", 0, 2, 0), (0.65, 0.2))
    assert drawer.obstacles == ("top_drawer",)
    assert build_prismatic(sub("put_in_prismatic", 0, 1, 0), (0.65, 0.2)).obstacles == ()
