"""A small stand-in for the primitive API: counts its calls, keeps a pose, and stays usable afterwards."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from nesycr.errors import EmbodimentError, UnknownObjectError

OBJECTS = {"floor": (0.4, 0.0, 0.5), "red_cube": (0.45, -0.1, 0.52), "box": (0.6, 0.15, 0.55)}


class FakeApi:
    """Owns a fake 'simulator' (a tool position and a held object) in the test process."""

    def __init__(self, suction: bool = False) -> None:
        self.suction = suction
        self.calls: list[str] = []
        self.tool = [0.3, 0.0, 0.9]
        self.held: str | None = None

    def mapping(self) -> dict[str, Callable[..., object]]:
        names = (
            "get_obj_names", "get_obj_pos", "get_obj_bbox", "get_obj_size", "move_to_position",
            "move_gripper_to", "close_gripper", "open_gripper", "activate_vacuum", "slow", "bad_value",
        )  # fmt: skip
        return {name: getattr(self, name) for name in names}

    def _log(self, name: str) -> None:
        self.calls.append(name)

    def _known(self, name: str) -> tuple[float, float, float]:
        if name not in OBJECTS:
            raise UnknownObjectError(f"no object named {name!r}; objects: {', '.join(OBJECTS)}")
        return OBJECTS[name]

    def get_obj_names(self) -> list[str]:
        self._log("get_obj_names")
        return list(OBJECTS)

    def get_obj_pos(self, name: str) -> np.ndarray:
        self._log("get_obj_pos")
        return np.array(self._known(name))

    def get_obj_bbox(self, name: str) -> np.ndarray:
        self._log("get_obj_bbox")
        centre = np.array(self._known(name))
        return np.stack([centre - 0.02, centre + 0.02])

    def get_obj_size(self, name: str) -> tuple[float, float, float]:
        self._log("get_obj_size")
        self._known(name)
        return (0.04, 0.04, 0.04)

    def move_to_position(self, pos: list[float]) -> None:
        self._log("move_to_position")
        if len(pos) != 3:
            raise ValueError(f"move_to_position needs an (x, y, z) position, got {pos!r}")
        self.tool = [float(v) for v in pos]

    def move_gripper_to(self, obj_name: str, depth: float = 0.01) -> None:
        self._log("move_gripper_to")
        x, y, z = self._known(obj_name)
        self.tool = [x, y, z + 0.02 - depth]

    def close_gripper(self) -> None:
        self._log("close_gripper")
        if self.suction:
            raise EmbodimentError("close_gripper needs the finger gripper; this robot has a suction cup")
        self.held = "red_cube"

    def open_gripper(self) -> None:
        self._log("open_gripper")
        self.held = None

    def activate_vacuum(self) -> None:
        self._log("activate_vacuum")
        if not self.suction:
            raise EmbodimentError("activate_vacuum needs the suction cup; this robot has fingers")
        self.held = "red_cube"

    def slow(self, seconds: float) -> bool:
        self._log("slow")
        time.sleep(seconds)
        return True

    def bad_value(self) -> object:
        self._log("bad_value")
        return object()

    def still_works(self) -> bool:
        """The 'simulator' answers after a run: the parent process state is intact."""
        return self.get_obj_pos("red_cube").tolist() == list(OBJECTS["red_cube"])


def child_processes() -> list[int]:
    """Live sandbox workers among this process's children (the sandbox must leave none).

    Other children are not the sandbox's: in a full test session, for instance, the bench
    tests leave multiprocessing's resource tracker running until the session ends.
    """
    found: list[int] = []
    for task in Path(f"/proc/{os.getpid()}/task").glob("*"):
        for pid in (task / "children").read_text().split():
            try:
                command = Path(f"/proc/{pid}/cmdline").read_bytes()
            except OSError:
                continue
            if b"policy/worker.py" in command:
                found.append(int(pid))
    return found
