"""Forward and inverse kinematics of the Panda arm from its published modified-DH table.

The same table builds the MuJoCo bodies (`panda.py`), so FK here and MuJoCo's site poses agree
exactly; IK runs in Python, without touching the simulator, so a motion can be refused as
unreachable before anything moves.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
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
_LOWER, _UPPER = JOINT_LIMITS[:, 0].copy(), JOINT_LIMITS[:, 1].copy()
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
    return np.array(_rotation_error(target.ravel().tolist(), current.ravel().tolist()))


def _rotation_error(t: Sequence[float], c: Sequence[float]) -> tuple[float, float, float]:
    """`rotation_error` on row-major rotations as plain floats (the IK's inner loop)."""
    # r = target @ current.T, element (i, j) = row i of target . row j of current
    r = [t[i] * c[j] + t[i + 1] * c[j + 1] + t[i + 2] * c[j + 2] for i in (0, 3, 6) for j in (0, 3, 6)]
    ax, ay, az = r[7] - r[5], r[2] - r[6], r[3] - r[1]
    norm = math.sqrt(ax * ax + ay * ay + az * az)
    angle = math.atan2(norm / 2.0, (r[0] + r[4] + r[8] - 1.0) / 2.0)
    if norm > 1e-9:
        return angle * ax / norm, angle * ay / norm, angle * az / norm
    if angle < 1.0:
        return 0.0, 0.0, 0.0
    # A half turn: take the axis from the symmetric part's largest diagonal column.
    col = max(range(3), key=lambda k: r[4 * k])
    sx, sy, sz = ((r[3 * i + col] + (1.0 if i == col else 0.0)) / 2.0 for i in range(3))
    length = math.sqrt(sx * sx + sy * sy + sz * sz)
    return math.pi * sx / length, math.pi * sy / length, math.pi * sz / length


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
    _dh: tuple[tuple[float, float, float, float], ...] = field(init=False, repr=False, compare=False)
    _hand_yaw: tuple[float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        dh = tuple((a, d, math.cos(alpha), math.sin(alpha)) for a, d, alpha in DH_TABLE)
        object.__setattr__(self, "_dh", dh)
        object.__setattr__(self, "_hand_yaw", (math.cos(HAND_YAW), math.sin(HAND_YAW)))

    def _frame_floats(self, q: Sequence[float] | np.ndarray) -> list[tuple[float, ...]]:
        """Each joint frame, the flange and the tool as 12 plain floats (position, row-major rotation).

        Plain floats, not numpy: a 3x3 product in numpy costs more in call overhead than in
        arithmetic, and the IK evaluates this chain a hundred times per solve.
        """
        px, py, pz = self.base_pos
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        frames = []
        for (a, d, ca, sa), qi in zip(self._dh, q, strict=True):
            # offset = RotX(alpha) @ (a, 0, d); turn = RotX(alpha) @ RotZ(q)
            oy, oz = -sa * d, ca * d
            px += r00 * a + r01 * oy + r02 * oz
            py += r10 * a + r11 * oy + r12 * oz
            pz += r20 * a + r21 * oy + r22 * oz
            c, s = math.cos(qi), math.sin(qi)
            t10, t11, t20, t21 = ca * s, ca * c, sa * s, sa * c
            r00, r01, r02 = r00 * c + r01 * t10 + r02 * t20, -r00 * s + r01 * t11 + r02 * t21, -r01 * sa + r02 * ca
            r10, r11, r12 = r10 * c + r11 * t10 + r12 * t20, -r10 * s + r11 * t11 + r12 * t21, -r11 * sa + r12 * ca
            r20, r21, r22 = r20 * c + r21 * t10 + r22 * t20, -r20 * s + r21 * t11 + r22 * t21, -r21 * sa + r22 * ca
            frames.append((px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22))
        px, py, pz = px + r02 * FLANGE_D, py + r12 * FLANGE_D, pz + r22 * FLANGE_D
        frames.append((px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22))
        depth = tool_depth_from_flange(self.embodiment)
        # The tool frame is the flange's turned by HAND_YAW about z and moved `depth` along z.
        c, s = self._hand_yaw
        frames.append(
            (
                px + r02 * depth,
                py + r12 * depth,
                pz + r22 * depth,
                r00 * c + r01 * s, -r00 * s + r01 * c, r02,
                r10 * c + r11 * s, -r10 * s + r11 * c, r12,
                r20 * c + r21 * s, -r20 * s + r21 * c, r22,
            )
        )
        return frames

    def joint_frames(self, q: Sequence[float] | np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """World position and rotation of each joint frame 1..7, then the flange, then the tool."""
        return [(np.array(f[:3]), np.array(f[3:]).reshape(3, 3)) for f in self._frame_floats(q)]

    def fk(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position and rotation of the tool point."""
        tool = self._frame_floats(q)[-1]
        return np.array(tool[:3]), np.array(tool[3:]).reshape(3, 3)

    def _tool_and_axes(self, q: Sequence[float] | np.ndarray) -> tuple[tuple[float, ...], list[tuple[float, ...]]]:
        """The tool frame (12 floats) and the Jacobian's seven columns (linear part, then axis)."""
        frames = self._frame_floats(q)
        tool = frames[-1]
        tx, ty, tz = tool[0], tool[1], tool[2]
        columns = []
        for f in frames[:7]:
            # Joint axis: the frame's z column; linear part: axis x (tool - joint).
            zx, zy, zz = f[5], f[8], f[11]
            ax, ay, az = tx - f[0], ty - f[1], tz - f[2]
            columns.append((zy * az - zz * ay, zz * ax - zx * az, zx * ay - zy * ax, zx, zy, zz))
        return tool, columns

    def jacobian(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tool position, rotation and the 6x7 geometric Jacobian (linear rows first)."""
        tool, columns = self._tool_and_axes(q)
        return np.array(tool[:3]), np.array(tool[3:]).reshape(3, 3), np.array(columns).T

    def seeds(self, target_pos: np.ndarray, current: np.ndarray | None) -> Iterator[np.ndarray]:
        """Deterministic starting points: the current pose, then arm shapes turned toward the target.

        Lazy: most solves converge from the current pose, and the other twenty cost as much to build.
        """
        if current is not None:
            yield np.asarray(current, dtype=float)
        azimuth = math.atan2(target_pos[1] - self.base_pos[1], target_pos[0] - self.base_pos[0])
        for q2, q4 in ((-0.785, -2.356), (0.3, -2.0), (0.6, -1.8), (-0.6, -2.9), (1.0, -1.0)):
            for q7 in (math.pi / 4 - azimuth, math.pi / 4 + azimuth, -3 * math.pi / 4, 5 * math.pi / 4):
                seed = HOME.copy()
                seed[0], seed[1], seed[3], seed[6] = azimuth, q2, q4, q7
                # q6 = q2 - q4 keeps the hand vertical, as in the home pose.
                seed[5] = q2 - q4
                yield np.clip(seed, _LOWER, _UPPER)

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
        q = np.clip(np.asarray(seed, dtype=float), _LOWER, _UPPER)
        goal_x, goal_y, goal_z = (float(v) for v in target_pos)
        goal_rot = np.asarray(target_rot, dtype=float).ravel().tolist()
        damping_eye = damping**2 * np.eye(6)
        pos_err = rot_err = math.inf
        for iteration in range(iterations):
            tool, columns = self._tool_and_axes(q)
            ex, ey, ez = goal_x - tool[0], goal_y - tool[1], goal_z - tool[2]
            rx, ry, rz = _rotation_error(goal_rot, tool[3:])
            pos_err = math.sqrt(ex * ex + ey * ey + ez * ez)
            rot_err = math.sqrt(rx * rx + ry * ry + rz * rz)
            if pos_err < pos_tol and rot_err < rot_tol:
                break
            if iteration >= 40 and pos_err > 0.02:
                break  # stuck against a limit or out of reach: the next seed is cheaper
            jac_t = np.array(columns)
            err = np.array((ex, ey, ez, 0.5 * rx, 0.5 * ry, 0.5 * rz))
            step = jac_t @ np.linalg.solve(jac_t.T @ jac_t + damping_eye, err)
            scale = max(1.0, float(np.abs(step).max()) / 0.3)
            q = np.minimum(np.maximum(q + step / scale, _LOWER), _UPPER)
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
