"""The arm follows its planned joint trajectory closely, and stays stable where joints couple.

A position actuator that sees only the target lags it by kv / kp * speed, and the wrist's
damping alone reaches its 12 N m limit at 0.06 rad/s: a lagging arm sweeps its fingers into
objects it was planned to pass. The motion layer feeds the trajectory's speed to the
actuators, so the lag is what the controller cannot help (about a hundredth of a radian).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.api import PrimitiveAPI
from nesycr.env.mujoco.world import World
from tests.env.robot_test_scene import build_tiny_scene

MAX_LAG = 0.06
"""Largest joint lag (rad) allowed during a motion; without the speed feed and the heavier
armature these moves lag 0.25 to 0.30 rad (measured on the motion layer of commit ed1f144)."""


class LagMeter:
    """Wraps `World.step` to record the largest gap between joint targets and joints."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.worst = 0.0
        self._step = world.step
        world.step = self.step  # type: ignore[method-assign]

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self._step(1)
            self.worst = max(self.worst, float(np.max(np.abs(self.world.arm_target - self.world.arm_q))))


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_wrist_turns_and_long_moves_track_the_plan(embodiment: Embodiment) -> None:
    world = World(build_tiny_scene(embodiment))
    api = PrimitiveAPI(world)
    meter = LagMeter(world)
    api.move_to_position([0.45, 0.2, 0.7], angle=math.pi / 2)
    api.move_to_position([0.45, -0.2, 0.62], angle=-math.pi / 2)
    api.move_to_position([0.6, 0.0, 0.75], angle=0.0)
    assert meter.worst < MAX_LAG, f"a joint lagged {meter.worst:.3f} rad behind its target"


def test_targets_near_the_base_with_the_shoulder_upright() -> None:
    """Close to the base the IK puts joint 2 near 0, where joints 1 and 3 turn about one axis;
    moves there used to chatter between the force limits and stop centimetres short."""
    world = World(build_tiny_scene(Embodiment.GRIPPER))
    api = PrimitiveAPI(world)
    meter = LagMeter(world)
    for pos in ([0.35, -0.176, 0.604], [0.294, -0.176, 0.544], [0.35, 0.15, 0.6], [0.3, -0.2, 0.55]):
        api.move_to_position(pos, angle=math.pi / 2)
        reached, _ = world.tool_pose()
        assert float(np.linalg.norm(reached - np.array(pos))) < 0.005
    assert meter.worst < MAX_LAG, f"a joint lagged {meter.worst:.3f} rad behind its target"
