"""How config names map to the paper's table: categories (rows) and complexity (columns)."""

from __future__ import annotations

from nesycr.errors import BenchError

AXIS_CATEGORY = {
    "obst": "Obstruction & Affordance",
    "affo": "Obstruction & Affordance",
    "grip": "Kinematic & Gripper",
    "vacu": "Kinematic & Gripper",
    "comb": "Combination",
}
CATEGORIES = ("Obstruction & Affordance", "Kinematic & Gripper", "Combination")
DENSITIES = ("low", "medium", "high")
DENSITY_LABEL = {"low": "Low", "medium": "Medium", "high": "High"}


def split_config_name(name: str) -> tuple[str, str]:
    """`comb_high` -> ("comb", "high"); other names are refused with the expected form."""
    axis, _, density = name.partition("_")
    if axis not in AXIS_CATEGORY or density not in DENSITIES:
        raise BenchError(
            f"config name {name!r} is not '<axis>_<density>' with axis in {sorted(AXIS_CATEGORY)} "
            f"and density in {list(DENSITIES)}"
        )
    return axis, density


def category_of(axis: str) -> str:
    try:
        return AXIS_CATEGORY[axis]
    except KeyError:
        raise BenchError(f"unknown axis {axis!r}; known: {sorted(AXIS_CATEGORY)}") from None
