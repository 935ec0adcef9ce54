"""The goal of a demonstrated task, read off its last state.

Default: the atoms of the final demonstrated state that some demonstrated action made true,
end-effector atoms aside. Atoms no action touched (the box was on the table all along) are
scene facts, not goals; the end effector's final pose is incidental. A reasoner may
override this through `propose_goal`. The reference implementation has no goal test.
"""

from __future__ import annotations

from collections.abc import Sequence

from nesycr.symbolic.atoms import Literal, State
from nesycr.symbolic.operators import Operator
from nesycr.symbolic.predicates import FINGER_PREDICATES, VACUUM_PREDICATES

EFFECTOR_PREDICATES = FINGER_PREDICATES | VACUUM_PREDICATES


def default_goal(states: Sequence[State], operators: Sequence[Operator]) -> tuple[Literal, ...]:
    if not states:
        return ()
    made = frozenset(atom for op in operators for atom in op.add)
    final = states[-1]
    return tuple(Literal(atom) for atom in sorted(final & made) if atom.predicate not in EFFECTOR_PREDICATES)
