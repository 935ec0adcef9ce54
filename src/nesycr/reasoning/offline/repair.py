"""Repairs for the first inconsistent action of a procedure, in the order the paper diagnoses them.

1. Embodiment mismatch: the action (and the run of actions after it) speaks the other end
   effector's predicates; rewrite them as their counterparts.
2. Redundancy: a stretch of actions around the failing one whose net effect already holds
   in the target changes nothing; delete it (with the neighbours it makes pointless).
3. Missing prerequisite: search for a short sequence that restores the violated literals,
   inserted at the latest point before the failing action from which the procedure then
   runs past it.
4. Equivalent outcome: replace the failing stretch by a short sequence that reaches what
   it was for (its net additions) in the target.
5. Subgoal: when nothing above is short enough, restore one precondition of an action
   that would restore the violated literals, so the next round can finish the job.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from nesycr.reasoning.offline.families import (
    EFFECTOR,
    GRIPPER,
    HOLD,
    NEAR,
    PHYSICAL,
    SUCTION,
    Family,
    translate_condition,
    translate_literal,
)
from nesycr.reasoning.offline.naming import action_name
from nesycr.reasoning.offline.roles import Roles
from nesycr.reasoning.offline.search import Effort, breadth_first, holds
from nesycr.symbolic.atoms import Atom, Forall, Literal, State
from nesycr.symbolic.execution import Typing, rollout, unmet_preconditions
from nesycr.symbolic.operators import Operator

WINDOW = 6
"""How far before and after the failing action a repair may reach."""


@dataclass(frozen=True)
class Repair:
    """Replace procedure[start:start+len(search)] (which is `search`) by `replace`."""

    start: int
    search: tuple[Operator, ...]
    replace: tuple[Operator, ...]
    rationale: str


def translate_operator(op: Operator, family: Family) -> Operator:
    pre = tuple(translate_condition(c, family) for c in op.preconditions)
    eff = tuple(translate_literal(e, family) for e in op.effects)
    return Operator(action_name(pre, eff), pre, eff, op.description)


def embodiment_repair(
    procedure: Sequence[Operator], failing: int, violated: Sequence[Literal], family: Family
) -> Repair | None:
    wrong = set(_other(family).names)
    if not any(lit.atom.predicate in wrong for lit in violated):
        return None
    end = failing
    while end < len(procedure) and _speaks(procedure[end], wrong):
        end += 1
    old = tuple(procedure[failing:end])
    new = tuple(translate_operator(op, family) for op in old)
    return Repair(
        failing,
        old,
        new,
        f"embodiment mismatch: {len(old)} action(s) use {_other(family).embodiment.value} predicates; "
        f"rewritten as their {family.embodiment.value} counterparts",
    )


def _other(family: Family) -> Family:
    return SUCTION if family is GRIPPER else GRIPPER


def _speaks(op: Operator, predicates: set[str]) -> bool:
    atoms = [lit.atom for lit in op.effects]
    for c in op.preconditions:
        atoms.extend(lit.atom for lit in (c.body if isinstance(c, Forall) else (c,)))
    return any(a.predicate in predicates for a in atoms)


def net_effect(operators: Sequence[Operator]) -> tuple[set[Atom], set[Atom]]:
    added: set[Atom] = set()
    removed: set[Atom] = set()
    for op in operators:
        for atom in op.delete - op.add:
            added.discard(atom)
            removed.add(atom)
        for atom in op.add:
            removed.discard(atom)
            added.add(atom)
    return added, removed


def redundancy_repair(procedure: Sequence[Operator], failing: int, states: Mapping[int, State]) -> Repair | None:
    """The longest stretch around `failing` whose net effect already holds where it would start."""
    best: tuple[int, int] | None = None
    for i in range(failing, max(-1, failing - WINDOW - 1), -1):
        if i not in states:
            continue
        for j in range(failing, min(len(procedure), failing + WINDOW + 1)):
            added, removed = net_effect(procedure[i : j + 1])
            if added <= states[i] and not (removed & states[i]) and (best is None or j - i > best[1] - best[0]):
                best = (i, j)
    if best is None:
        return None
    i, j = best
    old = tuple(procedure[i : j + 1])
    return Repair(
        i,
        old,
        (),
        f"redundant: the net effect of {', '.join(op.name for op in old)} already holds in the target",
    )


@dataclass(frozen=True)
class SearchContext:
    procedure: tuple[Operator, ...]
    failing: int
    states: Mapping[int, State]
    """Rollout states by procedure index (the state before that action), where known."""
    actions: tuple[Operator, ...]
    typing: Typing
    max_depth: int
    effort: Effort

    def points(self) -> list[int]:
        """Insertion points, latest first, where the rollout state is known."""
        return [k for k in sorted(self.states, reverse=True) if self.failing - WINDOW <= k <= self.failing]

    def passes(self, k: int, state: State, through: int) -> bool:
        """The procedure from `k` runs from `state` through index `through` (exclusive)."""
        ahead = self.procedure[k:through]
        return rollout(state, ahead, (), self.typing).valid


def insertion_repair(ctx: SearchContext, violated: Sequence[Literal]) -> Repair | None:
    through = min(ctx.failing + 1, len(ctx.procedure))
    for k in ctx.points():

        def accept(state: State, _path: tuple[Operator, ...], k: int = k) -> bool:
            return ctx.passes(k, state, through)

        found = breadth_first(ctx.states[k], violated, ctx.actions, ctx.max_depth, ctx.typing, accept, ctx.effort)
        if found:
            return _insert(ctx, k, found, f"restores {', '.join(map(str, violated))}")
    return None


def substitute_repair(ctx: SearchContext) -> Repair | None:
    """Reach what the failing stretch was for by other means (the paper's "equivalent outcome").

    For the failing action and the few after it, in growing stretches, search from the
    current state for the stretch's net additions; accept when the action after the
    stretch can then run. A demonstrated step that only made sense in the source scene
    (lifting a block off the block it sat on there) is replaced by one that fits here.
    """
    start = ctx.states[ctx.failing]
    for j in range(ctx.failing, min(len(ctx.procedure), ctx.failing + WINDOW)):
        added, _ = net_effect(ctx.procedure[ctx.failing : j + 1])
        goal = tuple(Literal(a) for a in sorted(added - start))
        if not goal:
            continue
        after = ctx.procedure[j + 1 : j + 2]

        def accept(state: State, _path: tuple[Operator, ...], after: tuple[Operator, ...] = after) -> bool:
            return rollout(state, after, (), ctx.typing).valid

        found = breadth_first(start, goal, ctx.actions, ctx.max_depth, ctx.typing, accept, ctx.effort)
        if found:
            old = ctx.procedure[ctx.failing : j + 1]
            return Repair(
                ctx.failing,
                old,
                found,
                f"equivalent outcome: {', '.join(op.name for op in old)} replaced by {len(found)} "
                f"action(s) that make {', '.join(map(str, goal))} true here",
            )
    return None


def subgoal_repair(ctx: SearchContext, violated: Sequence[Literal], levels: int = 3) -> Repair | None:
    """Restore one precondition of an action that would restore a violated literal, recursively.

    A partial repair starts where the end effector is free and must leave it free, so that
    it composes with whatever the next round inserts (and cannot shuffle a held object
    back and forth from one round to the next).
    """
    for k in ctx.points():
        if any(a.predicate in HOLD | NEAR for a in ctx.states[k]):
            continue  # a partial repair starts where the tool is free, between chunks of work
        tried: set[Literal] = set()
        found = _achieve(ctx, k, tuple(violated), levels, tried)
        if found:
            path, literal = found
            return _insert(ctx, k, path, f"prepares the repair: makes {literal} true first")
    return None


def _achieve(
    ctx: SearchContext, k: int, goal: tuple[Literal, ...], levels: int, tried: set[Literal]
) -> tuple[tuple[Operator, ...], Literal] | None:
    start = ctx.states[k]
    tool = _effector(start)
    for literal in goal:
        if literal in tried or holds((literal,), start):
            continue
        tried.add(literal)
        path = breadth_first(
            start,
            (literal,),
            ctx.actions,
            ctx.max_depth,
            ctx.typing,
            lambda s, _p: _effector(s) == tool and ctx.passes(k, s, ctx.failing),
            ctx.effort,
        )
        if path:
            return path, literal
    if levels <= 0:
        return None
    for literal in goal:
        for op in ctx.actions:
            makes = op.add if literal.positive else op.delete
            if literal.atom not in makes:
                continue
            unmet = unmet_preconditions(start, op, ctx.typing)
            found = _achieve(ctx, k, unmet, levels - 1, tried)
            if found:
                return found
    return None


def _effector(state: State) -> frozenset[Atom]:
    return frozenset(a for a in state if a.predicate in EFFECTOR)


def _insert(ctx: SearchContext, k: int, path: tuple[Operator, ...], why: str) -> Repair:
    through = min(ctx.failing + 1, len(ctx.procedure))
    old = ctx.procedure[k:through]
    return Repair(k, old, (*path, *old), f"missing prerequisite: {len(path)} action(s) inserted; {why}")


def goal_repair(ctx: SearchContext, unmet_goal: Sequence[Literal]) -> Repair | None:
    """A valid procedure that misses goal literals: append a short sequence that reaches them."""
    found = breadth_first(
        ctx.states[max(ctx.states)], unmet_goal, ctx.actions, ctx.max_depth, ctx.typing, effort=ctx.effort
    )
    if not found:
        return None
    return Repair(len(ctx.procedure), (), found, f"reaches the unmet goal {', '.join(map(str, unmet_goal))}")


def pool(roles: Roles, state: State, seeds: set[str]) -> set[str]:
    """The objects a repair may involve: the seeds, what rests on or holds them, handles, surfaces."""
    out = set(seeds)
    for _ in range(2):
        for h, z in roles.handle_of.items():
            if h in out or z in out:
                out |= {h, z}
        for atom in state:
            if atom.predicate in PHYSICAL and len(atom.args) == 2:
                below, above = atom.args[1], atom.args[0]
                if above in out:
                    out.add(below)
                if below in out and below not in roles.surface:
                    out.add(above)
            elif atom.args and atom.predicate in EFFECTOR:
                out.add(atom.args[0])
    return out | set(roles.surface)
