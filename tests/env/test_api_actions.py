"""The primitive API moving things: pick and lift, the lid through its handle, the drawer, keyframes."""

from __future__ import annotations

import time

import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.api import ActionCall, PrimitiveAPI
from nesycr.env.mujoco.world import World
from tests.env.robot_test_scene import CUBE_HALF, LID_LENGTH, LID_PIVOT, build_tiny_scene


def _api(embodiment: Embodiment, **scene: object) -> tuple[PrimitiveAPI, list[ActionCall]]:
    calls: list[ActionCall] = []
    api = PrimitiveAPI(World(build_tiny_scene(embodiment, **scene)), keyframe_hook=calls.append)  # type: ignore[arg-type]
    return api, calls


def _grip_calls(api: PrimitiveAPI) -> tuple[str, str, str, str]:
    if api.embodiment is Embodiment.GRIPPER:
        return "close_gripper", "open_gripper", "grasp_handle", "release_handle"
    return "activate_vacuum", "deactivate_vacuum", "attach_vacuum_handle", "detach_vacuum_handle"


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_pick_lift_and_place_a_cube(embodiment: Embodiment) -> None:
    api, calls = _api(embodiment)
    close, open_, _, _ = _grip_calls(api)
    f = api.functions()
    height = f["get_obj_size"]("red_cube")[2]
    f["move_gripper_to"]("red_cube", height / 2)
    assert f["gripper_is_open"]()
    f[close]()
    assert not f["gripper_is_open"]()
    assert f["obj_in_gripper"]("red_cube")
    f["move_to_position"]([0.35, 0.05, 0.7])
    lifted = f["get_obj_pos"]("red_cube")
    assert lifted[2] > 0.65 and abs(lifted[0] - 0.35) < 0.01 and abs(lifted[1] - 0.05) < 0.01
    f["move_to_position"]([0.35, 0.05, 0.5 + height + 0.01])
    f[open_]()
    api.world.step(300)
    placed = f["get_obj_pos"]("red_cube")
    assert placed[2] == pytest.approx(0.5 + CUBE_HALF, abs=3e-3)
    assert abs(placed[0] - 0.35) < 0.015 and abs(placed[1] - 0.05) < 0.015
    assert api.world.welded is None
    assert [c.name for c in calls] == ["move_gripper_to", close, "move_to_position", "move_to_position", open_]
    assert calls[0].text.startswith("move_gripper_to(obj_name='red_cube'")


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_hinged_lid_opens_through_its_handle(embodiment: Embodiment) -> None:
    api, _ = _api(embodiment)
    _, _, grasp, release = _grip_calls(api)
    f = api.functions()
    assert api.world.joint_position("hinge_lid") == pytest.approx(0.0, abs=0.02)
    f["move_gripper_to"]("hinge_handle", 0.0)
    f[grasp]("hinge_handle")
    above_pivot = [LID_PIVOT[0] + 0.5 * LID_LENGTH, LID_PIVOT[1], LID_PIVOT[2] + LID_LENGTH]
    f["move_to_position"](above_pivot, lift_clearance=0.0)
    f[release]()
    api.world.step(100)
    assert api.world.joint_position("hinge_lid") > 0.6
    assert api.world.grasped_handle is None and f["gripper_is_open"]()


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_drawer_slides_out_and_back(embodiment: Embodiment) -> None:
    api, _ = _api(embodiment)
    _, _, grasp, release = _grip_calls(api)
    f = api.functions()
    f["move_gripper_to"]("bottom_drawer_handle", 0.0)
    f[grasp]("bottom_drawer_handle")
    f["move_parallel"]("left", 0.1)
    assert api.world.joint_position("bottom_drawer") > 0.08
    f["move_parallel"]("right", 0.1)
    f[release]()
    assert api.world.joint_position("bottom_drawer") < 0.03


def test_sweeping_pushes_a_cube_with_open_fingers() -> None:
    api, _ = _api(Embodiment.GRIPPER, cube_xy=(0.45, -0.05))
    api.move_to_position([0.45, 0.0, 0.5 + CUBE_HALF])
    api.move_parallel("left", 0.1)
    assert api.get_obj_pos("red_cube")[1] < -0.09


def test_each_motion_takes_well_under_a_second() -> None:
    api, _ = _api(Embodiment.GRIPPER)
    start = time.perf_counter()
    api.move_gripper_to("red_cube", CUBE_HALF)
    api.close_gripper()
    api.move_to_position([0.3, 0.3, 0.7])
    api.move_parallel("front", 0.1)
    api.open_gripper()
    elapsed = (time.perf_counter() - start) / 5
    assert elapsed < 1.0, f"{elapsed:.2f} s per primitive"
