"""Hand-built symbolic demonstrations in the state observer's conventions (facts §5-6).

`Scene` plays primitive calls on a symbolic state the way the observer would report the
keyframes: approach adds GripperSurrounding, closing turns it into GripperHolding, a
carry swaps the support for OverOf, opening drops the object into or onto what it is
over. A motion to a handle changes nothing (handles are never "surrounded"), so it
leaves a no-change keyframe, as the real recordings do.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from nesycr.embodiment import Embodiment
from nesycr.methods.problem import TransferProblem
from nesycr.reasoning.offline.families import SUCTION, translate_atom
from nesycr.symbolic.atoms import Atom, State
from nesycr.symbolic.text import parse_atom


def atoms(*texts: str) -> set[Atom]:
    return {parse_atom(t) for t in texts}


class Scene:
    """A symbolic world that records one state per primitive call."""

    def __init__(self, objects: Iterable[str], facts: Iterable[str]) -> None:
        self.objects = tuple(objects)
        self.state: set[Atom] = atoms("(GripperOpen)", "(FingerGripper)", *facts)
        self.states: list[State] = [frozenset(self.state)]

    def _step(self, add: Iterable[str] = (), remove: Iterable[str] = ()) -> Scene:
        gone = atoms(*remove)
        missing = gone - self.state
        assert not missing, f"scene script removes atoms that are not there: {missing}"
        self.state = (self.state - gone) | atoms(*add)
        self.states.append(frozenset(self.state))
        return self

    def _rel(self, obj: str) -> str:
        for a in self.state:
            if a.predicate in {"OnTopOf", "InsideOf", "OverOf"} and a.args[0] == obj:
                return str(a)
        raise AssertionError(f"{obj} rests nowhere")

    def _leave(self) -> list[str]:
        """The tool moves away: whatever it surrounded, it no longer does."""
        return [str(a) for a in self.state if a.predicate == "GripperSurrounding"]

    def pick(self, obj: str) -> Scene:
        self._step([f"(GripperSurrounding {obj})"], self._leave())
        return self._step(
            ["(GripperClosed)", f"(GripperHolding {obj})"], ["(GripperOpen)", f"(GripperSurrounding {obj})"]
        )

    def carry(self, obj: str, over: str) -> Scene:
        return self._step([f"(OverOf {obj} {over})"], [self._rel(obj)])

    def drop(self, obj: str, into: str) -> Scene:
        return self._step(
            [f"(InsideOf {obj} {into})", "(GripperOpen)"],
            [f"(OverOf {obj} {into})", f"(GripperHolding {obj})", "(GripperClosed)"],
        )

    def place(self, obj: str, on: str) -> Scene:
        return self._step(
            [f"(OnTopOf {obj} {on})", "(GripperOpen)"],
            [f"(OverOf {obj} {on})", f"(GripperHolding {obj})", "(GripperClosed)"],
        )

    def put(self, obj: str, into: str) -> Scene:
        return self.pick(obj).carry(obj, into).drop(obj, into)

    def clear(self, obj: str, to: str) -> Scene:
        return self.pick(obj).carry(obj, to).place(obj, to)

    def turn(self, handle: str, part: str, to: str) -> Scene:
        """Grasp a handle, open or close its lid or drawer, let go."""
        was = "Closed" if to == "Open" else "Open"
        self._step([], self._leave())  # handles are never surrounded: often a no-change keyframe
        self._step(["(GripperClosed)", f"(GripperHolding {handle})"], ["(GripperOpen)"])
        extra = [a for a in map(str, self.state) if a.startswith(f"(OnTopOf {part} ")] if to == "Closed" else []
        self._step([f"({to} {part})"], [f"({was} {part})", *extra])
        return self._step(["(GripperOpen)"], ["(GripperClosed)", f"(GripperHolding {handle})"])

    def sweep(self, piece: str, into: str) -> Scene:
        self._step([f"(GripperSurrounding {piece})"], self._leave())
        return self._step([f"(InsideOf {piece} {into})"], [self._rel(piece)])


def suction(state: Iterable[Atom]) -> State:
    """The same scene seen on the suction robot."""
    return frozenset(translate_atom(a, SUCTION) for a in state)


def problem(
    demo: Scene,
    target_facts: Iterable[str],
    *,
    embodiment: Embodiment = Embodiment.GRIPPER,
    budget: int = 10,
    instruction: str = "do the task",
) -> TransferProblem:
    target: State = frozenset(atoms("(GripperOpen)", "(FingerGripper)", *target_facts))
    if embodiment is Embodiment.SUCTION:
        target = suction(target)
    return TransferProblem(
        instruction=instruction,
        demo_states=tuple(demo.states),
        demo_objects=demo.objects,
        target_state=target,
        target_objects=demo.objects,
        embodiment=embodiment,
        budget=budget,
    )


def renamed(p: TransferProblem, mapping: Mapping[str, str]) -> TransferProblem:
    def state(s: State) -> State:
        return frozenset(a.substitute(mapping) for a in s)

    return TransferProblem(
        instruction=p.instruction,
        demo_states=tuple(state(s) for s in p.demo_states),
        demo_objects=tuple(mapping[o] for o in p.demo_objects),
        target_state=state(p.target_state),
        target_objects=tuple(mapping[o] for o in p.target_objects),
        embodiment=p.embodiment,
        budget=p.budget,
    )


PICK = ("floor", "toy_box", "red_cube", "blue_cube")
PICK_FACTS = ("(OnTopOf toy_box floor)",)
HINGE = ("floor", "hinge_body", "hinge_lid", "hinge_handle", "apple", "orange")
HINGE_FACTS = ("(OnTopOf hinge_body floor)",)
DRAWER = ("floor", "drawer_body", "bottom_drawer", "bottom_drawer_handle", "top_drawer", "top_drawer_handle", "cyl")
SWEEP = ("floor", "board", "right_chess_box", "left_chess_box", "white_rook")
SWEEP_FACTS = (
    "(OnTopOf board floor)",
    "(OnTopOf right_chess_box floor)",
    "(OnTopOf left_chess_box floor)",
)


def pick_place_demo() -> Scene:
    s = Scene(PICK, [*PICK_FACTS, "(OnTopOf red_cube floor)", "(OnTopOf blue_cube floor)"])
    return s.put("red_cube", "toy_box").put("blue_cube", "toy_box")


def hinge_demo() -> Scene:
    """Lid open: put both fruits into the body, close the lid."""
    s = Scene(HINGE, [*HINGE_FACTS, "(Open hinge_lid)", "(OnTopOf apple floor)", "(OnTopOf orange floor)"])
    return s.put("apple", "hinge_body").put("orange", "hinge_body").turn("hinge_handle", "hinge_lid", "Closed")


def drawer_demo(start_closed: bool = False) -> Scene:
    facts = ["(OnTopOf drawer_body floor)", "(Closed top_drawer)", "(OnTopOf cyl floor)"]
    facts.append("(Closed bottom_drawer)" if start_closed else "(Open bottom_drawer)")
    s = Scene(DRAWER, facts)
    if start_closed:
        s.turn("bottom_drawer_handle", "bottom_drawer", "Open")
    return s.put("cyl", "bottom_drawer").turn("bottom_drawer_handle", "bottom_drawer", "Closed")


def sweep_demo() -> Scene:
    s = Scene(SWEEP, [*SWEEP_FACTS, "(OnTopOf white_rook board)"])
    return s.sweep("white_rook", "left_chess_box")


CUBES = ("red_cube", "blue_cube", "yellow_cube", "green_cube", "purple_cube")
PIECES = ("white_rook", "black_knight", "white_bishop")
FRUITS = ("apple", "orange", "lemon")
CYLINDERS = ("c1", "c2", "c3", "c4")
COMPOSITE = (
    "floor", "toy_box", *CUBES, "board", "right_chess_box", "left_chess_box", *PIECES,
    "hinge_body", "hinge_lid", "hinge_handle", *FRUITS,
    "drawer_body", "bottom_drawer", "bottom_drawer_handle", "top_drawer", "top_drawer_handle", *CYLINDERS,
)  # fmt: skip
COMPOSITE_FACTS = (*PICK_FACTS, *SWEEP_FACTS, *HINGE_FACTS, "(OnTopOf drawer_body floor)")


def composite_demo() -> Scene:
    """A high-density episode with no obstacles: all four subtasks, in config order."""
    facts = [
        *COMPOSITE_FACTS,
        *(f"(OnTopOf {c} floor)" for c in CUBES),
        *(f"(OnTopOf {p} board)" for p in PIECES),
        "(Open hinge_lid)",
        *(f"(OnTopOf {f} floor)" for f in FRUITS),
        "(Open bottom_drawer)",
        "(Closed top_drawer)",
        *(f"(OnTopOf {c} drawer_body)" for c in CYLINDERS),
    ]
    s = Scene(COMPOSITE, facts)
    for cube in CUBES:
        s.put(cube, "toy_box")
    for piece in PIECES:
        s.sweep(piece, "left_chess_box" if piece.startswith("white") else "right_chess_box")
    for fruit in FRUITS:
        s.put(fruit, "hinge_body")
    s.turn("hinge_handle", "hinge_lid", "Closed")
    for cylinder in CYLINDERS:
        s.put(cylinder, "bottom_drawer")
    return s.turn("bottom_drawer_handle", "bottom_drawer", "Closed")


COMPOSITE_OBSTACLES = (
    *COMPOSITE_FACTS,
    "(OnTopOf red_cube floor)", "(OnTopOf blue_cube red_cube)", "(OnTopOf yellow_cube blue_cube)",
    "(OnTopOf green_cube floor)", "(OnTopOf purple_cube floor)",
    "(InsideOf white_rook right_chess_box)", "(InsideOf black_knight left_chess_box)", "(OnTopOf white_bishop board)",
    "(Closed hinge_lid)", "(OnTopOf apple hinge_lid)", "(OnTopOf orange floor)", "(OnTopOf lemon floor)",
    "(Closed bottom_drawer)", "(Open top_drawer)", "(OnTopOf top_drawer bottom_drawer_handle)",
    *(f"(OnTopOf {c} drawer_body)" for c in CYLINDERS),
)  # fmt: skip
"""Every obstacle of level 2 at once: a three-high stack, both pieces in the wrong box, a fruit on
the closed lid, the bottom drawer closed under an open top drawer."""
