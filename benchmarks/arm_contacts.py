"""Which robot part first touches each free object it does not hold, and during which API call.

A diagnostic for #11's largest failure class (an object knocked out of the workspace by the
expert or the program): it runs one episode (NeSyCR, offline reasoner) and prints, for each
world (1: the source, where the expert demonstrates; 2: the target, where the program runs), the
first contact of each robot body with each free object it was not holding then, with the API
call in progress. A finger closing on what it takes is listed too; a link or the hand touching
an object beside the task is the knock to look for. Usage (from the repository root):

    .venv/bin/python benchmarks/arm_contacts.py --config runs/grids/stress8128/comb_high.json \
        --episode 1000 --seed 0
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from nesycr.bench.episode import execute_episode
from nesycr.bench.jobs import EpisodeJob
from nesycr.env import api as api_module
from nesycr.env.config import load_config_file
from nesycr.env.mujoco import world as world_module

ACTIONS = (
    "move_gripper_to", "move_to_position", "move_parallel", "open_gripper", "close_gripper", "grasp_handle",
    "release_handle", "activate_vacuum", "deactivate_vacuum", "attach_vacuum_handle", "detach_vacuum_handle",
)


class ContactLog:
    """Patches World and PrimitiveAPI for one run; `lines` holds what it saw, in order."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self._worlds: dict[int, int] = {}
        self._seen: dict[int, set[str]] = {}
        self._calls: dict[int, str] = {}

    def install(self) -> None:
        world_class, api_class = world_module.World, api_module.PrimitiveAPI
        step: Callable[..., None] = world_class.step

        def logged_step(world: Any, n: int = 1) -> None:
            for _ in range(n):
                step(world, 1)
                self._look(world)

        world_class.step = logged_step  # type: ignore[method-assign]
        for name in ACTIONS:
            action = getattr(api_class, name)

            @functools.wraps(action)
            def logged(api: Any, *args: Any, _action: Any = action, _name: str = name, **kwargs: Any) -> Any:
                self._calls[id(api.world)] = f"{_name}{args}{kwargs or ''}"[:160]
                return _action(api, *args, **kwargs)

            setattr(api_class, name, logged)

    def _look(self, world: Any) -> None:
        key = id(world)
        if key not in self._worlds:
            self._worlds[key] = len(self._worlds) + 1
            self._seen[key] = set()
        model, data = world.model, world.data
        robot = {model.body(b).id for b in world.robot.bodies}
        free = {model.body(world.scene_object(n).body).id: n for n in world.object_names
                if world.scene_object(n).kind.movable}
        for contact in data.contact[: data.ncon]:
            pair = (model.geom_bodyid[contact.geom1], model.geom_bodyid[contact.geom2])
            for part, other in (pair, pair[::-1]):
                name = free.get(other)
                if part in robot and name is not None and name != world.held and name not in self._seen[key]:
                    self._seen[key].add(name)
                    where = np.round(data.xpos[other], 3).tolist()
                    self.lines.append(
                        f"world {self._worlds[key]} step {world.step_count}: {model.body(part).name} touches {name} "
                        f"at {where} during {self._calls.get(key, 'settling')}"
                    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, required=True, help="a config file (reference format)")
    parser.add_argument("--episode", type=int, required=True, help="episode_id within the file")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    loaded = load_config_file(args.config)
    matches = [e for e in loaded.episodes if e.episode_id == args.episode]
    if not matches:
        ids = ", ".join(str(e.episode_id) for e in loaded.episodes)
        parser.error(f"{args.config} has no episode {args.episode}; it has {ids}")
    log = ContactLog()
    log.install()
    run = execute_episode(EpisodeJob.of(loaded, matches[0], seed=args.seed))
    print("\n".join(log.lines))
    print("errors:", [error.message for error in run.errors] or "none")


if __name__ == "__main__":
    main()
