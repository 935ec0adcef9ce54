"""The primitive API described as data: the text code synthesis shows a model.

The methods layer imports only this module from `env`, so it stays free of MuJoCo. The
signatures here are the real ones of `nesycr.env.api.PrimitiveAPI` (a test keeps them equal).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from nesycr.embodiment import Embodiment


class Family(StrEnum):
    PERCEPTION = "perception"
    ACTION = "action"


@dataclass(frozen=True)
class Primitive:
    """One function a policy may call: its signature, what it does, and which robot has it."""

    name: str
    signature: str
    doc: str
    family: Family
    embodiment: Embodiment | None = None
    """None: both robots; otherwise only this end effector."""

    @property
    def text(self) -> str:
        return f"def {self.name}{self.signature}:\n    \"\"\"{self.doc}\"\"\""

    def available_on(self, embodiment: Embodiment) -> bool:
        return self.embodiment is None or self.embodiment is embodiment


_P, _A = Family.PERCEPTION, Family.ACTION
_G, _S = Embodiment.GRIPPER, Embodiment.SUCTION

PRIMITIVES: tuple[Primitive, ...] = (
    Primitive("get_obj_names", "() -> list[str]", "Names of all objects in the scene, robot excluded.", _P),
    Primitive("is_obj_visible", "(obj_name: str) -> bool", "True if the object is in the scene.", _P),
    Primitive(
        "get_obj_pos",
        "(obj_name: str) -> list[float]",
        "Centre [x, y, z] of the object's axis-aligned bounding box in metres. For 'floor' (the table top) "
        "z is the table height 0.5.",
        _P,
    ),
    Primitive(
        "get_obj_bbox",
        "(obj_name: str) -> list[list[float]]",
        "Axis-aligned bounding box [[xmin, ymin, zmin], [xmax, ymax, zmax]] in world coordinates.",
        _P,
    ),
    Primitive("get_obj_size", "(obj_name: str) -> list[float]", "Size [dx, dy, dz]: bbox max minus min.", _P),
    Primitive(
        "gripper_is_open",
        "() -> bool",
        "True if the finger gripper is open (suction robot: if the vacuum is off).",
        _P,
    ),
    Primitive(
        "obj_in_gripper",
        "(obj_name: str) -> bool",
        "True if the object is between the fingertips (suction robot: at the suction cup).",
        _P,
    ),
    Primitive(
        "get_empty_floor_xy",
        "(obj_name: str) -> list[float]",
        "A free [x, y] on the table where the object fits without overlapping other objects and the "
        "robot can set it down; its current [x, y] if that is free already.",
        _P,
    ),
    Primitive(
        "move_gripper_to",
        "(obj_name: str, depth: float = 0.01, pointing_to: str = 'down') -> None",
        "Move the tool point to the object: pointing 'down' it stops depth metres below the object's top "
        "('left'/'right': inside its +y/-y face). The finger gripper turns to the object's yaw. The suction cup "
        "ignores depth and stops on the surface (1 cm above a handle). Raises an error if the object is "
        "unknown, out of the workspace, under another block, or blocked.",
        _A,
    ),
    Primitive(
        "move_to_position",
        "(pos: list[float], pointing_to: str = 'down', lift_clearance: float = 0.12, angle: float = 0.0) -> None",
        "Move the tool point to pos = [x, y, z], pointing 'down', 'left' (-y) or 'right' (+y), turned by angle "
        "(radians) about the pointing axis. It first rises lift_clearance metres, travels, and descends "
        "lift_clearance metres onto the goal (no rise when moving straight along the pointing axis).",
        _A,
    ),
    Primitive(
        "move_parallel",
        "(move_dir: str, offset: float, pointing_to: str = 'down') -> None",
        "Move the tool straight by offset metres (> 0) in move_dir: 'left' (-y), 'right' (+y), 'front' (+x, "
        "away from the robot), 'back' (-x) or 'up' (+z), keeping its yaw.",
        _A,
    ),
    Primitive("open_gripper", "() -> None", "Open the fingers and let go of any held object.", _A, _G),
    Primitive(
        "close_gripper",
        "() -> None",
        "Close the fingers; the first free object between the fingertips is held.",
        _A,
        _G,
    ),
    Primitive(
        "grasp_handle",
        "(handle_name: str) -> None",
        "Grasp a handle within 0.1 m of the tool point and close the fingers; while it is held, the lid or "
        "drawer follows the tool. Raises an error if the handle is too far or an object is held.",
        _A,
        _G,
    ),
    Primitive("release_handle", "() -> None", "Let go of the handle and open the fingers.", _A, _G),
    Primitive(
        "activate_vacuum",
        "() -> None",
        "Switch the suction on; the free object at the cup is held (counterpart of close_gripper).",
        _A,
        _S,
    ),
    Primitive(
        "deactivate_vacuum",
        "() -> None",
        "Switch the suction off and let go of the held object (counterpart of open_gripper).",
        _A,
        _S,
    ),
    Primitive(
        "attach_vacuum_handle",
        "(handle_name: str) -> None",
        "Attach the suction cup to a handle within 0.1 m of the tool point; while attached, the lid or drawer "
        "follows the tool (counterpart of grasp_handle).",
        _A,
        _S,
    ),
    Primitive(
        "detach_vacuum_handle",
        "() -> None",
        "Detach the suction cup from the handle (counterpart of release_handle).",
        _A,
        _S,
    ),
)

PRIMITIVE_NAMES: tuple[str, ...] = tuple(p.name for p in PRIMITIVES)
MOVE_DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "left": (0.0, -1.0, 0.0),
    "right": (0.0, 1.0, 0.0),
    "front": (1.0, 0.0, 0.0),
    "back": (-1.0, 0.0, 0.0),
    "up": (0.0, 0.0, 1.0),
}


def primitive(name: str) -> Primitive:
    for p in PRIMITIVES:
        if p.name == name:
            return p
    raise KeyError(f"{name!r} is not a primitive of the API; primitives: {list(PRIMITIVE_NAMES)}")


def primitives_for(embodiment: Embodiment) -> tuple[Primitive, ...]:
    """The primitives a policy for this end effector may call, in documentation order."""
    return tuple(p for p in PRIMITIVES if p.available_on(Embodiment.parse(embodiment)))


def api_reference(embodiment: Embodiment) -> str:
    """The documentation of the API for one robot, as shown to a code-writing model."""
    embodiment = Embodiment.parse(embodiment)
    robot = "a two-finger gripper" if embodiment is Embodiment.GRIPPER else "a vacuum suction cup"
    lines = [
        f"# Robot: Franka Panda arm with {robot}. Units: metres and radians. World frame: +x away from the robot,",
        "# 'left' is -y and 'right' is +y, +z up; the table top is at z = 0.5.",
        "# Every action raises an error when it cannot be done.",
    ]
    for family, title in ((Family.PERCEPTION, "Perception"), (Family.ACTION, "Action")):
        lines.append(f"\n# --- {title} API ---")
        lines.extend(p.text for p in primitives_for(embodiment) if p.family is family)
    return "\n".join(lines) + "\n"
