"""The Panda as built into MuJoCo: joints, limits, gains, tool points, welds, and holding still."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.mujoco.panda import KP, KV, add_panda, add_welds, robot_handles, weld_name
from nesycr.env.mujoco.world import World
from nesycr.env.robot.kinematics import FINGERTIP_DEPTH, HOME, JOINT_LIMITS
from tests.env.robot_test_scene import build_tiny_scene


@pytest.mark.parametrize("degree", [True, False])
@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_joints_limits_and_gains(embodiment: Embodiment, degree: bool) -> None:
    spec = mujoco.MjSpec()
    spec.compiler.degree = degree
    names = add_panda(spec, embodiment)
    model = spec.compile()
    dofs = 9 if embodiment is Embodiment.GRIPPER else 7
    assert model.nq == dofs and model.nu == dofs
    for i, joint in enumerate(names.arm_joints):
        np.testing.assert_allclose(model.jnt_range[model.joint(joint).id], JOINT_LIMITS[i])
    for i, actuator in enumerate((*names.arm_actuators, *names.finger_actuators)):
        act = model.actuator(actuator)
        assert act.gainprm[0] == KP[i]
        np.testing.assert_allclose(act.biasprm[:3], [0.0, -KP[i], -KV[i]])
    for joint in names.finger_joints:
        np.testing.assert_allclose(model.jnt_range[model.joint(joint).id], [0.0, 0.04])


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_tool_point_and_fingertips(embodiment: Embodiment) -> None:
    spec = mujoco.MjSpec()
    names = add_panda(spec, embodiment)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:7] = HOME
    mujoco.mj_kinematics(model, data)
    link7 = data.xpos[model.body(names.link7_body).id]
    tool = data.site_xpos[model.site(names.tool_site).id]
    expected = 0.107 + 0.115 if embodiment is Embodiment.GRIPPER else 0.215
    np.testing.assert_allclose(link7 - tool, [0.0, 0.0, expected], atol=1e-12)
    if embodiment is Embodiment.GRIPPER:
        for pad in names.finger_pad_geoms:
            centre = data.geom_xpos[model.geom(pad).id]
            assert link7[2] - 0.107 - centre[2] == pytest.approx(FINGERTIP_DEPTH)
        # The hand is turned -pi/4 on the flange: its x axis is world x at the home pose (q7 = pi/4).
        hand = data.xmat[model.body(names.tool_body).id].reshape(3, 3)
        np.testing.assert_allclose(hand[:, 0], [1.0, 0.0, 0.0], atol=1e-12)
        assert math.isclose(HOME[6], math.pi / 4)


def test_welds_start_inactive() -> None:
    spec = mujoco.MjSpec()
    names = add_panda(spec, Embodiment.SUCTION)
    cube = spec.worldbody.add_body(name="cube", pos=[0.5, 0.0, 0.6])
    cube.add_freejoint()
    cube.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.01] * 3)
    assert add_welds(spec, names.tool_body, ["cube"]) == (weld_name("cube"),)
    model = spec.compile()
    data = mujoco.MjData(model)
    assert model.eq_type[0] == mujoco.mjtEq.mjEQ_WELD
    assert not data.eq_active[0]


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_robot_holds_home_after_settling(embodiment: Embodiment) -> None:
    world = World(build_tiny_scene(embodiment))
    assert world.step_count == 100
    np.testing.assert_allclose(world.arm_q, HOME, atol=2e-3)
    assert world.robot == robot_handles(embodiment)
    assert not world.gripper_closed and world.held is None
