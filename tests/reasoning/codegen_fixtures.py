"""Hand-written procedures of each kind, and a recording stand-in for the primitive API.

The procedures are the operators a demonstration of each subtask yields (one per
primitive the expert calls), written with either end effector's predicates. The fake API
holds fixed boxes and records every action call, so a test can run a generated program
and read back which primitives it called, in which order, with which arguments.
"""

from __future__ import annotations

import builtins
from collections.abc import Callable, Mapping
from typing import Any

from nesycr.embodiment import Embodiment
from nesycr.env.api_spec import primitives_for
from nesycr.policy.vocabulary import SAFE_BUILTINS
from nesycr.reasoning.offline.families import Family, family_of
from nesycr.symbolic import Atom, Literal, Operator

Box = list[list[float]]


def _lit(text: str, positive: bool = True) -> Literal:
    name, *args = text.split()
    return Literal(Atom(name, tuple(args)), positive)


def make_op(name: str, *, pre: tuple[str, ...] = (), add: tuple[str, ...] = (), rm: tuple[str, ...] = ()) -> Operator:
    return Operator(
        name,
        tuple(_lit(p) for p in pre),
        tuple(_lit(a) for a in add) + tuple(_lit(r, False) for r in rm),
    )


class Ops:
    """Operator builders for one end effector's predicate family."""

    def __init__(self, embodiment: Embodiment) -> None:
        self.f: Family = family_of(embodiment)

    def approach(self, x: str) -> Operator:
        f = self.f
        return make_op(f"Approach_{x}", pre=(f.free,), add=(f"{f.near} {x}",))

    def grasp(self, x: str) -> Operator:
        f = self.f
        return make_op(
            f"Grasp_{x}", pre=(f"{f.near} {x}",), add=(f"{f.hold} {x}", f.engaged), rm=(f.free, f"{f.near} {x}")
        )

    def carry_over(self, x: str, c: str, support: str) -> Operator:
        return make_op(
            f"Carry_{x}_over_{c}", pre=(f"{self.f.hold} {x}",), add=(f"OverOf {x} {c}",), rm=(f"OnTopOf {x} {support}",)
        )

    def carry_onto(self, x: str, s: str, old: str) -> Operator:
        return make_op(
            f"Carry_{x}_onto_{s}", pre=(f"{self.f.hold} {x}",), add=(f"OnTopOf {x} {s}",), rm=(f"OnTopOf {x} {old}",)
        )

    def drop_in(self, x: str, c: str) -> Operator:
        f = self.f
        return make_op(
            f"Drop_{x}_into_{c}",
            pre=(f"{f.hold} {x}", f"OverOf {x} {c}"),
            add=(f"InsideOf {x} {c}", f.free),
            rm=(f.engaged, f"{f.hold} {x}", f"OverOf {x} {c}"),
        )

    def release(self, x: str, *, stays: bool = False) -> Operator:
        f = self.f
        add = (f.free, f"{f.near} {x}") if stays else (f.free,)
        return make_op(f"Release_{x}", pre=(f"{f.hold} {x}",), add=add, rm=(f.engaged, f"{f.hold} {x}"))

    def push(self, x: str, s: str, c: str) -> Operator:
        return make_op(
            f"Push_{x}_into_{c}", pre=(f"{self.f.near} {x}",), add=(f"InsideOf {x} {c}",), rm=(f"OnTopOf {x} {s}",)
        )

    def drag(self, x: str, s: str, c: str) -> Operator:
        return make_op(
            f"Drag_{x}_into_{c}", pre=(f"{self.f.hold} {x}",), add=(f"InsideOf {x} {c}",), rm=(f"OnTopOf {x} {s}",)
        )

    def open_part(self, c: str, h: str) -> Operator:
        return make_op(f"Open_{c}", pre=(f"{self.f.hold} {h}", f"Closed {c}"), add=(f"Open {c}",), rm=(f"Closed {c}",))

    def close_part(self, c: str, h: str) -> Operator:
        return make_op(f"Close_{c}", pre=(f"{self.f.hold} {h}", f"Open {c}"), add=(f"Closed {c}",), rm=(f"Open {c}",))

    def retreat(self, x: str) -> Operator:
        return make_op(f"Retreat_from_{x}", pre=(f"{self.f.near} {x}",), rm=(f"{self.f.near} {x}",))


def pick_place(e: Embodiment, cubes: tuple[str, ...] = ("red_cube", "blue_cube")) -> tuple[Operator, ...]:
    o = Ops(e)
    out: list[Operator] = []
    for cube in cubes:
        out += [o.approach(cube), o.grasp(cube), o.carry_over(cube, "toy_box", "floor"), o.drop_in(cube, "toy_box")]
    return tuple(out)


def unstack(e: Embodiment) -> tuple[Operator, ...]:
    o = Ops(e)
    return (
        o.approach("blue_cube"),
        o.grasp("blue_cube"),
        o.carry_onto("blue_cube", "floor", "red_cube"),
        o.release("blue_cube", stays=True),
        o.approach("red_cube"),
        o.grasp("red_cube"),
        o.carry_over("red_cube", "toy_box", "floor"),
        o.drop_in("red_cube", "toy_box"),
    )


def sweep(e: Embodiment) -> tuple[Operator, ...]:
    o = Ops(e)
    if e is Embodiment.GRIPPER:
        return (o.approach("white_rook"), o.push("white_rook", "board", "left_chess_box"))
    return (
        o.approach("white_rook"),
        o.grasp("white_rook"),
        o.drag("white_rook", "board", "left_chess_box"),
        o.release("white_rook"),
    )


def articulate(e: Embodiment, part: str, handle: str, *, opening: bool) -> tuple[Operator, ...]:
    o = Ops(e)
    move = o.open_part(part, handle) if opening else o.close_part(part, handle)
    return (o.approach(handle), o.grasp(handle), move, o.release(handle, stays=True), o.retreat(handle))


FLOOR: Box = [[0.0, -1.0, 0.0], [1.0, 1.0, 0.5]]
FREE_XY = [0.30, -0.30]


def cube_at(x: float, y: float, bottom: float = 0.5, h: float = 0.03) -> Box:
    return [[x - h / 2, y - h / 2, bottom], [x + h / 2, y + h / 2, bottom + h]]


TABLETOP: dict[str, Box] = {
    "floor": FLOOR,
    "toy_box": [[0.33, 0.125, 0.5], [0.47, 0.275, 0.545]],
    "red_cube": cube_at(0.40, -0.10),
    "blue_cube": cube_at(0.40, -0.10, bottom=0.53),
    "yellow_cube": cube_at(0.45, -0.05),
    "green_cube": cube_at(0.35, -0.05),
    "purple_cube": cube_at(0.45, -0.15),
    "board": [[0.25, 0.155, 0.5], [0.45, 0.245, 0.53]],
    "right_chess_box": [[0.27, 0.247, 0.5], [0.43, 0.327, 0.526]],
    "left_chess_box": [[0.27, 0.073, 0.5], [0.43, 0.153, 0.526]],
    "white_rook": [[0.341, 0.191, 0.53], [0.359, 0.209, 0.57]],
}
"""pick_place and sweep objects; the rook sits on the board, 0.087 m right of the left tray."""

LID_FLAT: dict[str, Box] = {
    "floor": FLOOR,
    "hinge_body": [[0.575, 0.12, 0.5], [0.725, 0.28, 0.58]],
    "hinge_lid": [[0.575, 0.12, 0.58], [0.725, 0.28, 0.586]],
    "hinge_handle": [[0.551, 0.17, 0.58], [0.575, 0.23, 0.586]],
}
"""A closed lid hinged at the body's far (+x) top edge; the handle lip sticks out at -x."""

LID_UPRIGHT: dict[str, Box] = {
    "floor": FLOOR,
    "hinge_body": [[0.575, 0.12, 0.5], [0.725, 0.28, 0.58]],
    "hinge_lid": [[0.719, 0.12, 0.58], [0.725, 0.28, 0.73]],
    "hinge_handle": [[0.719, 0.17, 0.73], [0.725, 0.23, 0.754]],
    "apple": [[0.617, 0.167, 0.505], [0.683, 0.233, 0.571]],
}
"""The same box with the lid standing open above its hinge and an apple already inside."""

CABINET: dict[str, Box] = {
    "floor": FLOOR,
    "drawer_body": [[0.57, 0.17, 0.5], [0.73, 0.33, 0.78]],
    "bottom_drawer": [[0.589, 0.047, 0.51], [0.711, 0.192, 0.632]],
    "bottom_drawer_handle": [[0.62, 0.031, 0.561], [0.68, 0.047, 0.573]],
}
"""A cabinet whose drawers slide out through its -y front; the bottom drawer is pulled out."""


Call = tuple[str, tuple[Any, ...], dict[str, Any]]


class FakeApi:
    """Fixed boxes, recorded actions: enough of the primitive API to run a program."""

    def __init__(self, boxes: Mapping[str, Box], embodiment: Embodiment) -> None:
        self.boxes = {k: [list(v[0]), list(v[1])] for k, v in boxes.items()}
        self.embodiment = embodiment
        self.calls: list[Call] = []

    def _box(self, name: str) -> Box:
        if name not in self.boxes:
            raise KeyError(f"unknown object {name!r}")
        return self.boxes[name]

    def get_obj_names(self) -> list[str]:
        return list(self.boxes)

    def is_obj_visible(self, name: str) -> bool:
        return name in self.boxes

    def get_obj_bbox(self, name: str) -> Box:
        b = self._box(name)
        return [list(b[0]), list(b[1])]

    def get_obj_pos(self, name: str) -> list[float]:
        b = self._box(name)
        pos = [(lo + hi) / 2 for lo, hi in zip(b[0], b[1], strict=True)]
        if name == "floor":
            pos[2] = 0.5
        return pos

    def get_obj_size(self, name: str) -> list[float]:
        b = self._box(name)
        return [hi - lo for lo, hi in zip(b[0], b[1], strict=True)]

    def gripper_is_open(self) -> bool:
        return True

    def obj_in_gripper(self, name: str) -> bool:
        self._box(name)
        return False

    def get_empty_floor_xy(self, name: str) -> list[float]:
        self._box(name)
        return list(FREE_XY)

    def namespace(self) -> dict[str, Callable[..., Any]]:
        """The program's globals: this robot's primitives (actions recorded) and the sandbox's builtins."""
        names: dict[str, Any] = {"__builtins__": {n: getattr(builtins, n) for n in SAFE_BUILTINS}}
        for primitive in primitives_for(self.embodiment):
            reader = getattr(self, primitive.name, None)
            names[primitive.name] = reader if reader is not None else self._recorder(primitive.name)
        return names

    def _recorder(self, name: str) -> Callable[..., None]:
        def record(*args: Any, **kwargs: Any) -> None:
            self.calls.append((name, args, kwargs))

        return record

    def run(self, source: str) -> list[Call]:
        exec(compile(source, "<policy>", "exec"), self.namespace())
        return self.calls


def call_names(calls: list[Call]) -> list[str]:
    return [name for name, _, _ in calls]


def api_names(embodiment: Embodiment) -> frozenset[str]:
    return frozenset(p.name for p in primitives_for(embodiment))
