"""SEARCH/REPLACE patches over a procedure's operator blocks (the paper's Figure 10)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Patch:
    """Replace the operator blocks `search` by `replace`; an empty `replace` deletes them.

    Both sides are operator-block text (see `nesycr.symbolic.text`). Where `search` occurs
    more than once, it is applied at the occurrence nearest the failing action.
    """

    search: str
    replace: str
    rationale: str = ""
