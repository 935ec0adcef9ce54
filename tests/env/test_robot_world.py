"""The running world: boxes, check hooks, welds, the in-hand tests and the handle leash."""

from __future__ import annotations

import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.api import PrimitiveAPI
from nesycr.env.geometry import segment_hits_box
from nesycr.env.mujoco.world import World
from nesycr.env.rules import CHECK_INTERVAL
from nesycr.errors import EnvError, MotionError, UnknownObjectError
from tests.env.robot_test_scene import CUBE_HALF, build_tiny_scene


def test_boxes_of_objects_and_floor() -> None:
    world = World(build_tiny_scene(Embodiment.GRIPPER, cube_xy=(0.4, 0.1)))
    np.testing.assert_allclose(world.aabb("floor"), [[0.0, -1.0, 0.0], [1.0, 1.0, 0.5]], atol=1e-9)
    cube = world.aabb("red_cube")
    np.testing.assert_allclose(cube[1] - cube[0], [2 * CUBE_HALF] * 3, atol=1e-4)
    np.testing.assert_allclose(cube.mean(axis=0), [0.4, 0.1, 0.5 + CUBE_HALF], atol=2e-3)
    assert world.object_names[0] == "floor"
    assert world.linear_speed("red_cube") < 0.02
    with pytest.raises(UnknownObjectError, match="did you mean 'red_cube'"):
        world.aabb("red_cub")


def test_joint_accessors() -> None:
    world = World(build_tiny_scene(Embodiment.GRIPPER))
    assert world.joint_range("hinge_lid") == pytest.approx((0.0, 1.6))
    assert world.joint_range("bottom_drawer_handle") == pytest.approx((0.0, 0.123))
    assert world.joint_position("bottom_drawer") == pytest.approx(0.0, abs=1e-3)
    with pytest.raises(EnvError, match="has no joint"):
        world.joint_position("red_cube")


def test_check_hooks_run_every_30_steps() -> None:
    world = World(build_tiny_scene(Embodiment.SUCTION))
    seen: list[int] = []
    world.add_check_hook(lambda w: seen.append(w.step_count))
    world.step(95)
    assert seen == [120, 150, 180]
    assert all(step % CHECK_INTERVAL == 0 for step in seen)


def test_weld_keeps_the_relative_pose() -> None:
    world = World(build_tiny_scene(Embodiment.SUCTION))
    PrimitiveAPI(world).move_gripper_to("red_cube")
    before = world.aabb("red_cube").mean(axis=0) - world.tool_pose()[0]
    world.attach("red_cube")
    assert world.welded == "red_cube" and world.held == "red_cube"
    world.step(200)
    after = world.aabb("red_cube").mean(axis=0) - world.tool_pose()[0]
    np.testing.assert_allclose(after, before, atol=2e-3)
    with pytest.raises(MotionError, match="already attached"):
        world.attach("red_cube")
    world.detach()
    assert world.welded is None


def _robot_contacts(world: World, name: str) -> int:
    geoms = {world.model.geom(g).id for g in world.scene_object(name).geoms}
    robot = {world.model.body(b).id for b in world.robot.bodies}
    contacts = world.data.contact[: world.data.ncon]
    return sum(
        (g1 in geoms and world.model.geom_bodyid[g2] in robot) or (g2 in geoms and world.model.geom_bodyid[g1] in robot)
        for g1, g2 in zip(contacts.geom1, contacts.geom2, strict=True)
    )


def test_a_welded_object_leaves_the_robot_untouched_until_let_go() -> None:
    """The weld alone holds it: pads squeezing on would fight the weld and tilt a light piece."""
    world = World(build_tiny_scene(Embodiment.GRIPPER))
    api = PrimitiveAPI(world)
    api.move_gripper_to("red_cube", depth=CUBE_HALF)
    api.close_gripper()
    assert world.welded == "red_cube"
    fingers = world.data.qpos[world._finger_qpos].copy()
    assert np.all(fingers > 0.01), "the fingers should have stopped at the cube's faces"
    api.move_to_position([0.45, -0.1, 0.7])
    assert _robot_contacts(world, "red_cube") == 0
    np.testing.assert_allclose(world.data.qpos[world._finger_qpos], fingers, atol=2e-3)
    rot = world.data.xmat[world.model.body(world.scene_object("red_cube").body).id].reshape(3, 3)
    tool_rot = world.tool_pose()[1]
    assert abs(abs(float(rot[:, 2] @ tool_rot[:, 2])) - 1.0) < 0.01, "the carried cube tilted in the weld"
    api.open_gripper()
    world.step(300)
    assert world.aabb("red_cube")[0][2] == pytest.approx(0.5, abs=2e-3), "let go, the cube lands on the table"
    api.move_gripper_to("red_cube", depth=CUBE_HALF)
    api.close_gripper()
    assert world.welded == "red_cube", "the pads touch the cube again once it is let go"


def test_only_free_objects_can_be_welded() -> None:
    world = World(build_tiny_scene(Embodiment.SUCTION))
    with pytest.raises(MotionError, match="fixed to the scene"):
        world.attach("hinge_lid")


def test_in_hand_tests() -> None:
    gripper = World(build_tiny_scene(Embodiment.GRIPPER))
    assert not gripper.in_hand("red_cube")
    PrimitiveAPI(gripper).move_gripper_to("red_cube", depth=CUBE_HALF)
    assert gripper.in_hand("red_cube")
    suction = World(build_tiny_scene(Embodiment.SUCTION))
    assert not suction.in_hand("red_cube")
    PrimitiveAPI(suction).move_gripper_to("red_cube")
    assert suction.in_hand("red_cube")


def test_segment_box_slab_test() -> None:
    box = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    assert segment_hits_box(np.array([-1.0, 0.5, 0.5]), np.array([2.0, 0.5, 0.5]), box)
    assert segment_hits_box(np.array([0.2, 0.2, 0.2]), np.array([0.3, 0.3, 0.3]), box)
    assert not segment_hits_box(np.array([-1.0, 1.5, 0.5]), np.array([2.0, 1.5, 0.5]), box)
    assert not segment_hits_box(np.array([-2.0, 0.5, 0.5]), np.array([-1.0, 0.5, 0.5]), box)


def test_handle_is_let_go_beyond_the_leash() -> None:
    world = World(build_tiny_scene(Embodiment.GRIPPER))
    api = PrimitiveAPI(world)
    api.move_gripper_to("bottom_drawer_handle", depth=0.0)
    api.grasp_handle("bottom_drawer_handle")
    assert world.grasped_handle == "bottom_drawer_handle"
    api.move_parallel("up", 0.2)
    assert world.grasped_handle is None
    assert world.events and "released bottom_drawer_handle" in world.events[0].text
    assert world.data.qfrc_applied.max() == 0.0
