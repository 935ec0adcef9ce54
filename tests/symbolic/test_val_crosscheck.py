"""Our rollout against VAL, an independent C++ validator, on IPC domains.

Problems come from pypddl-datasets' offline generators, plans from Fast Downward, and each
plan is also broken on purpose (a step dropped, two swapped, truncated, a wrong argument,
a step repeated). On every plan our verdict must equal VAL's in both dimensions: executable
or the index of the first failing step, and whether the goal holds.
"""

from __future__ import annotations

import random
from collections import Counter
from pathlib import Path
from typing import Any

import pytest

from nesycr.symbolic import Domain, PlanStep, Problem, ground_plan, parse_plan, read_domain, read_problem, rollout
from tests.symbolic.planning_tools import Tools, generator, plan_with_fast_downward, tools_or_skip, validate_with_val

CASES: dict[str, list[dict[str, Any]]] = {
    "blocks_4": [{"num_blocks": 5, "seed": 1}, {"num_blocks": 6, "seed": 2}],
    "gripper": [{"num_balls": 3}, {"num_balls": 4}],
    "ferry": [{"num_cars": 3, "num_locations": 3, "seed": 1}, {"num_cars": 2, "num_locations": 4, "seed": 2}],
    "logistics": [
        {"num_cities": 2, "city_size": 2, "num_packages": 3, "num_airplanes": 1, "seed": 1},
        {"num_cities": 3, "city_size": 1, "num_packages": 2, "num_airplanes": 1, "seed": 2},
    ],
    "miconic": [{"num_floors": 4, "num_passengers": 3, "seed": 1}, {"num_floors": 3, "num_passengers": 2, "seed": 2}],
    "childsnack": [
        {"num_children": 3, "num_trays": 2, "gluten_factor": 0.5, "seed": 1},
        {"num_children": 2, "num_trays": 1, "gluten_factor": 0.5, "seed": 2},
    ],
    "visitall": [{"width": 3, "height": 3, "seed": 1}, {"width": 4, "height": 2, "seed": 2}],
    "spanner": [
        {"num_spanners": 2, "num_nuts": 2, "num_locations": 3, "seed": 1},
        {"num_spanners": 3, "num_nuts": 1, "num_locations": 2, "seed": 2},
    ],
    "termes": [
        {"size_x": 3, "size_y": 3, "min_height": 1, "max_height": 2, "num_towers": 1, "seed": 1},
        {"size_x": 3, "size_y": 2, "min_height": 1, "max_height": 1, "num_towers": 1, "seed": 2},
    ],
    "satellite": [
        {"num_satellites": 1, "max_instruments": 1, "num_modes": 2, "num_targets": 3, "num_observations": 2, "seed": 1},
        {"num_satellites": 2, "max_instruments": 2, "num_modes": 2, "num_targets": 2, "num_observations": 2, "seed": 2},
    ],
    "tpp": [
        {"num_products": 2, "num_markets": 2, "num_trucks": 1, "num_depots": 1, "max_level": 2, "seed": 1},
        {"num_products": 1, "num_markets": 2, "num_trucks": 1, "num_depots": 1, "max_level": 2, "seed": 2},
    ],
    "depots": [
        {
            "num_depots": 1,
            "num_distributors": 1,
            "num_trucks": 1,
            "num_pallets": 2,
            "num_hoists": 2,
            "num_crates": 2,
            "seed": 1,
        },
    ],
    "zenotravel": [{"num_cities": 3, "num_planes": 1, "num_people": 2, "seed": 1}],
    "driverlog": [{"num_locations": 3, "num_drivers": 1, "num_packages": 2, "num_trucks": 1, "seed": 1}],
}


def broken_variants(
    plan: tuple[PlanStep, ...], problem: Problem, domain: Domain, rng: random.Random
) -> dict[str, tuple[PlanStep, ...]]:
    """The plan itself and broken copies; each kind at positions drawn from `rng`."""
    n = len(plan)
    variants: dict[str, tuple[PlanStep, ...]] = {"original": plan}
    if n < 2:
        return variants
    for i in sorted(rng.sample(range(n), min(3, n))):
        variants[f"drop {i}"] = plan[:i] + plan[i + 1 :]
    for i in sorted(rng.sample(range(n - 1), min(2, n - 1))):
        variants[f"swap {i} {i + 1}"] = (*plan[:i], plan[i + 1], plan[i], *plan[i + 2 :])
    i, j = sorted(rng.sample(range(n), 2))
    swapped = list(plan)
    swapped[i], swapped[j] = swapped[j], swapped[i]
    variants[f"swap {i} {j}"] = tuple(swapped)
    variants["truncated half"] = plan[: n // 2]
    variants["truncated last"] = plan[:-1]
    k = rng.randrange(n)
    variants[f"repeat {k}"] = plan[: k + 1] + plan[k:]
    types = problem.object_types(domain)
    for _ in range(2):
        k = rng.randrange(n)
        step = plan[k]
        if not step.args:
            continue
        a = rng.randrange(len(step.args))
        wanted = domain.schema(step.name).parameters[a].type_name
        pool = sorted(o for o, t in types.items() if domain.is_subtype(t, wanted) and o != step.args[a])
        if pool:
            args = list(step.args)
            args[a] = rng.choice(pool)
            variants[f"wrong arg {k}.{a}={args[a]}"] = (*plan[:k], PlanStep(step.name, tuple(args)), *plan[k + 1 :])
    return variants


def crosscheck(cases: dict[str, list[dict[str, Any]]], tmp_path: Path, seed: int) -> tuple[int, Counter[str]]:
    """Compare verdicts on every plan; return how many were checked and their kinds (VAL's view)."""
    tools: Tools = tools_or_skip()
    rng = random.Random(seed)
    checked = 0
    kinds: Counter[str] = Counter()
    mismatches: list[str] = []
    for name, problems in cases.items():
        domain_file = tools.ipc / name / "domain.pddl"
        domain = read_domain(domain_file)
        for number, kwargs in enumerate(problems):
            work = tmp_path / f"{name}-{number}"
            work.mkdir()
            problem_text = generator(name)(**kwargs)
            problem_file = work / "problem.pddl"
            problem_file.write_text(problem_text)
            problem = read_problem(problem_text)
            found = plan_with_fast_downward(tools, domain_file, problem_file, work)
            if found is None:
                kinds["unsolvable problem"] += 1
                continue
            plan = parse_plan(found)
            typing = problem.typing(domain)
            for label, steps in broken_variants(plan, problem, domain, rng).items():
                plan_file = work / f"plan-{checked}.txt"
                plan_file.write_text("".join(f"{s}\n" for s in steps))
                theirs = validate_with_val(tools, domain_file, problem_file, plan_file)
                ours = rollout(problem.init, ground_plan(domain, problem, steps), problem.goal, typing)
                mine = (ours.valid, ours.failed_index, ours.goal_satisfied)
                val = (theirs.executable, theirs.failed_index, theirs.goal_satisfied)
                if mine != val:
                    mismatches.append(f"{name}#{number} {label}: ours {mine}, VAL {val}")
                kinds["valid" if val[2] else "goal unmet" if val[0] else "fails"] += 1
                checked += 1
    assert not mismatches, "\n".join(mismatches)
    return checked, kinds


def test_rollout_agrees_with_val_on_fast_downward_plans_and_broken_variants(tmp_path: Path) -> None:
    checked, kinds = crosscheck(CASES, tmp_path, seed=20240601)
    assert len(CASES) >= 5 and checked >= 200 and not kinds["unsolvable problem"], (len(CASES), checked, kinds)
    assert min(kinds["valid"], kinds["goal unmet"], kinds["fails"]) >= 10, kinds


@pytest.mark.slow
def test_rollout_agrees_with_val_on_more_seeds(tmp_path: Path) -> None:
    """The same sizes with five more seeds per seeded domain (about 700 plans)."""
    more = {
        name: [{**problems[0], "seed": seed} for seed in range(3, 8)]
        for name, problems in CASES.items()
        if "seed" in problems[0]
    }
    checked, kinds = crosscheck(more, tmp_path, seed=7)
    assert checked >= 600 and kinds["valid"] >= 50, (checked, kinds)
