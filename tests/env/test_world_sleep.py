"""MuJoCo's sleeping islands: what rests sleeps; the arm, lids and fruits never do; nothing hangs in mid-air."""

from __future__ import annotations

import mujoco

from nesycr.embodiment import Embodiment
from nesycr.env.api import PrimitiveAPI
from nesycr.env.config import SubtaskConfig
from nesycr.env.interfaces import ObjectKind
from nesycr.env.mujoco.scene import build_scene
from nesycr.env.mujoco.world import World
from tests.env.robot_test_scene import CUBE_HALF, build_tiny_scene


def _tree(world: World, name: str) -> int:
    return int(world.model.body_treeid[world.model.body(world.scene_object(name).body).id])


def _asleep(world: World, name: str) -> bool:
    return bool(world.data.tree_asleep[_tree(world, name)] >= 0)


def test_sleep_is_on_and_a_resting_cube_falls_asleep() -> None:
    world = World(build_tiny_scene(Embodiment.GRIPPER))
    assert world.model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP
    world.step(200)
    assert _asleep(world, "red_cube")


def test_the_arm_never_sleeps_and_follows_a_target_set_after_standing_still() -> None:
    world = World(build_tiny_scene(Embodiment.GRIPPER))
    arm = int(world.model.body_treeid[world.model.body(world.robot.link_bodies[0]).id])
    assert world.model.tree_sleep_policy[arm] == mujoco.mjtSleepPolicy.mjSLEEP_NEVER
    world.step(500)
    assert world.data.tree_asleep[arm] < 0
    before = world.tool_pose()[0]
    PrimitiveAPI(world).move_to_position([float(before[0]), float(before[1]), float(before[2]) - 0.05],
                                         lift_clearance=0.0)
    assert world.tool_pose()[0][2] < before[2] - 0.04


def test_a_sleeping_cube_wakes_when_the_suction_cup_takes_it() -> None:
    world = World(build_tiny_scene(Embodiment.SUCTION))
    world.step(200)
    assert _asleep(world, "red_cube")
    api = PrimitiveAPI(world)
    api.move_gripper_to("red_cube")
    api.activate_vacuum()
    start = world.aabb("red_cube").mean(axis=0)
    api.move_parallel("up", 0.1)
    assert world.aabb("red_cube").mean(axis=0)[2] > start[2] + 0.08


def test_an_object_held_still_and_let_go_falls_instead_of_hanging() -> None:
    """Held still, its countdown to sleep runs out inside the arm's island; freed, it must fall."""
    world = World(build_tiny_scene(Embodiment.SUCTION))
    api = PrimitiveAPI(world)
    api.move_gripper_to("red_cube")
    api.activate_vacuum()
    api.move_parallel("up", 0.1)
    world.step(200)
    lifted = world.aabb("red_cube").mean(axis=0)[2]
    world.detach()
    world.step(300)
    assert world.aabb("red_cube").mean(axis=0)[2] < 0.5 + CUBE_HALF + 0.01 < lifted


def test_a_lid_left_near_upright_keeps_falling_instead_of_freezing() -> None:
    """Near upright its weight turns the damped hinge slower than MuJoCo's rest tolerance."""
    world = World(build_tiny_scene(Embodiment.GRIPPER))
    joint = world.model.joint(world.scene_object("hinge_lid").joint).id
    world.data.qpos[world.model.jnt_qposadr[joint]] = 1.5
    mujoco.mj_forward(world.model, world.data)
    world.step(1500)
    assert world.joint_position("hinge_lid") < 1.49


def test_fruits_and_lids_never_sleep_in_a_benchmark_scene() -> None:
    scene = build_scene([SubtaskConfig(task="put_in_hinge", variant=0, obst_level=0, multi_level=2)], 0,
                        Embodiment.GRIPPER)
    world = World(scene)
    kinds = {ObjectKind.FRUIT, ObjectKind.HINGE_LID}
    never = [obj for obj in scene.objects if obj.kind in kinds]
    assert len(never) >= 2
    for obj in never:
        tree = world.model.body_treeid[world.model.body(obj.body).id]
        assert world.model.tree_sleep_policy[tree] == mujoco.mjtSleepPolicy.mjSLEEP_NEVER, obj.name
