"""Rollout throughput of nesycr.symbolic against unified-planning's SequentialSimulator.

Both sides run the same ground procedures (seeded random walks of applicable actions in IPC
problems from pypddl-datasets' offline generators) from the same initial state, checking
every action's preconditions and the goal at the end, and both must reach the same final
state. Run from the repository root:

    .venv/bin/python benchmarks/symbolic.py

Needs the dev extras (unified-planning, pypddl-datasets); nothing is downloaded.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import itertools
import random
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nesycr.symbolic import Domain, Operator, Problem, read_domain, read_problem, rollout, unmet_preconditions

IPC = "pypddl_datasets.generators.classical.ipc"
TARGET = 50.0

PROBLEMS: dict[str, dict[str, Any]] = {
    "blocks_4": {"num_blocks": 8, "seed": 1},
    "gripper": {"num_balls": 6},
    "visitall": {"width": 6, "height": 6, "seed": 1},
    "termes": {"size_x": 4, "size_y": 3, "min_height": 1, "max_height": 2, "num_towers": 2, "seed": 1},
}


@dataclass(frozen=True)
class Case:
    name: str
    domain_file: Path
    problem_file: Path
    domain: Domain
    problem: Problem
    ground: tuple[tuple[Operator, str, tuple[str, ...]], ...]


def load_case(name: str, workdir: Path) -> Case:
    spec = importlib.util.find_spec(IPC)
    if spec is None or spec.origin is None:
        raise SystemExit("pypddl-datasets is not installed: pip install -e '.[dev]'")
    domain_file = Path(spec.origin).parent / name / "domain.pddl"
    make_problem: Callable[..., str] = importlib.import_module(f"{IPC}.{name}.generator").make_problem
    problem_file = workdir / f"{name}.pddl"
    problem_file.write_text(make_problem(**PROBLEMS[name]))
    domain, problem = read_domain(domain_file), read_problem(problem_file)
    by_type = problem.objects_by_type(domain)
    ground = []
    for schema in domain.schemas:
        pools = [sorted(by_type[p.type_name]) for p in schema.parameters]
        for values in itertools.product(*pools):
            ground.append((schema.ground(values), schema.name, values))
    return Case(name, domain_file, problem_file, domain, problem, tuple(ground))


def random_walk(case: Case, length: int, rng: random.Random) -> list[tuple[Operator, str, tuple[str, ...]]]:
    """A procedure of `length` actions, each applicable where it is taken."""
    typing = case.problem.typing(case.domain)
    state = case.problem.init
    walk = []
    for step in range(length):
        applicable = [g for g in case.ground if not unmet_preconditions(state, g[0], typing)]
        if not applicable:
            raise SystemExit(f"{case.name}: dead end after {step} actions; pick another problem or seed")
        choice = rng.choice(applicable)
        walk.append(choice)
        state = (state - choice[0].delete) | choice[0].add
    return walk


def throughput(run: Callable[[], int], actions: int, min_seconds: float, min_repeats: int) -> float:
    """Median actions per second over repeats; `run` returns how many actions it executed."""
    rates = []
    spent = 0.0
    while len(rates) < min_repeats or spent < min_seconds:
        start = time.perf_counter()
        executed = run()
        elapsed = time.perf_counter() - start
        if executed != actions:
            raise SystemExit(f"a valid walk stopped after {executed} of {actions} actions")
        rates.append(actions / elapsed)
        spent += elapsed
    return statistics.median(rates)


def up_simulator(case: Case) -> tuple[Any, Any]:
    import unified_planning as up
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import SequentialSimulator

    up.shortcuts.get_environment().credits_stream = None
    problem = PDDLReader().parse_problem(str(case.domain_file), str(case.problem_file))
    return problem, SequentialSimulator(problem=problem)


def compare(
    case: Case,
    up_problem: Any,
    sim: Any,
    walk: list[tuple[Operator, str, tuple[str, ...]]],
    min_seconds: float,
    min_repeats: int,
) -> tuple[float, float]:
    """Throughput of both simulators on one walk, after checking they reach the same state."""
    from unified_planning.plans import ActionInstance

    ops = [w[0] for w in walk]
    instances = [ActionInstance(up_problem.action(a), tuple(up_problem.object(o) for o in args)) for _, a, args in walk]
    typing = case.problem.typing(case.domain)
    final: dict[str, Any] = {}

    def ours() -> int:
        result = rollout(case.problem.init, ops, case.problem.goal, typing)
        final["ours"] = result.state
        return len(result.executed)

    def theirs() -> int:
        state = sim.get_initial_state()
        done = 0
        for instance in instances:
            state = sim.apply(state, instance)
            if state is None:
                break
            done += 1
        sim.is_goal(state)
        final["up"] = state
        return done

    fast = throughput(ours, len(walk), min_seconds, min_repeats)
    slow = throughput(theirs, len(walk), min_seconds, min_repeats)
    em = up_problem.environment.expression_manager
    for atom in case.problem.init | {a for op in ops for a in op.add | op.delete}:
        fluent = em.FluentExp(up_problem.fluent(atom.predicate), [up_problem.object(o) for o in atom.args])
        if final["up"].get_value(fluent).bool_constant_value() != (atom in final["ours"]):
            raise SystemExit(f"{case.name} walk of {len(walk)}: final states differ at {atom}")
    return fast, slow


def bench(names: Sequence[str], lengths: Sequence[int], seed: int, min_seconds: float, min_repeats: int) -> float:
    """Print the table and return the smallest ratio."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            case = load_case(name, Path(tmp))
            up_problem, sim = up_simulator(case)
            rng = random.Random(seed)
            for length in lengths:
                fast, slow = compare(case, up_problem, sim, random_walk(case, length, rng), min_seconds, min_repeats)
                rows.append((name, length, fast, slow, fast / slow))
            sim.destroy()
    print(f"{'domain':<10} {'actions':>7} {'nesycr act/s':>14} {'UP act/s':>12} {'ratio':>8}")
    for name, length, fast, slow, ratio in rows:
        print(f"{name:<10} {length:>7} {fast:>14,.0f} {slow:>12,.0f} {ratio:>7.1f}x")
    ratios = [r[-1] for r in rows]
    low, mean = min(ratios), statistics.geometric_mean(ratios)
    verdict = "met" if low >= TARGET else "NOT met"
    print(f"ratio: min {low:.1f}x, geometric mean {mean:.1f}x (target >= {TARGET:.0f}x: {verdict})")
    return low


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--domains", nargs="+", default=list(PROBLEMS), choices=list(PROBLEMS))
    parser.add_argument("--lengths", nargs="+", type=int, default=[10, 100, 1000])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--min-seconds", type=float, default=0.3, help="time spent per measurement, at least")
    parser.add_argument("--min-repeats", type=int, default=5)
    args = parser.parse_args(argv)
    bench(args.domains, args.lengths, args.seed, args.min_seconds, args.min_repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
