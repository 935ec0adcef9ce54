"""The benchmark's objects, built from primitive shapes (no meshes).

An object is a tree of `Link`s, each a named body made of axis-aligned `Part`s. The tree
is plain data, so the layout code can compute any link's world AABB at any joint values
(`link_aabbs`) before any simulator is involved; a backend turns it into bodies, geoms and
joints (`nesycr.env.mujoco.bodies`).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np

from nesycr.env.geometry import Vec3, aabb_from_center, rotation_about, union, yaw_matrix
from nesycr.env.interfaces import ObjectKind
from nesycr.errors import EnvError

RGBA = tuple[float, float, float, float]

COLOURS: Mapping[str, RGBA] = {
    "red": (0.85, 0.12, 0.12, 1.0),
    "blue": (0.15, 0.30, 0.85, 1.0),
    "yellow": (0.92, 0.82, 0.15, 1.0),
    "green": (0.15, 0.65, 0.25, 1.0),
    "purple": (0.55, 0.20, 0.70, 1.0),
}
"""The five block colours, in the reference's list order (the RNG shuffles this order)."""

CHESS_COLOURS: Mapping[str, RGBA] = {"white": (0.93, 0.92, 0.86, 1.0), "black": (0.10, 0.10, 0.10, 1.0)}
WOOD: RGBA = (0.62, 0.45, 0.28, 1.0)
CABINET: RGBA = (0.80, 0.78, 0.72, 1.0)
HANDLE: RGBA = (0.25, 0.25, 0.28, 1.0)
FRUIT_COLOURS: Mapping[str, RGBA] = {
    "apple": (0.80, 0.10, 0.10, 1.0),
    "orange": (0.98, 0.55, 0.08, 1.0),
    "lemon": (0.98, 0.90, 0.25, 1.0),
}

@dataclass(frozen=True)
class Part:
    """One primitive geom, axis-aligned in its link frame; `size` uses MuJoCo's convention
    (box and ellipsoid: half extents; sphere: (r,); cylinder: (r, half height))."""

    shape: str
    size: tuple[float, ...]
    pos: Vec3 = (0.0, 0.0, 0.0)
    rgba: RGBA = WOOD

    def __post_init__(self) -> None:
        arity = {"box": 3, "sphere": 1, "cylinder": 2, "ellipsoid": 3}
        if self.shape not in arity:
            raise EnvError(f"unknown part shape {self.shape!r}: use one of {sorted(arity)}")
        if len(self.size) != arity[self.shape] or min(self.size) <= 0:
            raise EnvError(
                f"{self.shape} part needs {arity[self.shape]} positive size values, got {self.size}"
            )

    def world_aabb(self, origin: np.ndarray, rot: np.ndarray) -> np.ndarray:
        """Exact world AABB of this primitive when its link frame is at (origin, rot)."""
        c = origin + rot @ np.asarray(self.pos)
        s = self.size
        if self.shape == "box":
            half = np.abs(rot) @ np.asarray(s)
        elif self.shape == "sphere":
            half = np.full(3, s[0])
        elif self.shape == "ellipsoid":
            half = np.sqrt((rot**2) @ (np.asarray(s) ** 2))
        else:
            r, h = s
            axis_z = np.abs(rot[:, 2])
            half = r * np.sqrt(np.clip(1.0 - axis_z**2, 0.0, None)) + h * axis_z
        return aabb_from_center(c, half)


@dataclass(frozen=True)
class JointSpec:
    """A revolute (`hinge`) or prismatic (`slide`) joint between a link and its parent."""

    name: str
    kind: str
    axis: Vec3
    range: tuple[float, float]
    initial: float
    damping: float

    def __post_init__(self) -> None:
        if self.kind not in ("hinge", "slide"):
            raise EnvError(f"joint {self.name}: kind must be 'hinge' or 'slide', got {self.kind!r}")
        lo, hi = self.range
        if not lo < hi or not lo <= self.initial <= hi:
            raise EnvError(f"joint {self.name}: initial {self.initial} outside range {self.range}")


@dataclass(frozen=True)
class Link:
    """A named body. `pos`/`frame_axis`/`frame_angle` place it in its parent at joint value 0."""

    name: str
    kind: ObjectKind
    parts: tuple[Part, ...]
    pos: Vec3 = (0.0, 0.0, 0.0)
    frame_axis: Vec3 = (0.0, 0.0, 1.0)
    frame_angle: float = 0.0
    joint: JointSpec | None = None
    children: tuple[Link, ...] = ()
    colour: str | None = None
    density: float = 600.0

    def walk(self) -> Iterator[Link]:
        """Depth-first, parent before children: the reference's insertion order for assemblies."""
        yield self
        for child in self.children:
            yield from child.walk()


@dataclass(frozen=True)
class Placed:
    """An object tree placed in the world: root at `pos` turned by `yaw`; `free` adds a free joint."""

    root: Link
    pos: Vec3
    yaw: float = 0.0
    free: bool = False
    group: str | None = None
    joint_values: Mapping[str, float] = field(default_factory=dict)
    """Initial joint values that override each JointSpec's `initial` (obstacle levels set these)."""

    def moved(self, pos: Vec3) -> Placed:
        return Placed(self.root, pos, self.yaw, self.free, self.group, self.joint_values)

    def joint_value(self, joint: JointSpec) -> float:
        value = self.joint_values.get(joint.name, joint.initial)
        lo, hi = joint.range
        if not lo <= value <= hi:
            raise EnvError(f"joint {joint.name}: value {value} outside its range {joint.range}")
        return value


def _joint_transform(joint: JointSpec, value: float) -> tuple[np.ndarray, np.ndarray]:
    if joint.kind == "hinge":
        return np.zeros(3), rotation_about(joint.axis, value)
    axis = np.asarray(joint.axis, dtype=float)
    return axis / np.linalg.norm(axis) * value, np.eye(3)


def link_frames(
    link: Link, origin: np.ndarray, rot: np.ndarray, placed: Placed, joints: Mapping[str, float] | None
) -> Iterator[tuple[Link, np.ndarray, np.ndarray]]:
    o = origin + rot @ np.asarray(link.pos, dtype=float)
    r = rot @ rotation_about(link.frame_axis, link.frame_angle)
    if link.joint is not None:
        value = (
            joints[link.joint.name]
            if joints and link.joint.name in joints
            else placed.joint_value(link.joint)
        )
        shift, turn = _joint_transform(link.joint, value)
        o = o + r @ shift
        r = r @ turn
    yield link, o, r
    for child in link.children:
        yield from link_frames(child, o, r, placed, joints)


def link_aabbs(placed: Placed, joints: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
    """World AABB of every link of a placed object, at its initial joint values or at `joints`."""
    frames = link_frames(
        placed.root, np.asarray(placed.pos, dtype=float), yaw_matrix(placed.yaw), placed, joints
    )
    return {link.name: union(p.world_aabb(o, r) for p in link.parts) for link, o, r in frames}


def root_aabb(placed: Placed) -> np.ndarray:
    return link_aabbs(placed)[placed.root.name]


def assembly_aabb(placed: Placed, joints: Mapping[str, float] | None = None) -> np.ndarray:
    return union(link_aabbs(placed, joints).values())


def _tray(outer: Vec3, base: float, wall: float, rgba: RGBA) -> tuple[Part, ...]:
    """An open box: base plate and four walls, origin at the bottom centre."""
    x, y, _z = (v / 2 for v in outer)
    h = (outer[2] - base) / 2
    zc = base + h
    w = wall / 2
    return (
        Part("box", (x, y, base / 2), (0.0, 0.0, base / 2), rgba),
        Part("box", (w, y, h), (x - w, 0.0, zc), rgba),
        Part("box", (w, y, h), (-x + w, 0.0, zc), rgba),
        Part("box", (x - wall, w, h), (0.0, y - w, zc), rgba),
        Part("box", (x - wall, w, h), (0.0, -y + w, zc), rgba),
    )


def cube(colour: str) -> Link:
    return Link(
        f"{colour}_cube",
        ObjectKind.CUBE,
        (Part("box", (0.015, 0.015, 0.015), rgba=COLOURS[colour]),),
        colour=colour,
    )


def cylinder(colour: str) -> Link:
    return Link(
        f"{colour}_cylinder",
        ObjectKind.CYLINDER,
        (Part("cylinder", (0.015, 0.015), rgba=COLOURS[colour]),),
        colour=colour,
    )


def toy_box() -> Link:
    """The open tray of pick_place: 0.14 x 0.15 x 0.045 m."""
    return Link("toy_box", ObjectKind.TOY_BOX, _tray((0.14, 0.15, 0.045), 0.005, 0.005, WOOD))


def chess_box(side: str, colour: str) -> Link:
    """A sweep tray: 0.16 x 0.08 m, 3 mm base, 3 mm walls rising 23 mm above it."""
    return Link(
        f"{side}_chess_box",
        ObjectKind.CHESS_BOX,
        _tray((0.16, 0.08, 0.026), 0.003, 0.003, CHESS_COLOURS[colour]),
        colour=colour,
    )


BOARD_SIZE: Vec3 = (0.20, 0.09, 0.03)
"""Thick enough (30 mm) that a piece pushed off its long edge clears the 26 mm tray wall."""


def board() -> Link:
    x, y, z = (v / 2 for v in BOARD_SIZE)
    light, dark = (0.85, 0.80, 0.68, 1.0), (0.35, 0.25, 0.18, 1.0)
    squares = tuple(
        Part(
            "box",
            (x / 4, y / 2, 0.0005),
            (-x + x / 4 * (2 * i + 1), -y / 2 + y * j, 2 * z + 0.0005),
            light if (i + j) % 2 == 0 else dark,
        )
        for i in range(4)
        for j in range(2)
    )
    return Link("board", ObjectKind.BOARD, (Part("box", (x, y, z), (0.0, 0.0, z), dark), *squares))


def chess_piece(colour: str, figure: str) -> Link:
    """Stacked primitives, origin at the base centre; 34-41 mm tall, 18 mm wide."""
    rgba = CHESS_COLOURS[colour]
    base = Part("cylinder", (0.009, 0.004), (0.0, 0.0, 0.004), rgba)
    if figure == "rook":
        parts = (
            base,
            Part("cylinder", (0.007, 0.011), (0.0, 0.0, 0.019), rgba),
            Part("box", (0.0085, 0.0085, 0.003), (0.0, 0.0, 0.033), rgba),
        )
    elif figure == "knight":
        parts = (
            base,
            Part("box", (0.005, 0.006, 0.010), (-0.002, 0.0, 0.018), rgba),
            Part("box", (0.009, 0.005, 0.004), (0.002, 0.0, 0.030), rgba),
        )
    elif figure == "bishop":
        parts = (
            base,
            Part("cylinder", (0.006, 0.012), (0.0, 0.0, 0.020), rgba),
            Part("sphere", (0.0065,), (0.0, 0.0, 0.0345), rgba),
        )
    else:
        raise EnvError(f"unknown chess figure {figure!r}: use rook, knight or bishop")
    return Link(f"{colour}_{figure}", ObjectKind.PIECE, parts, colour=colour)


FRUIT_SHAPES: Mapping[str, Part] = {
    "apple": Part("sphere", (0.033,), rgba=FRUIT_COLOURS["apple"]),
    "orange": Part("sphere", (0.036,), rgba=FRUIT_COLOURS["orange"]),
    "lemon": Part("ellipsoid", (0.036, 0.027, 0.027), rgba=FRUIT_COLOURS["lemon"]),
}
"""Apple and orange are spheres, the lemon an ellipsoid lying along x; origin at the centre."""
ROUND_FRUITS = frozenset(name for name, part in FRUIT_SHAPES.items() if part.shape == "sphere")
"""Fruits that look the same from above at any yaw, whatever they rolled to."""


def fruit(name: str) -> Link:
    if name not in FRUIT_SHAPES:
        raise EnvError(f"unknown fruit {name!r}: use one of {sorted(FRUIT_SHAPES)}")
    return Link(name, ObjectKind.FRUIT, (FRUIT_SHAPES[name],), density=400.0)


HINGE_BODY_SIZE: Vec3 = (0.15, 0.16, 0.08)
HINGE_CLOSED = -0.785
HINGE_RANGE = (-0.785, 0.8)
HINGE_OPEN = 0.785


def hinge_box(lid: float = HINGE_OPEN) -> Link:
    """Body tray, lid hinged along y at the body's far (+x) top edge, handle lip at the lid's free edge.

    At q = -0.785 the lid lies flat; positive q lifts its free edge, so +0.785 is upright.
    """
    x, y, z = (v / 2 for v in HINGE_BODY_SIZE)
    t = 0.003
    handle = Link(
        "hinge_handle",
        ObjectKind.HINGE_HANDLE,
        (Part("box", (0.012, 0.03, t), (-2 * x - 0.012, 0.0, t), HANDLE),),
    )
    lid_link = Link(
        "hinge_lid",
        ObjectKind.HINGE_LID,
        (Part("box", (x, y, t), (-x, 0.0, t), WOOD),),
        pos=(x, 0.0, 2 * z),
        frame_axis=(0.0, 1.0, 0.0),
        frame_angle=-HINGE_CLOSED,
        joint=JointSpec("hinge_lid/joint", "hinge", (0.0, 1.0, 0.0), HINGE_RANGE, lid, 1.0),
        children=(handle,),
        density=300.0,
    )
    return Link(
        "hinge_body", ObjectKind.HINGE_BODY, _tray(HINGE_BODY_SIZE, 0.005, 0.005, WOOD), children=(lid_link,)
    )


DRAWER_RANGE = (0.0, 0.123)
CABINET_SIZE: Vec3 = (0.16, 0.14, 0.28)
"""Local frame: depth along x, open front at -x (yaw 90 deg turns it to world -y), width y, height z."""


def _drawer(prefix: str, z0: float, value: float) -> Link:
    c = CABINET_SIZE
    handle = Link(
        f"{prefix}_drawer_handle",
        ObjectKind.DRAWER_HANDLE,
        (Part("box", (0.008, 0.03, 0.006), (-0.008, 0.0, 0.061), HANDLE),),
    )
    parts = (
        Part("box", (0.004, 0.061, 0.061), (0.004, 0.0, 0.061), CABINET),
        Part("box", (0.0705, 0.058, 0.003), (0.0745, 0.0, 0.003), CABINET),
        Part("box", (0.003, 0.058, 0.035), (0.142, 0.0, 0.038), CABINET),
        Part("box", (0.0705, 0.003, 0.035), (0.0745, 0.055, 0.038), CABINET),
        Part("box", (0.0705, 0.003, 0.035), (0.0745, -0.055, 0.038), CABINET),
    )
    return Link(
        f"{prefix}_drawer",
        ObjectKind.DRAWER,
        parts,
        pos=(-c[0] / 2, 0.0, z0),
        joint=JointSpec(f"{prefix}_drawer/joint", "slide", (-1.0, 0.0, 0.0), DRAWER_RANGE, value, 10.0),
        children=(handle,),
        density=300.0,
    )


def cabinet(bottom: float = 0.0, top: float = 0.0) -> Link:
    """Two-drawer cabinet; each drawer slides out 0.123 m through the -x front on its own joint."""
    x, y, z = (v / 2 for v in CABINET_SIZE)
    t = 0.004
    shell = (
        Part("box", (x, y, t), (0.0, 0.0, t), CABINET),
        Part("box", (x, y, t), (0.0, 0.0, 2 * z - t), CABINET),
        Part("box", (t, y, z - 2 * t), (x - t, 0.0, z), CABINET),
        Part("box", (x, t, z - 2 * t), (0.0, y - t, z), CABINET),
        Part("box", (x, t, z - 2 * t), (0.0, -y + t, z), CABINET),
        Part("box", (x - t, y - 2 * t, t), (-t, 0.0, z), CABINET),
    )
    return Link(
        "drawer_body",
        ObjectKind.DRAWER_BODY,
        shell,
        children=(_drawer("bottom", 2 * t + 0.002, bottom), _drawer("top", z + t + 0.002, top)),
    )
