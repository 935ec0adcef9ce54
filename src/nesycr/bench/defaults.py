"""Defaults of the commands: the scenario `nesycr run` uses when none is named (a small
combination episode), and how long `nesycr bench` lets one episode run.

In the default scenario the target differs from the demonstration on all three factors the
paper studies: two cubes are stacked where the demonstration had none (a missing
prerequisite), the hinged lid that the demonstration had to open is already open (redundant
steps), and the robot changes from the finger gripper to the suction cup (embodiment mismatch).
"""

from __future__ import annotations

from typing import Any

DEFAULT_EPISODE_TIMEOUT = 1800.0
"""Seconds one episode may take before it is stopped and recorded as failed (a hung search)."""

DEFAULT_CONFIG_NAME = "comb_low"

DEFAULT_EPISODE: dict[str, Any] = {
    "episode_id": 0,
    "source_subtasks": [
        {"task": "pick_place", "variant": 0, "obst_level": 0, "multi_level": 0},
        {"task": "put_in_hinge", "variant": 1, "obst_level": 1, "multi_level": 0},
    ],
    "target_subtasks": [
        {"task": "pick_place", "variant": 0, "obst_level": 1, "multi_level": 0},
        {"task": "put_in_hinge", "variant": 1, "obst_level": 0, "multi_level": 0},
    ],
    "ee_type": "gripper",
}
