"""The offline code writer: one policy program from an adapted procedure, operator by operator.

It stands in for the VLM's code synthesis. It reads only the request: each operator's
effects (what must become true) and the objects they name, and the target end effector.
Effects are compiled in a fixed order (approach, grasp, motion, release), each into calls
of the target's primitives; every geometric decision (where a free spot is, which way a
drawer slides, where a lid's hinge is) is left to the program, which reads positions and
sizes fresh right before each motion. Object names are only passed through, so renaming
every object renames the program and changes nothing else. An effect it cannot compile
is a `ReasonerError` naming the operator and the effect, never a skipped step.

Demonstrated operators carry the observer's view of each keyframe, read as a person reads
states: an approach or a grasp moves no object (what changes is the object settling); a
carried object goes straight to where it ends up (the container it is dropped into, else
its first support, possibly shown one keyframe after the release); an approach is for what
the next operator grasps; a handle is whatever is held while something opens or closes.
"""

from __future__ import annotations

from collections.abc import Sequence

from nesycr.embodiment import Embodiment
from nesycr.errors import OperatorRefused, ReasonerError
from nesycr.reasoning.offline import effects as read
from nesycr.reasoning.offline.codegen_helpers import (
    ENGAGE_CALL,
    GRASP_HANDLE,
    HELPERS,
    RELEASE_CALL,
    RELEASE_HANDLE,
    helper_source,
)
from nesycr.reasoning.offline.codegen_state import ProgramStep, ToolState
from nesycr.reasoning.offline.families import OPENNESS, PHYSICAL, family_of
from nesycr.reasoning.protocol import CodeRequest
from nesycr.symbolic.atoms import Atom
from nesycr.symbolic.operators import Operator

LIFT = 0.10
"""How far a held object is raised straight up when an operator only takes it off its support."""
RETREAT = 0.05
"""How far the tool backs up when an operator only ends its surrounding or alignment."""
SWEEP_DEPTH_DIVISOR = 1.3
"""A gripper approach for a push goes h / 1.3 below the top, as the reference expert's does (grasp: h / 2)."""
HANDLE_FRONT_GAP = 0.03
"""A closed drawer's handle is held pointing down this far in front of its bar (m), as the expert does."""


def write_program(request: CodeRequest) -> str:
    """The policy program for `request.procedure` on `request.embodiment`, deterministically."""
    return _Writer(request).write()


class _Writer:
    def __init__(self, request: CodeRequest) -> None:
        self.request = request
        self.embodiment = Embodiment.parse(request.embodiment)
        self.family = family_of(self.embodiment)
        self.procedure: tuple[Operator, ...] = tuple(request.procedure)
        self.handles = read.handles_of(self.procedure, self.family)
        self.tool = ToolState()
        self.used: set[str] = set()

    def write(self) -> str:
        body: list[str] = []
        for index, op in enumerate(self.procedure):
            body.append("")
            body.append(f"# {index + 1}. {op.name}")
            try:
                body.extend(self._operator(index, op))
            except ReasonerError as exc:
                raise OperatorRefused(op.name, str(exc), tuple(map(str, op.effects))) from exc
        header = [f"# Policy for the {self.embodiment.value} robot, written by the offline code writer."]
        header += [f"# Instruction: {line}" for line in self.request.instruction.strip().splitlines()]
        if not self.procedure:
            header.append("# The procedure is empty: there is nothing to do.")
        helpers = [helper_source(name, self.embodiment) for name in HELPERS if name in self._closure()]
        parts = ["\n".join(header), *helpers, "\n".join(body).strip("\n")]
        return "\n\n\n".join(p for p in parts if p) + "\n"

    def _rise(self, offset: float) -> str:
        self.used.add("rise")
        return f"rise({offset})"

    def _closure(self) -> set[str]:
        """The helpers used and all they call: a helper is defined after those it calls."""
        names = set(self.used)
        for name in reversed(HELPERS):
            if name in names:
                names.update(HELPERS[name])
        return names

    # -- one operator ----------------------------------------------------------------

    def _operator(self, index: int, op: Operator) -> list[str]:
        read.check_effects(op, self.embodiment, self.request.objects)
        fam = self.family
        step = ProgramStep()
        opens = Atom(fam.free) in op.add
        released = self._released(op, opens)
        approached = self._approached(op)
        if released is not None or opens:
            # Letting go leaves the tool where it is: whatever it surrounds now, it did not move to.
            step.explained.update(a for a in op.add if a.predicate == fam.near)
            approached = None
        elif approached is not None:
            step.explained.add(Atom(fam.near, (approached,)))
            target = self._approach_target(index, approached)
            if self._opened_next(index + 1, target) is not None:
                # The grasp that follows faces the handle itself; from above the arm would sweep the cabinet top.
                step.lines.append(f'# the grasp that follows brings the tool to "{target}" from the front')
                self.tool.near, self.tool.placed = target, False
            else:
                step.lines += self._reach_handle(index, target, grasped_at=index + 1)
        grasped = self._grasp_step(index, op, step)
        mode = self._motion_step(index, op, approached, grasped, released, step)
        if released is not None or opens or mode == "coarse":
            self._release_step(op, released, step)
        if not step.lines and any(a.predicate == fam.near for a in op.delete):
            step.lines.append(self._rise(RETREAT))
            self.tool.near = None
        unexplained = sorted(op.add - step.explained)
        if unexplained:
            raise ReasonerError(
                f"operator {op.name}: the code writer cannot compile the effect {unexplained[0]} for the "
                f"{self.embodiment.value} robot; express it with the predicates of the procedure's moves "
                "(approach, grasp, carry, place, release, open or close while holding a handle)"
            )
        if not step.lines:
            effects = " ".join(f"(not {a})" for a in sorted(op.delete)) or "none"
            raise ReasonerError(
                f"operator {op.name}: its effects ({effects}) call for no motion the code writer knows; "
                "drop the operator or give it an effect that a primitive brings about"
            )
        return step.lines

    def _released(self, op: Operator, opens: bool) -> str | None:
        dropped = read.arguments(op.delete, self.family.hold)
        if len(dropped) > 1:
            raise ReasonerError(f"operator {op.name}: it releases {', '.join(dropped)} at once")
        if dropped:
            return dropped[0]
        return self.tool.held if opens else None

    def _approached(self, op: Operator) -> str | None:
        targets = read.arguments(op.add, self.family.near)
        if len(targets) > 1:
            raise ReasonerError(f"operator {op.name}: it approaches {', '.join(targets)} at once")
        return targets[0] if targets else None

    def _approach_target(self, index: int, obj: str) -> str:
        """What the tool goes to: `obj`, unless the very next operator grasps something else.

        The observer names the first object between the open fingers, which near a drawer's
        handle is the drawer itself; the grasp that follows says what the tool was sent to.
        """
        if index + 1 < len(self.procedure):
            grasped = read.arguments(self.procedure[index + 1].add, self.family.hold)
            if grasped and grasped[0] != obj:
                return grasped[0]
        return obj

    def _grasp_step(self, index: int, op: Operator, step: ProgramStep) -> str | None:
        fam = self.family
        grasped = read.arguments(op.add, fam.hold)
        engages = Atom(fam.engaged) in op.add
        if len(grasped) > 1:
            raise ReasonerError(f"operator {op.name}: it grasps {', '.join(grasped)} at once")
        if engages:
            step.explained.add(Atom(fam.engaged))
        if grasped:
            self._grasp(index, grasped[0], step)
            step.explained.add(Atom(fam.hold, (grasped[0],)))
            return grasped[0]
        if engages:
            if index > 0 and Atom(fam.free) in self.procedure[index - 1].add:
                # Closing right where something was let go would take hold of it again: rise first.
                step.lines.append(self._rise(LIFT))
            step.lines.append(ENGAGE_CALL[self.embodiment])
            self.tool.near, self.tool.closed_empty = None, True
        return None

    def _grasp(self, index: int, obj: str, step: ProgramStep) -> None:
        part = self._opened_next(index, obj)
        if part is not None:
            step.lines += self._face_handle(obj, part)
        elif self.tool.near != obj or not self.tool.placed:
            step.lines += self._reach_handle(index, obj, grasped_at=index)
        if obj in self.handles:
            step.lines.append(f'{GRASP_HANDLE[self.embodiment]}("{obj}")')
        else:
            step.lines.append(ENGAGE_CALL[self.embodiment])
        self.tool.held, self.tool.near, self.tool.at, self.tool.closed_empty = obj, None, None, False
        self.tool.lifted = False

    def _motion_step(
        self,
        index: int,
        op: Operator,
        approached: str | None,
        grasped: str | None,
        released: str | None,
        step: ProgramStep,
    ) -> str | None:
        """The motion that makes the operator's relations true; relations it does not explain are
        consequences (an approach or a grasp does not move the object, other objects settle)."""
        relations = [a for a in sorted(op.add) if a.predicate in PHYSICAL]
        step.explained.update(relations)
        changed = sorted({a.args[0] for a in op.add if a.predicate in OPENNESS})
        if changed:
            self._articulate(op, changed, step)
            return "articulate"
        if released is not None:
            if read.relates(relations, released):
                self._carry(index, op, released, step, letting_go=True)
            return "carry"
        if grasped is not None and read.arguments(op.add, "OverOf", first=grasped):
            self._carry(index, op, grasped, step, letting_go=False)
            return "carry"
        if grasped is not None or approached is not None:
            return None
        held, near = self.tool.held, self.tool.near
        if held is not None:
            if read.relates(relations, held) or (read.leaves_support(op, held) and self._destination(index, held)):
                self._carry(index, op, held, step, letting_go=False)
                return "carry"
            return self._lift(op, step)
        if near is not None:
            if self.tool.landed is not None and self.tool.landed[0] == near:
                relations = [a for a in relations if a.args[1] != self.tool.landed[1]]
            if read.relates(relations, near):
                goal = read.goal_of(op, near, relations, allow_over=False)
                if not self.tool.placed:
                    step.lines.append(self._approach(index, near, pushing=True))
                step.lines.append(self._push_line(near, goal))
                return "push"
            return None
        movers = sorted({a.args[0] for a in relations})
        if len(movers) > 1:
            raise ReasonerError(
                f"operator {op.name}: it moves {', '.join(movers)} at once with nothing in hand; the code "
                "writer moves one object per operator"
            )
        if not movers:
            shifted = self._shifted_on(index, op)
            if shifted is not None:
                step.lines.append(f'# "{shifted}" is on its way: the next step pushes it to where it ends up')
            return None
        if self.tool.closed_empty:
            self._paddle(op, movers[0], relations, step)
            return "push"
        self._grasp(index, movers[0], step)
        self._carry(index, op, movers[0], step, letting_go=True)
        return "coarse"

    def _shifted_on(self, index: int, op: Operator) -> str | None:
        """The object a closed, empty tool has started to push: taken off its support here, it
        arrives somewhere in the next operator (the observer caught the push half way)."""
        if not self.tool.closed_empty or index + 1 >= len(self.procedure):
            return None
        following = self.procedure[index + 1]
        left = sorted({a.args[0] for a in op.delete if a.predicate in ("OnTopOf", "InsideOf")})
        arriving = [obj for obj in left if read.relates(following.add, obj)]
        return arriving[0] if len(arriving) == 1 else None

    def _release_step(self, op: Operator, released: str | None, step: ProgramStep) -> None:
        obj = released or self.tool.held
        if obj is not None and obj in self.handles:
            step.lines.append(RELEASE_HANDLE[self.embodiment])
            if self.tool.fronted is not None:
                # Low at the cabinet, the next move's 12 cm rise would leave the hand under what
                # waits on the cabinet top, and its travel would sweep it off.
                part = self.tool.fronted
                step.lines += [
                    f'if not is_lid("{part}"):',
                    f'    rise(safe_height("{part}") - stand[0][2])',
                ]
                self.tool.fronted = None
        else:
            step.lines.append(RELEASE_CALL[self.embodiment])
        step.explained.add(Atom(self.family.free))
        around = read.arguments(op.add, self.family.near)
        self.tool.landed = (obj, self.tool.at) if obj is not None and self.tool.at is not None else None
        self.tool.held, self.tool.at, self.tool.closed_empty = None, None, False
        self.tool.near = around[0] if around else None
        self.tool.placed = False

    # -- motions -----------------------------------------------------------------------

    def _approach(self, index: int, obj: str, *, pushing: bool = False) -> str:
        self.tool.near, self.tool.placed = obj, True
        if obj in self.handles or self.embodiment is Embodiment.SUCTION:
            depth = "0.0"
        elif pushing or self._pushed_next(index, obj):
            depth = f'get_obj_size("{obj}")[2] / {SWEEP_DEPTH_DIVISOR}'
        else:
            depth = f'get_obj_size("{obj}")[2] / 2'
        return f'move_gripper_to("{obj}", depth={depth})'

    def _opened_next(self, index: int, handle: str) -> str | None:
        """The part the next operator opens with `handle`, when it is a handle: taken from the front."""
        return self._moved_next(index, handle, "Open")

    def _moved_next(self, index: int, handle: str, predicate: str) -> str | None:
        """The part the next operator makes `predicate` (Open or Closed) with `handle`, if it is a handle."""
        if handle not in self.handles or index + 1 >= len(self.procedure):
            return None
        parts = read.arguments(self.procedure[index + 1].add, predicate)
        return parts[0] if len(parts) == 1 else None

    def _reach_handle(self, index: int, obj: str, *, grasped_at: int) -> list[str]:
        """The approach to `obj`; an open drawer's handle, about to be closed, from straight above.

        Its handle stands out from the cabinet and is taken onto its top, but travelling there at
        the API's usual 12 cm over the bar, the hand swept the cylinders waiting on the cabinet top
        off the table. So the tool first goes to the cabinet's safe height over the handle (where
        the expert starts from), comes straight down, and rises back there after letting go.
        """
        part = self._moved_next(grasped_at, obj, "Closed")
        if part is None:
            return [self._approach(index, obj)]
        self.used.update(("is_lid", "handle_top", "rise"))
        self.tool.fronted = part
        return [
            f'stand = [handle_top("{obj}"), "down"]',
            f'if not is_lid("{part}"):',
            *self._over_stand(obj, part),
            self._approach(index, obj),
        ]

    def _over_stand(self, handle: str, part: str) -> list[str]:
        """The move (indented under its `if`) to the cabinet's safe height over `stand`, risen to
        from the table's top first, the hand along the bar: the tool comes straight down from there."""
        self.used.update(("safe_height", "climb", "bar_yaw"))
        return [
            f'    move_to_position([stand[0][0], stand[0][1], safe_height("{part}")], lift_clearance=climb("{part}"),',
            f'                     angle=bar_yaw("{handle}"))',
        ]

    def _face_handle(self, handle: str, part: str) -> list[str]:
        """A closed drawer's handle in front of its bar (a lid's from above), as the expert takes it:
        pointing down, the tool goes high over the spot before the handle and comes straight down
        there, the hand along the bar. Pointing at the cabinet face instead, the hand reached
        0.22 m behind the tool into the hinged box beside the cabinet and knocked its fruits."""
        self.used.update(("is_lid", "handle_front", "rise"))
        self.tool.near, self.tool.placed, self.tool.fronted = handle, True, part
        return [
            f'stand = handle_front("{handle}", "{part}", {HANDLE_FRONT_GAP})',
            f'if is_lid("{part}") or stand[1] == "down":',
            f'    move_gripper_to("{handle}", depth=0.0)',
            "else:",
            *self._over_stand(handle, part),
            f'    move_to_position(stand[0], lift_clearance=0.0, angle=bar_yaw("{handle}"))',
        ]

    def _pushed_next(self, index: int, obj: str) -> bool:
        """Whether the next operator that moves `obj` pushes or drags it rather than carrying it."""
        grasped = False
        for op in self.procedure[index + 1 :]:
            grasped = grasped or Atom(self.family.hold, (obj,)) in op.add
            if any(a.predicate == self.family.near for a in op.add) and not grasped:
                return False
            if read.relates(sorted(op.add), obj):
                return read.drags_into(op, obj) or not grasped
        return False

    def _push_line(self, obj: str, goal: str) -> str:
        """Straight along the larger horizontal gap, 2 cm past the goal's centre (the reference sweep)."""
        self.used.update(("toward", "distance_along"))
        return f'move_parallel(toward("{obj}", "{goal}"), distance_along("{obj}", "{goal}") + 0.02)'

    def _paddle(self, op: Operator, obj: str, relations: Sequence[Atom], step: ProgramStep) -> None:
        """A push with the tool closed on nothing: from behind `obj`, straight through to the goal."""
        goal = read.goal_of(op, obj, relations, allow_over=False)
        self.used.update(("paddle_start", "paddle_angle", "paddle_travel", "toward"))
        step.lines += [
            f'move_to_position(paddle_start("{obj}", "{goal}"), angle=paddle_angle("{obj}", "{goal}"))',
            f'move_parallel(toward("{obj}", "{goal}"), paddle_travel("{obj}", "{goal}"))',
        ]

    def _carry(self, index: int, op: Operator, obj: str, step: ProgramStep, *, letting_go: bool) -> None:
        relations = [a for a in sorted(op.add) if a.predicate in PHYSICAL and a.args[0] == obj]
        if not letting_go and read.drags_into(op, obj):
            goal = read.goal_of(op, obj, relations, allow_over=False)
            step.lines.append(self._push_line(obj, goal))
            self.tool.at = goal
            return
        destination = self._destination(index, obj)
        if destination is None:
            overs = read.arguments(op.add, "OverOf", first=obj)
            if not overs:
                return
            rested = Atom("OnTopOf", (obj, overs[0]))
            if rested in op.delete or rested in op.positive_preconditions:
                step.lines.append(self._rise(LIFT))
                self.tool.lifted = True
                return
            destination = ("InsideOf", overs[0])
        kind, goal = destination
        if self.tool.at == goal:
            if not letting_go:
                step.lines.append(f'# nothing to move: an earlier step carried "{obj}" to "{goal}"')
            return
        if kind == "InsideOf":
            slot = self.tool.slots.get(goal, 0)
            self.tool.slots[goal] = slot + 1
            self.used.add("drop_pose")
            step.lines.append(f'pose = drop_pose("{obj}", "{goal}", {slot})')
            step.lines.append("move_to_position(pose[0], angle=pose[1])")
        else:
            if not self.tool.lifted:
                # Set down near where it was picked, a move is nearly vertical and would not rise first.
                step.lines.append(self._rise(LIFT))
            self.used.add("place_position")
            step.lines.append(f'move_to_position(place_position("{obj}", "{goal}"))')
        self.tool.at, self.tool.lifted = goal, True

    def _destination(self, index: int, obj: str) -> tuple[str, str] | None:
        """Where a held object ends up, from here until it is let go, or as the operator right after
        the release shows it (an object may settle after the keyframe). A container it drops into
        wins over a rim it touched on the way (but a support it was set on stays a support even if
        the observer then finds it inside); otherwise the first support it rests on."""
        fam = self.family
        stop: int | None = None
        resting: str | None = None
        for position in range(index, len(self.procedure)):
            op = self.procedure[position]
            if position == stop and resting is not None:
                break
            into = read.arguments(op.add, "InsideOf", first=obj)
            if into and into[0] != resting:
                return "InsideOf", into[0]
            onto = read.arguments(op.add, "OnTopOf", first=obj)
            if onto and resting is None:
                resting = onto[0]
            if position == stop:
                break
            if stop is None and (Atom(fam.hold, (obj,)) in op.delete or Atom(fam.free) in op.add):
                stop = position + 1
        return ("OnTopOf", resting) if resting is not None else None

    def _lift(self, op: Operator, step: ProgramStep) -> str | None:
        held = self.tool.held
        if held is None or held in self.handles:
            return None
        if read.leaves_support(op, held):
            step.lines.append(self._rise(LIFT))
            self.tool.at, self.tool.lifted = None, True
            return "lift"
        return None

    def _articulate(self, op: Operator, changed: Sequence[str], step: ProgramStep) -> None:
        if len(changed) > 1:
            raise ReasonerError(f"operator {op.name}: it opens or closes {', '.join(changed)} at once")
        part = changed[0]
        opened, closed = Atom("Open", (part,)) in op.add, Atom("Closed", (part,)) in op.add
        if opened and closed:
            raise ReasonerError(f"operator {op.name}: it makes {part} both open and closed")
        handle = self.tool.held
        if handle is not None and handle not in self.handles:
            raise ReasonerError(
                f"operator {op.name}: it makes ({'Closed' if closed else 'Open'} {part}) while the tool holds "
                f"{handle}, which is no handle: a lid or drawer moves only by its handle"
            )
        if handle is None and self.tool.near is not None and self.tool.near in self.handles:
            handle = self.tool.near
            step.lines.append(f'{GRASP_HANDLE[self.embodiment]}("{handle}")')
            self.tool.held, self.tool.near = handle, None
        if handle is None:
            raise ReasonerError(
                f"operator {op.name}: it makes ({'Closed' if closed else 'Open'} {part}) but the tool holds "
                "no handle; grasp the handle in an earlier operator"
            )
        flag = "True" if closed else "False"
        self.used.update(("is_lid", "swing_target", "toward", "slide_travel"))
        towards = f'toward("{handle}", "{part}")' if closed else f'toward("{part}", "{handle}")'
        step.lines += [
            f'if is_lid("{part}"):',
            f'    move_to_position(swing_target("{part}", "{handle}", closing={flag}), lift_clearance=0.0)',
            "else:",
            f'    move_parallel({towards}, slide_travel("{part}", "{handle}"))',
        ]
        step.explained.add(Atom("Closed" if closed else "Open", (part,)))
