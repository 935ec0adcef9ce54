"""Scene-graph perturbation (the paper's Table 12): the demonstration's relations, some removed or some wrong.

`drop=R` removes a share R of the relations (`OnTopOf`, `InsideOf`, `OverOf`: the scene
graph's edges) from every keyframe's state of the demonstration; `noise=R` adds as many
wrong ones (a relation between two objects that does not hold). The count per keyframe is
R times its relations, rounded at random so that the share is R on average; which ones
are chosen is drawn from the episode's seed, config and id, so a perturbed run repeats bit
for bit. Only what the method is shown changes: the target, the expert and the checks do not.
"""

from __future__ import annotations

import re
import zlib
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from nesycr.errors import ConfigError
from nesycr.symbolic.atoms import Atom, State

RELATIONS = ("OnTopOf", "InsideOf", "OverOf")
KINDS = ("drop", "noise")


@dataclass(frozen=True)
class Perturbation:
    kind: str
    rate: float

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError(f"perturbation {self.kind!r}: use drop=R (remove relations) or noise=R (add wrong ones)")
        if not 0.0 <= self.rate <= 1.0:
            raise ConfigError(f"perturbation {self.kind}={self.rate}: the share R must be between 0 and 1")

    def __str__(self) -> str:
        return f"{self.kind}={self.rate:g}"

    def apply(
        self, states: Sequence[State], objects: Sequence[str], *, seed: int, config: str, episode_id: int
    ) -> tuple[State, ...]:
        """Every state perturbed with its own draws from one generator keyed by the episode."""
        rng = np.random.default_rng([seed, zlib.crc32(config.encode("utf-8")), episode_id, KINDS.index(self.kind)])
        pool = _possible_relations(objects) if self.kind == "noise" else []
        return tuple(self._one(state, pool, rng) for state in states)

    def _one(self, state: State, pool: Sequence[Atom], rng: np.random.Generator) -> State:
        relations = sorted((a for a in state if a.predicate in RELATIONS), key=str)
        share = self.rate * len(relations)
        count = int(share) + int(rng.random() < share - int(share))
        if self.kind == "drop":
            gone = {relations[i] for i in rng.choice(len(relations), size=count, replace=False)} if count else set()
            return frozenset(state - gone)
        return frozenset(state | _wrong_relations(state, pool, count, rng))


def _possible_relations(objects: Sequence[str]) -> list[Atom]:
    """Every relation between two distinct objects (the table never above anything), in a fixed order."""
    names = [o for o in objects if o != "floor"] or list(objects)
    return sorted((Atom(p, (a, b)) for p in RELATIONS for a in names for b in objects if a != b), key=str)


def _wrong_relations(state: State, pool: Sequence[Atom], count: int, rng: np.random.Generator) -> set[Atom]:
    """`count` relations of `pool` that the state does not hold (fewer if there are not as many)."""
    candidates = [atom for atom in pool if atom not in state]
    if not candidates or count == 0:
        return set()
    picked = rng.choice(len(candidates), size=min(count, len(candidates)), replace=False)
    return {candidates[i] for i in picked}


def parse_perturbation(text: str) -> Perturbation:
    """`drop=0.1` or `noise=0.1`."""
    match = re.fullmatch(r"\s*([a-z]+)\s*=\s*([0-9.]+)\s*", text)
    if match is None:
        raise ConfigError(f"--perturb {text!r}: give drop=R or noise=R with R a share, e.g. drop=0.1")
    try:
        rate = float(match.group(2))
    except ValueError:
        raise ConfigError(f"--perturb {text!r}: {match.group(2)!r} is not a number") from None
    return Perturbation(match.group(1), rate)
