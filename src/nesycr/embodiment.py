"""The two end effectors of the benchmark, shared by every layer."""

from __future__ import annotations

from enum import StrEnum


class Embodiment(StrEnum):
    """`gripper`: 9-DoF Panda with two fingers; `suction`: 7-DoF Panda with a vacuum cup."""

    GRIPPER = "gripper"
    SUCTION = "suction"

    @property
    def other(self) -> Embodiment:
        return Embodiment.SUCTION if self is Embodiment.GRIPPER else Embodiment.GRIPPER

    @property
    def atom_name(self) -> str:
        """The 0-ary predicate that names this embodiment in a symbolic state."""
        return "FingerGripper" if self is Embodiment.GRIPPER else "VacuumSuction"

    @classmethod
    def parse(cls, value: str | Embodiment) -> Embodiment:
        if isinstance(value, Embodiment):
            return value
        try:
            return cls(value)
        except ValueError:
            from nesycr.errors import ConfigError

            raise ConfigError(f"unknown end effector {value!r}: use 'gripper' or 'suction'") from None
