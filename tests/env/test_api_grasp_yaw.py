"""How move_gripper_to turns the hand: along a handle's bar, and a quarter turn away from a neighbour."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.api import PrimitiveAPI
from nesycr.env.config import Side, load_config_file
from nesycr.env.mujoco.scene import build_scenario
from nesycr.env.mujoco.world import World
from nesycr.env.robot.kinematics import tool_yaw
from tests.env.robot_test_scene import build_tiny_scene

CONFIGS = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmark" / "official-configs"


def _gap(a: float, b: float) -> float:
    """Angle between two hand yaws, where yaw and yaw + pi are the same hand."""
    return abs((a - b + math.pi / 2) % math.pi - math.pi / 2)


def _hand_yaw(api: PrimitiveAPI) -> float:
    return tool_yaw(api.world.tool_pose()[1], "down")


def test_the_hand_lies_along_a_handle_bar_so_it_does_not_press_on_the_lid() -> None:
    api = PrimitiveAPI(World(build_tiny_scene(Embodiment.GRIPPER)))
    size = api.get_obj_size("hinge_handle")
    assert size[1] > size[0]
    api.move_gripper_to("hinge_handle", depth=0.0)
    assert _gap(_hand_yaw(api), 0.0) < 0.05


def _benchmark_api(config: str, episode: int) -> PrimitiveAPI:
    path = CONFIGS / f"{config}.json"
    if not path.exists():
        pytest.skip(f"benchmark configs not found at {path}")
    side = load_config_file(path).scenario(episode, Side.TARGET, 0)
    return PrimitiveAPI(World(build_scenario(side)))


def test_a_cube_beside_another_is_taken_with_the_fingers_turned_away_from_it() -> None:
    # affo_low episode 6: green_cube has yellow_cube 2.7 cm away along y, where open fingers reach.
    api = _benchmark_api("affo_low", 6)
    green, yellow = np.array(api.get_obj_bbox("green_cube")), np.array(api.get_obj_bbox("yellow_cube"))
    assert 0.0 < green[0, 1] - yellow[1, 1] < 0.04
    body_yaw = api.world.body_yaw("green_cube")
    api.move_gripper_to("green_cube", depth=api.get_obj_size("green_cube")[2] / 2)
    assert _gap(_hand_yaw(api), body_yaw + math.pi / 2) < 0.05
    # The arm has settled onto the cube before the fingers close, so the grasp takes it.
    centre = green.mean(axis=0)
    assert np.linalg.norm(api.world.tool_pose()[0][:2] - centre[:2]) < 0.004
    api.close_gripper()
    assert api.obj_in_gripper("green_cube") and api.world.welded == "green_cube"
    assert np.allclose(api.get_obj_bbox("yellow_cube"), yellow, atol=0.003)
