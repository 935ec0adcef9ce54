"""Forward kinematics against MuJoCo, the Jacobian, IK, and the reach over the benchmark table."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nesycr.embodiment import Embodiment
from nesycr.env.mujoco.panda import add_panda
from nesycr.env.robot.kinematics import (
    HOME,
    JOINT_LIMITS,
    PandaChain,
    approach_direction,
    rotation_error,
    tool_rotation,
    tool_yaw,
)
from nesycr.errors import InvalidArgumentError, MotionError


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_fk_matches_mujoco_site(embodiment: Embodiment) -> None:
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    names = add_panda(spec, embodiment, base_pos=(0.1, -0.2, 0.5))
    model = spec.compile()
    data = mujoco.MjData(model)
    chain = PandaChain(embodiment, base_pos=(0.1, -0.2, 0.5))
    rng = np.random.default_rng(7)
    site = model.site(names.tool_site).id
    for _ in range(20):
        q = rng.uniform(JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1])
        data.qpos[:7] = q
        mujoco.mj_kinematics(model, data)
        pos, rot = chain.fk(q)
        np.testing.assert_allclose(data.site_xpos[site], pos, atol=1e-12)
        np.testing.assert_allclose(data.site_xmat[site].reshape(3, 3), rot, atol=1e-12)
        flange = chain.joint_frames(q)[7][0]
        np.testing.assert_allclose(data.xpos[model.body(names.link7_body).id] + rot[:, 2] * 0.107, flange,
                                   atol=1e-12)


def test_jacobian_matches_finite_differences() -> None:
    chain = PandaChain(Embodiment.GRIPPER)
    q = HOME + np.array([0.1, 0.2, -0.1, 0.3, 0.2, -0.2, 0.4])
    pos, rot, jac = chain.jacobian(q)
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = 1e-6
        pos2, rot2 = chain.fk(q + dq)
        np.testing.assert_allclose((pos2 - pos) / 1e-6, jac[:3, i], atol=1e-5)
        np.testing.assert_allclose(rotation_error(rot2, rot) / 1e-6, jac[3:, i], atol=1e-5)


def test_home_pose_points_down_at_yaw_zero() -> None:
    pos, rot = PandaChain(Embodiment.GRIPPER).fk(HOME)
    np.testing.assert_allclose(rot[:, 2], [0.0, 0.0, -1.0], atol=1e-12)
    assert tool_yaw(rot, "down") == pytest.approx(0.0, abs=1e-12)
    assert pos[2] > 0.9


@pytest.mark.parametrize("pointing", ["down", "left", "right"])
def test_tool_rotation_and_yaw_are_inverse(pointing: str) -> None:
    for yaw in (-2.5, -0.3, 0.0, 1.0, 3.0):
        rot = tool_rotation(pointing, yaw)
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(rot) == pytest.approx(1.0)
        assert tool_yaw(rot, pointing) == pytest.approx(yaw)
    expected = {"down": [0, 0, -1], "left": [0, -1, 0], "right": [0, 1, 0]}[pointing]
    np.testing.assert_allclose(approach_direction(pointing), expected, atol=1e-12)


def test_unknown_pointing_is_an_argument_error() -> None:
    with pytest.raises(InvalidArgumentError, match="pointing_to='up'"):
        tool_rotation("up", 0.0)


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_ik_round_trip_respects_limits(embodiment: Embodiment) -> None:
    chain = PandaChain(embodiment)
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = HOME + rng.uniform(-0.5, 0.5, 7)
        q = np.clip(q, JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1])
        pos, rot = chain.fk(q)
        solved = chain.ik(pos, rot, current=HOME)
        assert np.all(solved >= JOINT_LIMITS[:, 0]) and np.all(solved <= JOINT_LIMITS[:, 1])
        pos2, rot2 = chain.fk(solved)
        assert np.linalg.norm(pos2 - pos) < 1e-3
        assert np.linalg.norm(rotation_error(rot, rot2)) < 1e-2


def test_ik_refuses_out_of_reach_targets() -> None:
    chain = PandaChain(Embodiment.GRIPPER)
    with pytest.raises(MotionError, match=r"out of the gripper robot's reach"):
        chain.ik([1.3, 0.0, 0.5], tool_rotation("down", 0.0), current=HOME)
    with pytest.raises(InvalidArgumentError):
        chain.ik([0.4, math.nan, 0.5], tool_rotation("down", 0.0))


def _reachable(chain: PandaChain, target: list[float]) -> bool:
    """With the yaws the API tries: yaw and yaw + pi for fingers, also quarter turns for the round cup."""
    yaws = (0.0, math.pi) if chain.embodiment is Embodiment.GRIPPER else (0.0, math.pi, math.pi / 2, -math.pi / 2)
    for yaw in yaws:
        try:
            chain.ik(target, tool_rotation("down", yaw), current=HOME)
            return True
        except MotionError:
            continue
    return False


@pytest.mark.parametrize("embodiment", list(Embodiment))
def test_benchmark_workspace_is_reachable_pointing_down(embodiment: Embodiment) -> None:
    """Every point of the table area where objects stand, from the table top to 0.3 m above it.

    Left out, because no Panda reaches them: points farther than 0.78 m from the base axis
    (the corners x 0.73, |y| > 0.3), and points within 0.26 m of the axis above z 0.6 (the hand
    would sit inside the shoulder).
    """
    chain = PandaChain(embodiment)
    missed = []
    for x in np.linspace(0.2, 0.73, 5):
        for y in np.linspace(-0.45, 0.45, 5):
            for z in (0.5, 0.65, 0.8):
                radius = math.hypot(x, y)
                if radius > 0.78 or (radius < 0.26 and z > 0.6):
                    continue
                if not _reachable(chain, [x, y, z]):
                    missed.append((round(x, 2), round(y, 2), z))
    assert missed == []
    assert _reachable(chain, [0.11, 0.0, 0.5])
    assert not _reachable(chain, [0.73, 0.6, 0.5])
