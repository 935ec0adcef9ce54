"""The primitive API of the paper's Tables 3 and 4, over a running `RobotWorld`.

Generated policies call these methods as plain functions. Perception returns plain Python
values (lists, floats, bools) so results can cross a process boundary. Every action either
does what it says or raises: `EmbodimentError` for a primitive of the other end effector,
`MotionError` for a motion that cannot be done, `UnknownObjectError` for a name not in the
scene, `InvalidArgumentError` for a bad argument. Nothing is a silent no-op.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from nesycr.embodiment import Embodiment
from nesycr.env.api_rules import empty_floor_xy, finger_hits, refusal
from nesycr.env.api_spec import MOVE_DIRECTIONS, primitives_for
from nesycr.env.interfaces import MotionTiming, ObjectKind, RobotWorld, Segment
from nesycr.env.objects import ROUND_FRUITS
from nesycr.env.robot.kinematics import approach_direction, check_pointing, tool_rotation, tool_yaw
from nesycr.env.rules import FLOOR_TOP
from nesycr.errors import EmbodimentError, InvalidArgumentError, MotionError, NoFreeSpaceError

CLOSE_TIME = 0.3
OPEN_TIME = 0.3
VACUUM_TIME = 0.3
CLEARANCE_SHARES = (1.0, 0.75, 0.5, 0.25)
"""Above a target near the edge of the reach the full lift clearance may be out of reach: try less."""
SPOT_YAWS = (0.0, math.pi / 2)
SPOT_MARGIN = 0.01
SPOT_LIFTS = (0.0, 0.01, 0.02)
"""A free table spot is one the tool reaches pointing down at either quarter yaw, with SPOT_MARGIN
to spare towards and away from the base (the layout's reach rule, both ways), holding the object
resting or up to 2 cm above the table: near the base a few millimetres of height decide."""
SYMMETRIC_KINDS = frozenset({ObjectKind.CUBE, ObjectKind.CYLINDER, ObjectKind.PIECE})
"""Square or round footprints: a quarter turn of the hand grasps them just as well."""
ROUND_TURNS = (math.pi / 4, math.pi / 2, 3 * math.pi / 4)
"""A cylinder standing or a round fruit is grasped alike at any yaw: these turns of it are tried too."""
_COUNTERPART = {
    "open_gripper": "deactivate_vacuum",
    "close_gripper": "activate_vacuum",
    "grasp_handle": "attach_vacuum_handle",
    "release_handle": "detach_vacuum_handle",
}
_COUNTERPART.update({v: k for k, v in _COUNTERPART.items()})


@dataclass(frozen=True)
class ActionCall:
    """A successful action call, as the keyframe hook receives it."""

    name: str
    arguments: tuple[tuple[str, Any], ...] = ()

    @property
    def text(self) -> str:
        return f"{self.name}({', '.join(f'{k}={v!r}' for k, v in self.arguments)})"


KeyframeHook = Callable[[ActionCall], None]


def _angle_gap(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InvalidArgumentError(f"{what} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise InvalidArgumentError(f"{what} must be finite, got {value!r}")
    return number


class PrimitiveAPI:
    """The functions a policy calls, bound to one world."""

    def __init__(
        self, world: RobotWorld, *, keyframe_hook: KeyframeHook | None = None, timing: MotionTiming | None = None
    ) -> None:
        self.world = world
        self.keyframe_hook = keyframe_hook
        self.timing = timing or MotionTiming()
        self._pointing = "down"
        self._moved = False

    @property
    def embodiment(self) -> Embodiment:
        return self.world.embodiment

    def functions(self) -> dict[str, Callable[..., Any]]:
        """Exactly the primitives a policy for this robot may call, by name."""
        return {p.name: getattr(self, p.name) for p in primitives_for(self.embodiment)}

    # --- perception ------------------------------------------------------------------------

    def get_obj_names(self) -> list[str]:
        return list(self.world.object_names)

    def is_obj_visible(self, obj_name: str) -> bool:
        return isinstance(obj_name, str) and obj_name in self.world.object_names

    def get_obj_pos(self, obj_name: str) -> list[float]:
        centre = self._box(obj_name).mean(axis=0)
        if self.world.scene_object(obj_name).kind is ObjectKind.FLOOR:
            centre[2] = FLOOR_TOP
        return [float(v) for v in centre]

    def get_empty_floor_xy(self, obj_name: str) -> list[float]:
        box = self._box(obj_name)
        height = float(box[1, 2] - box[0, 2])
        # Where the tool is while the object rests on the table: the fingers at its middle, the cup
        # on its top. Near the base a spot reached at the middle can be out of reach at the top.
        tool_z = FLOOR_TOP + (height if self.embodiment is Embodiment.SUCTION else height / 2.0)
        # A spot the arm reaches from anywhere, for it may come back to take the object again;
        # on a table too crowded for one, a spot it reaches from where it is now.
        try:
            return empty_floor_xy(self.world, obj_name, box, partial(self._reaches_down, z=tool_z, fixed_seeds=True))
        except NoFreeSpaceError:
            return empty_floor_xy(self.world, obj_name, box, partial(self._reaches_down, z=tool_z, fixed_seeds=False))

    def get_obj_bbox(self, obj_name: str) -> list[list[float]]:
        return [[float(v) for v in row] for row in self._box(obj_name)]

    def get_obj_size(self, obj_name: str) -> list[float]:
        box = self._box(obj_name)
        return [float(v) for v in box[1] - box[0]]

    def gripper_is_open(self) -> bool:
        return not self.world.gripper_closed

    def obj_in_gripper(self, obj_name: str) -> bool:
        self._box(obj_name)
        return self.world.in_hand(obj_name)

    # --- motion ----------------------------------------------------------------------------

    def move_gripper_to(self, obj_name: str, depth: float = 0.01, pointing_to: str = "down") -> None:
        box = self._box(obj_name)
        depth = _number(depth, "depth")
        check_pointing(pointing_to)
        refusal_reason = refusal(self.world, obj_name, box)
        if refusal_reason is not None:
            raise MotionError(f"move_gripper_to({obj_name!r}) refused: {refusal_reason}")
        is_handle = self.world.scene_object(obj_name).kind.is_handle
        if self.embodiment is Embodiment.SUCTION:
            depth = -0.01 if is_handle else 0.0
        direction = approach_direction(pointing_to)
        axis = int(np.argmax(np.abs(direction)))
        centre, half = box.mean(axis=0), (box[1] - box[0]) / 2.0
        target = centre + (depth - half[axis]) * direction
        angles = self._grasp_yaws(obj_name, box, target) if self.embodiment is Embodiment.GRIPPER \
            and pointing_to == "down" else (0.0,)
        self._move_to(target, pointing_to, 0.12, angles)
        self._record("move_gripper_to", obj_name=obj_name, depth=depth, pointing_to=pointing_to)

    def move_to_position(
        self, pos: list[float], pointing_to: str = "down", lift_clearance: float = 0.12, angle: float = 0.0
    ) -> None:
        try:
            target = np.array([_number(v, "pos entry") for v in pos])
        except TypeError:
            raise InvalidArgumentError(f"pos must be [x, y, z], got {pos!r}") from None
        if target.shape != (3,):
            raise InvalidArgumentError(f"pos must be [x, y, z], got {pos!r}")
        check_pointing(pointing_to)
        clearance = _number(lift_clearance, "lift_clearance")
        if clearance < 0.0:
            raise InvalidArgumentError(f"lift_clearance must be >= 0, got {lift_clearance!r}")
        self._move_to(target, pointing_to, clearance, (_number(angle, "angle"),))
        self._record("move_to_position", pos=[float(v) for v in target], pointing_to=pointing_to,
                     lift_clearance=clearance, angle=float(angle))

    def move_parallel(self, move_dir: str, offset: float, pointing_to: str = "down") -> None:
        if move_dir not in MOVE_DIRECTIONS:
            raise InvalidArgumentError(f"move_dir={move_dir!r} is not one of {list(MOVE_DIRECTIONS)}")
        distance = _number(offset, "offset")
        if distance <= 0.0:
            raise InvalidArgumentError(f"offset must be > 0 (metres), got {offset!r}")
        check_pointing(pointing_to)
        start_pos, start_rot = self.world.chain.fk(self.world.arm_target)
        goal = start_pos + distance * np.array(MOVE_DIRECTIONS[move_dir])
        self._check_above_table(goal)
        rotation = tool_rotation(pointing_to, tool_yaw(start_rot, self._pointing))
        self.world.execute(self.world.plan_path([(goal, rotation)], self.timing), self.timing)
        self._pointing = pointing_to
        self._moved = True
        self._record("move_parallel", move_dir=move_dir, offset=distance, pointing_to=pointing_to)

    # --- finger gripper --------------------------------------------------------------------

    def open_gripper(self) -> None:
        self._require(Embodiment.GRIPPER, "open_gripper")
        self._open()
        self._record("open_gripper")

    def close_gripper(self) -> None:
        self._require(Embodiment.GRIPPER, "close_gripper")
        self._close()
        self._record("close_gripper")

    def grasp_handle(self, handle_name: str) -> None:
        self._require(Embodiment.GRIPPER, "grasp_handle")
        self._grasp(handle_name)
        self._record("grasp_handle", handle_name=handle_name)

    def release_handle(self) -> None:
        self._require(Embodiment.GRIPPER, "release_handle")
        self._release()
        self._record("release_handle")

    # --- vacuum suction --------------------------------------------------------------------

    def activate_vacuum(self) -> None:
        self._require(Embodiment.SUCTION, "activate_vacuum")
        self._close()
        self._record("activate_vacuum")

    def deactivate_vacuum(self) -> None:
        self._require(Embodiment.SUCTION, "deactivate_vacuum")
        self._open()
        self._record("deactivate_vacuum")

    def attach_vacuum_handle(self, handle_name: str) -> None:
        self._require(Embodiment.SUCTION, "attach_vacuum_handle")
        self._grasp(handle_name)
        self._record("attach_vacuum_handle", handle_name=handle_name)

    def detach_vacuum_handle(self) -> None:
        self._require(Embodiment.SUCTION, "detach_vacuum_handle")
        self._release()
        self._record("detach_vacuum_handle")

    # --- internals -------------------------------------------------------------------------

    def _box(self, obj_name: str) -> np.ndarray:
        if not isinstance(obj_name, str):
            raise InvalidArgumentError(f"object names are strings, got {obj_name!r}")
        return self.world.aabb(obj_name)

    def _require(self, embodiment: Embodiment, name: str) -> None:
        if self.embodiment is not embodiment:
            have = "a two-finger gripper" if self.embodiment is Embodiment.GRIPPER else "a vacuum suction cup"
            raise EmbodimentError(
                f"{name}() needs the {embodiment.value} robot, but this robot has {have}; "
                f"call {_COUNTERPART[name]}() instead"
            )

    def _record(self, name: str, **arguments: Any) -> None:
        if self.keyframe_hook is not None:
            self.keyframe_hook(ActionCall(name, tuple(arguments.items())))

    def _reaches_down(self, xy: np.ndarray, z: float, *, fixed_seeds: bool) -> bool:
        """Whether the tool reaches (x, y, z) pointing down, also `SPOT_MARGIN` nearer to the base and
        farther from it and `SPOT_LIFTS` higher, as `_move_to` would try: the fingers at both
        `SPOT_YAWS` (an object is set down turned as it was taken, a round one may be taken again at
        them), each or its half turn; the round cup at any quarter turn. With `fixed_seeds`, reach
        is judged from the IK's fixed seeds: so the arm reaches the spot from anywhere."""
        away = np.asarray(xy, dtype=float) - np.asarray(self.world.chain.base_pos[:2])
        unit = away / max(float(np.linalg.norm(away)), 1e-9)
        if self.embodiment is Embodiment.GRIPPER:
            needed = [(yaw, yaw + math.pi) for yaw in SPOT_YAWS]
        else:
            needed = [tuple(t * math.pi / 2 for t in range(4))]
        for shift in (-SPOT_MARGIN, 0.0, SPOT_MARGIN):
            for lift in SPOT_LIFTS:
                point = np.array([*(xy + shift * unit), z + lift])
                reached = (
                    any(self._reaches(point, tool_rotation("down", yaw), fixed_seeds=fixed_seeds) for yaw in choice)
                    for choice in needed
                )
                if not all(reached):
                    return False
        return True

    def _reaches(self, point: np.ndarray, rotation: np.ndarray, *, fixed_seeds: bool = False) -> bool:
        """Whether the IK reaches the pose; with `fixed_seeds`, from the seeds every later solve also
        tries, so the answer holds wherever the arm will be when it comes to the pose."""
        try:
            self.world.chain.ik(point, rotation, current=None if fixed_seeds else self.world.arm_target)
        except MotionError:
            return False
        return True

    def _object_yaw(self, obj_name: str, box: np.ndarray) -> float:
        """Free objects: their body yaw. Handles: the hand's long side along the bar.

        The handle grasp is a leash, not a finger grasp, so the yaw only decides what the hand
        touches: turned across the bar, its long side reaches into the lid or the cabinet face
        and stops the lid from swinging or the drawer from sliding.
        """
        if self.world.scene_object(obj_name).kind.is_handle:
            extent = box[1] - box[0]
            return math.pi / 2 if extent[0] >= extent[1] else 0.0
        return self.world.body_yaw(obj_name)

    def _grasp_yaws(self, obj_name: str, box: np.ndarray, target: np.ndarray) -> Iterator[float]:
        """The yaws that grasp the object alike, best first.

        First its yaw, or a quarter turn of it for a square or round object when the open fingers
        would land on fewer neighbours that way (a piece in a narrow tray, a cube by a wall); then
        the other equivalent turns that land on no more neighbours. A round object's own yaw is
        whatever it rolled to: near the base the arm may come straight down onto it only at another.
        Lazy: the others' finger checks run only when `_move_to` finds no straight path at the best.
        """
        kind = self.world.scene_object(obj_name).kind
        yaw = self._object_yaw(obj_name, box)
        round_ = kind is ObjectKind.CYLINDER or (kind is ObjectKind.FRUIT and obj_name in ROUND_FRUITS)
        if not round_ and kind not in SYMMETRIC_KINDS:
            yield yaw
            return
        quarter = (yaw, yaw + math.pi / 2) if kind in SYMMETRIC_KINDS else (yaw,)
        quarter_hits = [finger_hits(self.world, obj_name, target, candidate) for candidate in quarter]
        best = min(range(len(quarter)), key=lambda k: quarter_hits[k])
        yield quarter[best]
        rest = [candidate for k, candidate in enumerate(quarter) if k != best]
        if round_:
            rest += [*SPOT_YAWS, *(yaw + turn for turn in ROUND_TURNS)]
        hits = [finger_hits(self.world, obj_name, target, candidate) for candidate in rest]
        no_more = [k for k in range(len(rest)) if hits[k] <= quarter_hits[best]]
        yield from (rest[k] for k in sorted(no_more, key=lambda k: hits[k]))

    def _check_above_table(self, goal: np.ndarray) -> None:
        if goal[2] < FLOOR_TOP - 0.005:
            raise MotionError(
                f"goal {np.round(goal, 3).tolist()} is below the table top (z = {FLOOR_TOP}); choose a higher z"
            )

    def _move_to(self, target: np.ndarray, pointing_to: str, clearance: float, angles: Iterable[float]) -> None:
        """Rise, travel and descend to the target, trying the equivalent tool yaws in turn.

        `angles` are the yaws the caller takes as alike, best first; a yaw whose path is straight
        all the way wins over a better one whose path is not.
        """
        self._check_above_table(target)
        start_pos, start_rot = self.world.chain.fk(self.world.arm_target)
        old_dir, new_dir = approach_direction(self._pointing), approach_direction(pointing_to)
        shift = target - start_pos
        if pointing_to == self._pointing and (
            np.linalg.norm(shift) < 1e-6 or np.linalg.norm(np.cross(shift / np.linalg.norm(shift), new_dir)) < 0.05
        ):
            clearance = 0.0
        current_yaw = tool_yaw(start_rot, pointing_to)
        if self.embodiment is Embodiment.GRIPPER:
            # Two-finger symmetry: yaw and yaw + pi grasp alike; take the one nearer the wrist first.
            yaws: Iterable[float] = (
                yaw for angle in angles
                for yaw in sorted((angle, angle + math.pi), key=lambda y: _angle_gap(y, current_yaw))
            )
        else:
            # The round cup looks the same at any yaw: the requested one first, then quarter turns.
            first = next(iter(angles))
            yaws = [first + t for t in (0.0, math.pi, math.pi / 2, -math.pi / 2)]
        first_error: MotionError | None = None
        fallback: list[Segment] | None = None
        for yaw in yaws:
            rotation = tool_rotation(pointing_to, yaw)
            try:
                self.world.chain.ik(target, rotation, current=self.world.arm_target)
            except MotionError as error:
                first_error = first_error or error
                continue
            poses = []
            if clearance > 0.0 and self._moved:
                rise = self._reachable_clearance(start_pos, old_dir, start_rot, clearance)
                if rise > 0.0:
                    poses.append((start_pos - old_dir * rise, start_rot))
            if clearance > 0.0:
                # Planned from wherever the travel ends, not from the arm's pose now.
                drop = self._reachable_clearance(target, new_dir, rotation, clearance, fixed_seeds=True)
                if drop > 0.0:
                    poses.append((target - new_dir * drop, rotation))
            poses.append((target, rotation))
            try:
                segments = self.world.plan_path(poses, self.timing)
            except MotionError as error:
                first_error = first_error or error
                continue
            if not all(segment.straight for segment in segments):
                # A yaw whose path is straight all the way is preferred: a direct joint move swings
                # the hand in a curve that can knock over what stands near the target. Failing
                # that, one whose last leg, onto the target, is straight: a curve high in the air
                # touches nothing.
                if fallback is None or (segments[-1].straight and not fallback[-1].straight):
                    fallback = segments
                continue
            self._execute_move(segments, pointing_to)
            return
        if fallback is not None:
            self._execute_move(fallback, pointing_to)
            return
        assert first_error is not None
        raise first_error

    def _execute_move(self, segments: list[Segment], pointing_to: str) -> None:
        self.world.execute(segments, self.timing)
        self._pointing = pointing_to
        self._moved = True

    def _reachable_clearance(
        self,
        point: np.ndarray,
        direction: np.ndarray,
        rotation: np.ndarray,
        wanted: float,
        *,
        fixed_seeds: bool = False,
    ) -> float:
        """The largest share of the lift clearance the arm reaches above `point` (high targets get less)."""
        shares = (
            share for share in CLEARANCE_SHARES
            if self._reaches(point - direction * wanted * share, rotation, fixed_seeds=fixed_seeds)
        )
        return wanted * next(shares, 0.0)

    def _close(self) -> None:
        self.world.set_gripper_closed(True)
        self._settle(CLOSE_TIME if self.embodiment is Embodiment.GRIPPER else VACUUM_TIME)
        if self.world.grasped_handle is not None or self.world.welded is not None:
            return
        for name in self.world.object_names:
            if not self.world.scene_object(name).kind.movable or not self.world.in_hand(name):
                continue
            if self.embodiment is Embodiment.GRIPPER and not self.world.touching_tool(name):
                continue
            self.world.attach(name)
            return

    def _open(self) -> None:
        self.world.detach()
        self.world.set_gripper_closed(False)
        self._settle(OPEN_TIME if self.embodiment is Embodiment.GRIPPER else VACUUM_TIME)

    def _grasp(self, handle_name: str) -> None:
        self._box(handle_name)
        self.world.grasp_handle(handle_name)
        self.world.set_gripper_closed(True)
        self._settle(CLOSE_TIME if self.embodiment is Embodiment.GRIPPER else VACUUM_TIME)

    def _release(self) -> None:
        if self.world.grasped_handle is None and not self.world.gripper_closed:
            raise MotionError("nothing to release: no handle is grasped and the gripper is already open")
        self.world.release_handle()
        self._open()

    def _settle(self, seconds: float) -> None:
        self.world.step(max(1, round(seconds / self.world.timestep)))
