"""Forward and inverse kinematics of the Panda arm from its published modified-DH table.

The same table builds the MuJoCo bodies (`panda.py`), so FK here and MuJoCo's site poses agree
exactly; IK runs in numpy, without touching the simulator, so a motion can be refused as
unreachable before anything moves.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.errors import InvalidArgumentError, MotionError

DH_TABLE: tuple[tuple[float, float, float], ...] = (
    # (a, d, alpha) per joint, modified DH (Craig): T = RotX(alpha) TransX(a) RotZ(q) TransZ(d)
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -math.pi / 2),
    (0.0, 0.316, math.pi / 2),
    (0.0825, 0.0, math.pi / 2),
    (-0.0825, 0.384, -math.pi / 2),
    (0.0, 0.0, math.pi / 2),
    (0.088, 0.0, math.pi / 2),
)
FLANGE_D = 0.107
"""Flange frame: 0.107 m along link 7's z axis."""

JOINT_LIMITS = np.array(
    [
        [-2.8973, 2.8973],
        [-1.7628, 1.7628],
        [-2.8973, 2.8973],
        [-3.0718, -0.0698],
        [-2.8973, 2.8973],
        [-0.0175, 3.7525],
        [-2.8973, 2.8973],
    ]
)
VELOCITY_LIMITS = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
HOME = np.array([0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4])

HAND_YAW = -math.pi / 4
"""The hand (and our suction tool) is mounted on the flange turned -pi/4 about z."""
GRIPPER_TOOL_DEPTH = 0.115
"""Tool point of the finger gripper beyond the flange (reference offset: 0.115 m below `hand`)."""
FINGERTIP_DEPTH = 0.1034
"""Centre of the fingertip pads beyond the flange."""
SUCTION_TOOL_FROM_LINK7 = 0.215
"""Tool point of the suction cup below link 7's origin (the reference's offset)."""

POINTINGS = ("down", "left", "right")


def rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def dh_link_pose(a: float, d: float, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Pose of frame i in frame i-1 at q = 0: position and rotation matrix."""
    rot = rot_x(alpha)
    return rot @ np.array([a, 0.0, d]), rot


def tool_depth_from_flange(embodiment: Embodiment) -> float:
    if embodiment is Embodiment.GRIPPER:
        return GRIPPER_TOOL_DEPTH
    return SUCTION_TOOL_FROM_LINK7 - FLANGE_D


_DOWN = np.diag([1.0, -1.0, -1.0])
_POINTING_FRAMES = {"down": np.eye(3), "left": rot_x(-math.pi / 2), "right": rot_x(math.pi / 2)}


def check_pointing(pointing_to: str) -> str:
    if pointing_to not in _POINTING_FRAMES:
        raise InvalidArgumentError(f"pointing_to={pointing_to!r} is not one of {list(POINTINGS)}")
    return pointing_to


def tool_rotation(pointing_to: str, yaw: float) -> np.ndarray:
    """Tool frame for an approach direction: z is the approach axis, y the finger slide axis.

    `yaw` turns the tool about its approach axis; pointing down at yaw 0 the fingers close along y.
    """
    rotation: np.ndarray = _POINTING_FRAMES[check_pointing(pointing_to)] @ rot_z(yaw) @ _DOWN
    return rotation


def tool_yaw(rotation: np.ndarray, pointing_to: str) -> float:
    """Inverse of `tool_rotation` for the yaw, given the approach direction."""
    m = _POINTING_FRAMES[check_pointing(pointing_to)].T @ rotation @ _DOWN.T
    return math.atan2(m[1, 0], m[0, 0])


def approach_direction(pointing_to: str) -> np.ndarray:
    """Unit vector the tool points along."""
    return tool_rotation(pointing_to, 0.0)[:, 2]


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """Axis-angle vector rotating `current` onto `target`, in the world frame."""
    r = target @ current.T
    axis = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    norm = float(np.linalg.norm(axis))
    angle = math.atan2(norm / 2.0, (np.trace(r) - 1.0) / 2.0)
    if norm > 1e-9:
        return angle * axis / norm
    if angle < 1.0:
        return np.zeros(3)
    # A half turn: take the axis from the symmetric part.
    sym = (r + np.eye(3)) / 2.0
    col = int(np.argmax(np.diag(sym)))
    half_turn: np.ndarray = math.pi * sym[:, col] / np.linalg.norm(sym[:, col])
    return half_turn


@dataclass(frozen=True)
class IKResult:
    q: np.ndarray
    position_error: float
    rotation_error: float


@dataclass(frozen=True)
class PandaChain:
    """The arm as a kinematic chain: base position, the DH table and the tool beyond the flange."""

    embodiment: Embodiment
    base_pos: tuple[float, float, float] = (0.0, 0.0, 0.5)
    _links: tuple[tuple[np.ndarray, np.ndarray], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_links", tuple(dh_link_pose(a, d, al) for a, d, al in DH_TABLE))

    @property
    def tool_in_flange(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array([0.0, 0.0, tool_depth_from_flange(self.embodiment)]), rot_z(HAND_YAW)

    def joint_frames(self, q: Sequence[float] | np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """World position and rotation of each joint frame 1..7, then the flange, then the tool."""
        pos = np.array(self.base_pos, dtype=float)
        rot = np.eye(3)
        frames = []
        for (offset, r0), qi in zip(self._links, q, strict=True):
            pos = pos + rot @ offset
            c, s = math.cos(qi), math.sin(qi)
            # r0 @ rot_z(q), written out: r0 is a rotation about x.
            turn = np.array(
                [[c, -s, 0.0], [r0[1, 1] * s, r0[1, 1] * c, r0[1, 2]], [r0[2, 1] * s, r0[2, 1] * c, r0[2, 2]]]
            )
            rot = rot @ turn
            frames.append((pos, rot))
        pos = pos + rot @ np.array([0.0, 0.0, FLANGE_D])
        frames.append((pos, rot))
        t_pos, t_rot = self.tool_in_flange
        frames.append((pos + rot @ t_pos, rot @ t_rot))
        return frames

    def fk(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position and rotation of the tool point."""
        return self.joint_frames(q)[-1]

    def jacobian(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tool position, rotation and the 6x7 geometric Jacobian (linear rows first)."""
        frames = self.joint_frames(q)
        tool_pos, tool_rot = frames[-1]
        axes = np.array([rot[:, 2] for _, rot in frames[:7]])
        arms = tool_pos - np.array([pos for pos, _ in frames[:7]])
        # Cross products written out: numpy's `cross` costs more than the rest of the Jacobian.
        linear = axes[:, [1, 2, 0]] * arms[:, [2, 0, 1]] - axes[:, [2, 0, 1]] * arms[:, [1, 2, 0]]
        return tool_pos, tool_rot, np.concatenate([linear, axes], axis=1).T

    def seeds(self, target_pos: np.ndarray, current: np.ndarray | None) -> list[np.ndarray]:
        """Deterministic starting points: the current pose, then arm shapes turned toward the target."""
        azimuth = math.atan2(target_pos[1] - self.base_pos[1], target_pos[0] - self.base_pos[0])
        out = [] if current is None else [np.asarray(current, dtype=float)]
        for q2, q4 in ((-0.785, -2.356), (0.3, -2.0), (0.6, -1.8), (-0.6, -2.9), (1.0, -1.0)):
            for q7 in (math.pi / 4 - azimuth, math.pi / 4 + azimuth, -3 * math.pi / 4, 5 * math.pi / 4):
                seed = HOME.copy()
                seed[0], seed[1], seed[3], seed[6] = azimuth, q2, q4, q7
                # q6 = q2 - q4 keeps the hand vertical, as in the home pose.
                seed[5] = q2 - q4
                out.append(np.clip(seed, JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1]))
        return out

    def solve_from(
        self,
        target_pos: np.ndarray,
        target_rot: np.ndarray,
        seed: np.ndarray,
        *,
        iterations: int = 150,
        damping: float = 0.05,
        pos_tol: float = 1e-3,
        rot_tol: float = 1e-2,
    ) -> IKResult:
        """Damped least squares from one seed, clamping to the joint limits at every step."""
        q = np.clip(np.asarray(seed, dtype=float), JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1])
        eye6 = np.eye(6)
        pos_err = rot_err = math.inf
        for iteration in range(iterations):
            pos, rot, jac = self.jacobian(q)
            err = np.concatenate([target_pos - pos, 0.5 * rotation_error(target_rot, rot)])
            pos_err = float(np.linalg.norm(err[:3]))
            rot_err = 2.0 * float(np.linalg.norm(err[3:]))
            if pos_err < pos_tol and rot_err < rot_tol:
                break
            if iteration >= 40 and pos_err > 0.02:
                break  # stuck against a limit or out of reach: the next seed is cheaper
            step = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * eye6, err)
            scale = max(1.0, float(np.max(np.abs(step))) / 0.3)
            q = np.clip(q + step / scale, JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1])
        return IKResult(q=q, position_error=pos_err, rotation_error=rot_err)

    def ik(
        self,
        target_pos: Sequence[float] | np.ndarray,
        target_rot: np.ndarray,
        *,
        current: np.ndarray | None = None,
        pos_tol: float = 1e-3,
        rot_tol: float = 1e-2,
    ) -> np.ndarray:
        """Joint angles placing the tool at the target pose; MotionError when no seed converges.

        With `current`, the solution nearest to it among the converged seeds is returned, so
        consecutive targets give continuous motions.
        """
        pos = np.asarray(target_pos, dtype=float)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            raise InvalidArgumentError(f"IK target position must be 3 finite numbers, got {target_pos!r}")
        best: IKResult | None = None
        for seed in self.seeds(pos, current):
            result = self.solve_from(pos, target_rot, seed, pos_tol=pos_tol, rot_tol=rot_tol)
            if result.position_error < pos_tol and result.rotation_error < rot_tol:
                return result.q
            if best is None or result.position_error < best.position_error:
                best = result
        assert best is not None
        raise MotionError(
            f"target {np.round(pos, 3).tolist()} is out of the {self.embodiment.value} robot's reach with the "
            f"requested orientation (closest IK solution misses by {best.position_error:.3f} m and "
            f"{best.rotation_error:.2f} rad); choose a point nearer the robot base or another pointing"
        )
