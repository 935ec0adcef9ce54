"""Refusals: wrong end effector, unknown names, impossible motions and bad arguments all raise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.api import PrimitiveAPI
from nesycr.env.api_spec import PRIMITIVES, primitives_for
from nesycr.env.mujoco.world import World
from nesycr.env.robot.kinematics import tool_rotation
from nesycr.errors import (
    EmbodimentError,
    InvalidArgumentError,
    MotionError,
    NoFreeSpaceError,
    UnknownObjectError,
)
from tests.env.robot_test_scene import CUBE_HALF, build_tiny_scene

_ARGS = {"grasp_handle": ("hinge_handle",), "attach_vacuum_handle": ("hinge_handle",)}


def _api(embodiment: Embodiment, **scene: object) -> PrimitiveAPI:
    return PrimitiveAPI(World(build_tiny_scene(embodiment, **scene)))  # type: ignore[arg-type]


@pytest.mark.parametrize("primitive", [p for p in PRIMITIVES if p.embodiment is not None], ids=lambda p: p.name)
def test_primitive_of_the_other_robot_raises(primitive) -> None:  # type: ignore[no-untyped-def]
    calls: list[object] = []
    api = PrimitiveAPI(World(build_tiny_scene(primitive.embodiment.other)), keyframe_hook=calls.append)
    steps = api.world.step_count
    with pytest.raises(EmbodimentError, match=rf"{primitive.name}\(\) needs the {primitive.embodiment.value} robot"):
        getattr(api, primitive.name)(*_ARGS.get(primitive.name, ()))
    assert calls == [] and api.world.step_count == steps
    assert primitive.name not in api.functions()
    assert primitive.name in {p.name for p in primitives_for(primitive.embodiment)}


@pytest.mark.parametrize(
    "name", ["is_obj_visible", "get_obj_pos", "get_obj_bbox", "get_obj_size", "obj_in_gripper",
             "get_empty_floor_xy", "move_gripper_to", "grasp_handle"]
)
def test_unknown_names(name: str) -> None:
    api = _api(Embodiment.GRIPPER)
    if name == "is_obj_visible":
        assert api.is_obj_visible("floor") and not api.is_obj_visible("green_cube")
        return
    with pytest.raises(UnknownObjectError, match="'green_cube' is not an object of this scene"):
        getattr(api, name)("green_cube")


def test_unreachable_target_is_refused_before_moving() -> None:
    calls: list[object] = []
    api = PrimitiveAPI(World(build_tiny_scene(Embodiment.GRIPPER)), keyframe_hook=calls.append)
    steps = api.world.step_count
    with pytest.raises(MotionError, match="out of the gripper robot's reach"):
        api.move_to_position([1.4, 0.0, 0.6])
    assert api.world.step_count == steps and calls == []
    with pytest.raises(MotionError, match="below the table top"):
        api.move_to_position([0.4, 0.0, 0.45])


def test_stacked_cube_is_refused_and_its_top_is_not() -> None:
    api = _api(Embodiment.GRIPPER, stacked=True)
    with pytest.raises(MotionError, match="'blue_cube' is stacked on 'red_cube'"):
        api.move_gripper_to("red_cube", CUBE_HALF)
    api.move_gripper_to("blue_cube", CUBE_HALF)


def test_object_outside_the_workspace_is_refused() -> None:
    api = _api(Embodiment.SUCTION, cube_xy=(0.05, 0.3))
    with pytest.raises(MotionError, match="outside the workspace"):
        api.move_gripper_to("red_cube")


def test_handle_refusals() -> None:
    api = _api(Embodiment.GRIPPER)
    with pytest.raises(MotionError, match="from the tool point"):
        api.grasp_handle("hinge_handle")
    with pytest.raises(MotionError, match="not a handle"):
        api.grasp_handle("red_cube")
    with pytest.raises(MotionError, match="nothing to release"):
        api.release_handle()
    api.move_gripper_to("red_cube", CUBE_HALF)
    api.close_gripper()
    api.move_to_position([0.55, 0.24, 0.6])
    with pytest.raises(MotionError, match="while holding 'red_cube'"):
        api.grasp_handle("hinge_handle")


@pytest.mark.parametrize(
    ("call", "args"),
    [
        ("move_parallel", ("down", 0.1)),
        ("move_parallel", ("left", 0.0)),
        ("move_parallel", ("left", -0.1)),
        ("move_parallel", ("left", "far")),
        ("move_to_position", ([0.4, 0.0],)),
        ("move_to_position", ("home",)),
        ("move_to_position", ([0.4, 0.0, 0.6], "up")),
        ("move_to_position", ([0.4, 0.0, 0.6], "down", -0.1)),
        ("move_gripper_to", ("red_cube", float("nan"))),
        ("get_obj_pos", (3,)),
    ],
)
def test_bad_arguments(call: str, args: tuple[object, ...]) -> None:
    api = _api(Embodiment.GRIPPER)
    with pytest.raises(InvalidArgumentError) as info:
        getattr(api, call)(*args)
    assert isinstance(info.value, ValueError)


def test_perception_returns_plain_python_values() -> None:
    api = _api(Embodiment.SUCTION)
    assert api.get_obj_names()[:2] == ["floor", "red_cube"]
    pos = api.get_obj_pos("red_cube")
    bbox = api.get_obj_bbox("red_cube")
    assert type(pos) is list and all(type(v) is float for v in pos)
    assert all(type(v) is float for row in bbox for v in row)
    assert type(api.gripper_is_open()) is bool and type(api.obj_in_gripper("red_cube")) is bool
    assert api.get_obj_pos("floor")[2] == 0.5
    assert all(type(v) is float for v in api.get_empty_floor_xy("red_cube"))


def test_empty_floor_spot_excludes_the_object_itself() -> None:
    api = _api(Embodiment.GRIPPER, cube_xy=(0.3, 0.0))
    here = api.get_obj_pos("red_cube")[:2]
    assert api.get_empty_floor_xy("red_cube") == pytest.approx(here)


def test_empty_floor_spot_avoids_other_objects() -> None:
    api = _api(Embodiment.GRIPPER, cube_xy=(0.3, 0.0), stacked=True)
    spot = api.get_empty_floor_xy("blue_cube")
    red = api.get_obj_bbox("red_cube")
    assert spot != pytest.approx(api.get_obj_pos("blue_cube")[:2])
    assert spot[0] + CUBE_HALF <= red[0][0] - 0.02 or spot[0] - CUBE_HALF >= red[1][0] + 0.02 \
        or spot[1] + CUBE_HALF <= red[0][1] - 0.02 or spot[1] - CUBE_HALF >= red[1][1] + 0.02


def test_no_free_spot_raises() -> None:
    api = _api(Embodiment.GRIPPER)
    with pytest.raises(NoFreeSpaceError, match="no free spot on the table for 'floor'"):
        api.get_empty_floor_xy("floor")


def test_empty_floor_spot_is_one_the_robot_can_set_the_object_down_on() -> None:
    """A free spot the tool reaches pointing down at one yaw only was returned, and the program then
    failed to reach it by 4 mm (stress grid 40961, obst_high 1006)."""
    api = _api(Embodiment.GRIPPER, cube_xy=(0.18, 0.1))
    here = api.get_obj_pos("red_cube")
    assert not api._reaches_down(np.array(here[:2]), here[2], fixed_seeds=True)
    spot = api.get_empty_floor_xy("red_cube")
    assert spot != pytest.approx(here[:2])
    assert api._reaches_down(np.array(spot), here[2], fixed_seeds=True)
    api.move_to_position([spot[0], spot[1], here[2]])


def test_a_free_spot_must_be_reachable_up_to_2_cm_above_the_table() -> None:
    """The reference's obst_high 9 seed 1: a spot reached with an orange resting on the table
    was out of reach 5 mm higher, where the program set it down."""
    api = _api(Embodiment.GRIPPER)
    spot, resting = np.array([0.232, -0.028]), 0.536
    for yaw in (0.0, math.pi / 2):
        assert api._reaches(np.array([*spot, resting]), tool_rotation("down", yaw))
    assert not api._reaches(np.array([*spot, resting + 0.005]), tool_rotation("down", 0.0))
    assert not api._reaches_down(spot, resting, fixed_seeds=False)


@pytest.mark.parametrize(("embodiment", "share"), [(Embodiment.GRIPPER, 0.5), (Embodiment.SUCTION, 1.0)])
def test_a_free_spot_is_reached_where_the_tool_holds_the_object(
    embodiment: Embodiment, share: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The cup holds an object by its top: stress grid 24601's comb_high 1015 got a spot near the
    base that the cup reached at the apple's middle but not at its top, where it set it down."""
    api = _api(embodiment, cube_xy=(0.3, 0.0))
    asked: list[float] = []
    monkeypatch.setattr(api, "_reaches_down", lambda xy, z, fixed_seeds: asked.append(z) or True)
    api.get_empty_floor_xy("red_cube")
    box = api.get_obj_bbox("red_cube")
    assert asked and asked == pytest.approx([0.5 + share * (box[1][2] - box[0][2])] * len(asked))


def test_a_table_too_crowded_for_a_spot_reached_from_anywhere_gives_one_reached_from_here(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Fresh grid 577215's comb_high 1014: near the base no free spot passed the fixed-seed reach
    check, and setting the orange aside raised; one reached from where the arm is does."""
    api = _api(Embodiment.GRIPPER)
    asked: list[bool] = []
    monkeypatch.setattr(api, "_reaches_down", lambda xy, z, fixed_seeds: asked.append(fixed_seeds) or not fixed_seeds)
    api.get_empty_floor_xy("red_cube")
    assert True in asked and asked[-1] is False
    monkeypatch.setattr(api, "_reaches_down", lambda xy, z, fixed_seeds: False)
    with pytest.raises(NoFreeSpaceError):
        api.get_empty_floor_xy("red_cube")
