"""Smooth arm motion to tool targets: plan every segment by IK first, then drive the joints.

A motion is planned completely in numpy before the simulation moves, so an unreachable
target raises `MotionError` with the world untouched. Each segment follows a straight tool
path (IK at points a few centimetres apart, orientation interpolated), timed by the
joints' velocity limits with an ease-in/ease-out profile, then settles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from nesycr.env.interfaces import MotionTiming, Segment
from nesycr.env.robot.kinematics import VELOCITY_LIMITS, rotation_error
from nesycr.errors import MotionError

if TYPE_CHECKING:
    from nesycr.env.mujoco.world import World

CATCH_UP_SPEED = 0.2
"""Joint speed (rad/s) of a catch-up move, slow enough that no arm joint saturates."""
CHATTER_ERROR = 0.03
"""A joint this far (rad) behind its target after a motion is saturated, not just settling."""
SETTLE_PROGRESS = 0.0005
"""Extra settling stops once a round brings the tool less than this much closer (m)."""


def _slerp_rotation(start: np.ndarray, end: np.ndarray, s: float) -> np.ndarray:
    """Rotation a fraction `s` of the way from `start` to `end` (about the fixed error axis)."""
    err = rotation_error(end, start)
    angle = float(np.linalg.norm(err))
    if angle < 1e-9:
        return start
    axis = err / angle
    rot = np.empty(9)
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, axis, s * angle)
    mujoco.mju_quat2Mat(rot, quat)
    turned: np.ndarray = rot.reshape(3, 3) @ start
    return turned


def plan_segment(
    world: World,
    start_q: np.ndarray,
    goal_pos: np.ndarray,
    goal_rot: np.ndarray,
    timing: MotionTiming,
) -> Segment:
    """IK along the straight path from the tool pose at `start_q` to the goal pose."""
    chain = world.chain
    start_pos, start_rot = chain.fk(start_q)
    length = float(np.linalg.norm(goal_pos - start_pos))
    angle = float(np.linalg.norm(rotation_error(goal_rot, start_rot)))
    count = max(1, math.ceil(max(length / timing.path_step, angle / 0.2)))
    final = chain.ik(goal_pos, goal_rot, current=start_q)
    joints = [start_q]
    q = start_q
    for k in range(1, count + 1):
        s = k / count
        pos = start_pos + s * (goal_pos - start_pos)
        rot = _slerp_rotation(start_rot, goal_rot, s)
        result = chain.solve_from(pos, rot, q, iterations=60)
        if result.position_error > 2e-3 or result.rotation_error > 2e-2 or np.max(np.abs(result.q - q)) > 0.6:
            # The straight path crosses a limit or a singularity: fall back to the direct joint move.
            return Segment((start_q, final), goal_pos, length, straight=False)
        q = result.q
        joints.append(q)
    return Segment(tuple(joints), goal_pos, length)


def plan_path(world: World, poses: Sequence[tuple[np.ndarray, np.ndarray]], timing: MotionTiming) -> list[Segment]:
    """Plan consecutive segments from the arm's current joint targets through `poses`."""
    q = world.arm_target
    segments = []
    for pos, rot in poses:
        segment = plan_segment(world, q, np.asarray(pos, dtype=float), rot, timing)
        segments.append(segment)
        q = segment.joints[-1]
    return segments


def _miss(world: World, goal: np.ndarray) -> float:
    reached, _ = world.tool_pose()
    return float(np.linalg.norm(reached - goal))


def _catch_up(world: World, final: np.ndarray, timing: MotionTiming) -> float:
    """Lead the joint targets again from where the arm is to `final`, slowly; the seconds it took.

    When the arm lags far behind its targets, the shoulder and upper-arm joints (nearly parallel
    axes) saturate against each other and chatter in place; targets that start at the arm's
    actual joints keep every error small enough to stay below the force limits.
    """
    dt = world.timestep
    start = world.arm_q
    duration = max(timing.settle, float(np.max(np.abs(final - start))) / CATCH_UP_SPEED)
    moved = _drive(world, _Path(np.array([start, final])), duration, timing)
    settle = max(1, round(timing.settle / dt))
    world.step(settle)
    return float(moved + settle * dt)


def _ease(s: float) -> float:
    return 2.0 * s * s if s < 0.5 else 1.0 - 2.0 * (1.0 - s) ** 2


def _drive(world: World, path: _Path, duration: float, timing: MotionTiming) -> float:
    """Move the joint targets along `path` in `duration` (eased), leading each by its speed.

    The speed fed to the actuators is the central difference of the targets over one
    control period, so the joints track the path itself rather than trail behind it.
    """
    period = world.timestep * timing.control_every
    ticks = max(1, math.ceil(duration / period))
    targets = [path.at(_ease(tick / ticks)) for tick in range(ticks + 1)]
    for tick in range(1, ticks + 1):
        ahead, behind = min(tick + 1, ticks), tick - 1
        velocity = (targets[ahead] - targets[behind]) / ((ahead - behind) * period)
        world.set_arm_target(targets[tick], velocity=velocity)
        world.step(timing.control_every)
    world.set_arm_target(path.at(1.0))
    return ticks * period


class _Path:
    """Joint waypoints parametrised by the share of their summed joint-space length."""

    def __init__(self, waypoints: np.ndarray) -> None:
        self.waypoints = waypoints
        self.cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))])

    def at(self, s: float) -> np.ndarray:
        if self.cumulative[-1] <= 0.0:
            last: np.ndarray = self.waypoints[-1]
            return last
        along = s * self.cumulative[-1]
        k = min(int(np.searchsorted(self.cumulative, along, side="right")) - 1, len(self.waypoints) - 2)
        span = self.cumulative[k + 1] - self.cumulative[k]
        frac = 0.0 if span <= 0.0 else (along - self.cumulative[k]) / span
        point: np.ndarray = self.waypoints[k] + frac * (self.waypoints[k + 1] - self.waypoints[k])
        return point


def execute(world: World, segments: Sequence[Segment], timing: MotionTiming) -> None:
    """Drive the joint targets through the planned segments, then check the tool got there."""
    dt = world.timestep
    slow = timing.handle_slowdown if world.grasped_handle is not None else 1.0
    for index, segment in enumerate(segments):
        waypoints = np.array(segment.joints)
        lengths = np.abs(np.diff(waypoints, axis=0))
        joint_time = float(np.max(lengths.sum(axis=0) / (timing.speed_fraction * VELOCITY_LIMITS)))
        duration = slow * max(timing.min_duration, joint_time, segment.tool_length / timing.tool_speed)
        _drive(world, _Path(waypoints), duration, timing)
        last = index == len(segments) - 1
        world.step(max(1, round((timing.settle if last else timing.pause) / dt)))
    goal = segments[-1].goal_pos
    final = world.arm_target
    miss = _miss(world, goal)
    waited = 0.0
    chunk = max(1, round(timing.settle / dt))
    while miss > timing.settled_tolerance and waited < timing.max_extra_settle:
        if float(np.max(np.abs(world.arm_q - final))) > CHATTER_ERROR:
            waited += _catch_up(world, final, timing)
            miss = _miss(world, goal)
            continue
        world.step(chunk)
        waited += chunk * dt
        closer, progress = _miss(world, goal), miss
        miss = closer
        if closer > progress - SETTLE_PROGRESS:
            break  # held by a contact (an object set down, a push): waiting longer only presses harder
    reached, _ = world.tool_pose()
    if miss > timing.blocked_tolerance:
        raise MotionError(
            f"the arm was blocked: the tool stopped {miss:.3f} m from its goal {np.round(goal, 3).tolist()} "
            f"(at {np.round(reached, 3).tolist()}); something is in the way"
        )
