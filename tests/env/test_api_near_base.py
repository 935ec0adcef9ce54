"""Near the robot's base the hand must still come straight down onto what it takes.

There a round fruit's own yaw (whatever it rolled to) may leave no straight approach; the API then
turns the hand to another yaw that grasps it alike, and prefers a path whose last leg is straight.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.api import SPOT_YAWS, PrimitiveAPI
from nesycr.env.config import Side, load_config_file
from nesycr.env.mujoco.scene import build_scenario
from nesycr.env.mujoco.world import World
from nesycr.env.rules import FLOOR_TOP

CONFIGS = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"


@pytest.fixture(scope="module")
def api() -> PrimitiveAPI:
    # affo_low episode 0's target: the fingers, an apple and an orange.
    path = CONFIGS / "affo_low.json"
    if not path.exists():
        pytest.skip(f"benchmark configs not found at {path}")
    side = load_config_file(path).scenario(0, Side.TARGET, 0)
    assert side.embodiment is Embodiment.GRIPPER
    return PrimitiveAPI(World(build_scenario(side)))


def _set_fruit(api: PrimitiveAPI, name: str, xy: tuple[float, float], yaw: float) -> None:
    world = api.world
    body = world.model.body(world.scene_object(name).body)
    joint = int(body.jntadr[0])
    qpos, dof = int(world.model.jnt_qposadr[joint]), int(world.model.jnt_dofadr[joint])
    radius = api.get_obj_size(name)[2] / 2
    world.data.qpos[qpos : qpos + 7] = [*xy, FLOOR_TOP + radius + 0.001, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    world.data.qvel[dof : dof + 6] = 0.0
    mujoco.mj_forward(world.model, world.data)
    world.step(200)


@pytest.mark.parametrize(
    ("xy", "yaw"), [((0.264, -0.005), 2.76), ((0.25, 0.05), 1.0), ((0.24, -0.06), 2.0), ((0.232, 0.016), 0.5)]
)
def test_a_round_fruit_near_the_base_is_approached_straight_and_not_pushed(
    api: PrimitiveAPI, xy: tuple[float, float], yaw: float
) -> None:
    # Taken at its rolled yaw, the last leg swung onto each of these and pushed it 4 to 84 mm.
    api.move_to_position([0.45, 0.0, 0.7])
    _set_fruit(api, "apple", xy, yaw)
    before = np.array(api.get_obj_pos("apple"))
    legs: list[list[bool]] = []
    execute = api.world.execute

    def recorded(segments, timing):  # type: ignore[no-untyped-def]
        legs.append([segment.straight for segment in segments])
        execute(segments, timing)

    api.world.execute = recorded  # type: ignore[method-assign]
    try:
        api.move_gripper_to("apple", depth=api.get_obj_size("apple")[2] / 2)
    finally:
        del api.world.execute
    assert legs and legs[-1][-1], f"the hand swung onto the apple: legs {legs}"
    assert np.linalg.norm(np.array(api.get_obj_pos("apple")) - before) < 0.002


@pytest.mark.parametrize("name", ["apple", "green_cylinder"])
def test_a_round_object_may_be_taken_at_the_yaws_a_free_spot_is_checked_for(api: PrimitiveAPI, name: str) -> None:
    box = np.array(api.get_obj_bbox(name))
    yaws = tuple(api._grasp_yaws(name, box, box.mean(axis=0)))
    assert all(any(abs(math.remainder(yaw - spot, math.pi)) < 1e-9 for yaw in yaws) for spot in SPOT_YAWS)


def test_a_handle_is_taken_only_along_its_bar(api: PrimitiveAPI) -> None:
    box = np.array(api.get_obj_bbox("hinge_handle"))
    assert len(tuple(api._grasp_yaws("hinge_handle", box, box.mean(axis=0)))) == 1


def test_the_point_a_move_comes_down_from_is_one_the_arm_reaches_wherever_its_travel_ends(api: PrimitiveAPI) -> None:
    # The arm's joints when grid 314159's comb_high 1005 (seed 0) set an orange down 23 cm from the
    # base: from them the IK reached a point 6 cm over the spot, from the end of the travel it did
    # not, and the move raised "out of reach" for a spot the free-spot search had found reachable.
    joints = [-0.36733686094880985, 0.5127367411905177, 0.7500679442707218, -1.751927772698764,
              -0.3990025333924253, 2.105990824584328, -1.9350743716591836]
    api.move_to_position([0.45, 0.0, 0.7])
    api.world.set_arm_target(joints)
    api.world.step(1500)
    api.move_to_position([0.2324, 0.0156, 0.541])
    assert np.linalg.norm(api.world.tool_pose()[0] - [0.2324, 0.0156, 0.541]) < 0.005
