"""What the offline code writer tracks while it writes: the end effector so far, and one operator's share."""

from __future__ import annotations

from dataclasses import dataclass, field

from nesycr.symbolic.atoms import Atom


@dataclass
class ToolState:
    """What the program has done to the end effector so far, as the writer tracks it."""

    near: str | None = None
    placed: bool = False
    """Whether the tool reached `near` by an approach of this program, not by letting something go."""
    held: str | None = None
    closed_empty: bool = False
    """Whether the fingers (or the cup) were closed on nothing: the tool is then a paddle."""
    at: str | None = None
    """The destination the held object has already been carried to."""
    lifted: bool = False
    """Whether the held object has been raised off where it was picked."""
    landed: tuple[str, str] | None = None
    """The last object let go and where it had been carried: seeing it arrive there later is no push."""
    slots: dict[str, int] = field(default_factory=dict)
    fronted: str | None = None
    """The drawer whose handle the tool came down to from the cabinet's safe height, in front of its
    bar or onto its top (`stand` in the program): letting go, it rises back there."""


@dataclass
class ProgramStep:
    """One operator's share of the program and which of its added atoms that share explains."""

    lines: list[str] = field(default_factory=list)
    explained: set[Atom] = field(default_factory=set)
