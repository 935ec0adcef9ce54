"""Success margins: do outcomes survive a change no user would notice?

Every object of every layout is moved by `--nudge` metres in x (0.1 mm by default) and the
same scenarios are run again (NeSyCR, offline reasoner, in this process); each episode's
outcome (success, and every subtask's outcome) is compared with the line of a finished run
of the unmoved scenarios. Usage (from the repository root):

    .venv/bin/nesycr bench --configs CONFIGS --seeds 0 --out runs/plain
    .venv/bin/python benchmarks/margins.py --configs CONFIGS --against runs/plain [--limit N] [--workers N]

Prints the share of episodes whose outcome agrees, and lists those that flipped.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from nesycr.bench.episode import run_episode
from nesycr.bench.plan import load_configs, plan_jobs
from nesycr.bench.results import EpisodeResult, read_results
from nesycr.embodiment import Embodiment
from nesycr.env import layout
from nesycr.env.config import SubtaskConfig
from nesycr.env.layout import SideLayout
from nesycr.env.mujoco import scene


def nudged(nudge: float) -> Callable[[Sequence[SubtaskConfig], int, Embodiment, int], SideLayout]:
    """`layout.lay_out`, with every object moved by `nudge` metres in x."""
    plain = layout.lay_out

    def lay_out(subtasks: Sequence[SubtaskConfig], episode_id: int, embodiment: Embodiment, seed: int) -> SideLayout:
        side = plain(subtasks, episode_id, embodiment, seed)
        tasks = tuple(
            dataclasses.replace(
                task,
                placed=tuple(dataclasses.replace(p, pos=(p.pos[0] + nudge, p.pos[1], p.pos[2])) for p in task.placed),
            )
            for task in side.tasks
        )
        return dataclasses.replace(side, tasks=tasks)

    return lay_out


def outcome(result: EpisodeResult) -> tuple[bool, tuple[tuple[str, str], ...]]:
    return result.success, tuple(sorted((s.task, s.outcome) for s in result.subtasks))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, required=True)
    parser.add_argument("--against", type=Path, required=True, help="run folder of the unmoved scenarios")
    parser.add_argument("--nudge", type=float, default=1e-4)
    parser.add_argument("--limit", type=int, default=None, help="at most this many episodes")
    parser.add_argument("--workers", type=int, default=1, help="processes (default: 1)")
    args = parser.parse_args()
    plain = {r.key: r for r in read_results(args.against / "results.jsonl")[0]}
    jobs = [j for j in plan_jobs(load_configs(args.configs), seeds=sorted({r.seed for r in plain.values()}),
                                 method="nesycr") if j.key in plain][: args.limit]
    flipped = []
    with ProcessPoolExecutor(max_workers=max(args.workers, 1), initializer=_nudge, initargs=(args.nudge,)) as pool:
        runs = pool.map(run_episode, jobs)
        for index, (job, moved) in enumerate(zip(jobs, runs, strict=True), start=1):
            _compare(str(job.key), plain[job.key], moved, flipped, index, len(jobs))
    agree = len(jobs) - len(flipped)
    print(f"{agree}/{len(jobs)} outcomes agree ({100.0 * agree / max(len(jobs), 1):.1f}%) "
          f"with every object moved {1000 * args.nudge:.2f} mm in x")


def _nudge(nudge: float) -> None:
    """Each worker lays out every scene nudged."""
    scene.lay_out = nudged(nudge)


def _compare(key: str, before: EpisodeResult, moved: EpisodeResult, flipped: list[str], index: int, total: int) -> None:
    if outcome(moved) != outcome(before):
        flipped.append(f"{key}: {outcome(before)} -> {outcome(moved)}")
        print(f"FLIPPED {flipped[-1]}", flush=True)
    if index % 20 == 0:
        print(f"{index}/{total} episodes, {len(flipped)} flipped", flush=True)


if __name__ == "__main__":
    main()
