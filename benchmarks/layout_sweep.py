"""The layout checker over random layouts: how many break a rule, and how fast it decides.

Random sides (1-4 distinct subtasks, any variant 0-999999, any obstruction level, density and
episode id, either robot) are laid out and checked against all four rules (workspace, reach,
interpenetration, obstruction). `--jittered` of them use a scenario seed other than 0, so the
seed's variation and its re-draws are exercised too. Usage (from the repository root):

    .venv/bin/python benchmarks/layout_sweep.py [--layouts 10000] [--jittered 1000] [--seed 0]

Prints the number of invalid layouts, the first few problems, and the time per layout.
"""

from __future__ import annotations

import argparse
import random
import time
from collections import Counter

from nesycr.embodiment import Embodiment
from nesycr.env.config import SubtaskConfig
from nesycr.env.layout import LayoutError, lay_out, layout_problems
from nesycr.env.tasks import build_tasks
from nesycr.vocabulary import TASK_NAMES


def random_side(rng: random.Random) -> tuple[tuple[SubtaskConfig, ...], int, Embodiment]:
    multi = rng.randrange(3)
    subtasks = tuple(
        SubtaskConfig(task=task, variant=rng.randrange(1_000_000), obst_level=rng.randrange(3), multi_level=multi)
        for task in rng.sample(TASK_NAMES, rng.randint(1, 4))
    )
    return subtasks, rng.randrange(1_000_000), rng.choice(list(Embodiment))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", type=int, default=10_000, help="reference-seed layouts (default 10000)")
    parser.add_argument("--jittered", type=int, default=1_000, help="layouts under seeds 1-100 (default 1000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random sides")
    args = parser.parse_args()
    rng = random.Random(args.seed)
    problems: Counter[str] = Counter()
    examples: list[str] = []
    started = time.perf_counter()
    for index in range(args.layouts + args.jittered):
        subtasks, episode_id, embodiment = random_side(rng)
        try:
            if index < args.layouts:
                found = layout_problems(build_tasks(subtasks, episode_id), embodiment)
            else:
                lay_out(subtasks, episode_id, embodiment, rng.randint(1, 100))
                found = []
        except LayoutError as error:
            found = [str(error)]
        for problem in found:
            problems[problem.split(":")[0]] += 1
            if len(examples) < 5:
                examples.append(f"{[(s.task, s.variant, s.obst_level) for s in subtasks]} ep {episode_id}: {problem}")
    seconds = time.perf_counter() - started
    total = args.layouts + args.jittered
    invalid = sum(problems.values())
    print(f"{total} layouts ({args.layouts} at seed 0, {args.jittered} jittered): {invalid} rule breaks")
    for rule, count in problems.most_common():
        print(f"  {rule}: {count}")
    for example in examples:
        print(f"  e.g. {example}")
    print(f"{1000 * seconds / total:.1f} ms per layout, {seconds:.0f} s in all")


if __name__ == "__main__":
    main()
