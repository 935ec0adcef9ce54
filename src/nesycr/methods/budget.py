"""Exploration budgets of the paper's Table 5, by domain-gap axis and task density."""

from __future__ import annotations

from nesycr.errors import ConfigError

SINGLE_AXES = ("affo", "obst", "grip", "vacu")
COMBINATION = "comb"
DENSITIES = ("low", "medium", "high")

_BASE = {COMBINATION: 15, **{axis: 10 for axis in SINGLE_AXES}}


def exploration_budget(axis: str, density: str) -> int:
    """10 (low/medium) and 20 (high) on a single axis; 15 and 30 for the combination axis."""
    if axis not in _BASE:
        raise ConfigError(f"unknown axis {axis!r}: use one of {', '.join((*SINGLE_AXES, COMBINATION))}")
    if density not in DENSITIES:
        raise ConfigError(f"unknown density {density!r}: use one of {', '.join(DENSITIES)}")
    base = _BASE[axis]
    return 2 * base if density == "high" else base
