"""Which perturbed scene graphs (Table 12) change the program, and where the rest go wrong: no simulation of it.

For each scenario with a recorded source demonstration (`--demo-dir` of a bench run), the
target is set up once, and NeSyCR with the offline reasoner specifies and writes its program
from the demonstration as observed and from each perturbation of it. A perturbed run whose
program is the unperturbed one's ends the same way (the simulation is deterministic), so the
share of "same program" is a floor under the SR a perturbation keeps, measured in seconds per
scenario instead of a full bench run. The others are sorted by what happened: the world model
failed, the adaptation did not converge, the code writer refused an operator, or a different
program came out (its outcome is unknown here; a bench run tells). Usage:

    .venv/bin/python benchmarks/perturbed_programs.py --configs ../shared/benchmark/official-configs \
        --demo-dir runs/demos --seeds 0 --episodes 0,1,2,3 [--perturb noise=0.1 drop=0.1] [--show 5]
"""

from __future__ import annotations

import argparse
import hashlib
from collections import Counter
from dataclasses import replace
from pathlib import Path

from nesycr.bench import stages
from nesycr.bench.episode import EpisodeRun, specify_and_synthesise
from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.plan import load_configs, plan_jobs
from nesycr.bench.timing import Stopwatch
from nesycr.env.config import Side
from nesycr.env.demonstration import Demonstration, demonstration_folder, is_saved, load
from nesycr.env.scenario import open_scenario
from nesycr.env.scene_facts import scene_facts
from nesycr.methods.registry import make_method
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.world_model import Refusal
from nesycr.reasoning.registry import make_reasoner
from nesycr.symbolic.atoms import State


def outcome(
    job: EpisodeJob, demo: Demonstration, state: State, objects: tuple[str, ...], facts: str
) -> tuple[str, str, tuple[str, ...]]:
    """(kind, detail, procedure): "program" with the program's digest, or the stage that failed."""
    reasoner = make_reasoner("offline")
    run = EpisodeRun(job)
    clock = Stopwatch()

    def specify(refusals: tuple[Refusal, ...]) -> TaskSpecification:
        problem = replace(stages.transfer_problem(job, demo, state, objects, {}, {}), refusals=refusals)
        return stages.specify(make_method("nesycr", reasoner=reasoner), problem, clock)

    spec, program = specify_and_synthesise(run, specify, reasoner, {}, facts)
    procedure = tuple(op.name for op in spec.procedure) if spec is not None else ()
    if program is not None and spec is not None:
        if not spec.converged:
            return "not converged", "", procedure
        return "program", hashlib.sha256(program.source.encode()).hexdigest()[:12], procedure
    error = run.errors[-1]
    return f"{error.stage} {error.kind}", error.message, procedure


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, required=True)
    parser.add_argument("--demo-dir", type=Path, required=True)
    parser.add_argument("--seeds", default="0")
    parser.add_argument("--episodes", default=None, help="episode ids, comma-separated (default: all)")
    parser.add_argument("--perturb", nargs="+", default=["noise=0.1", "drop=0.1"])
    parser.add_argument("--show", type=int, default=5, help="failures to print per perturbation")
    args = parser.parse_args()
    jobs = plan_jobs(
        load_configs(args.configs),
        seeds=[int(s) for s in args.seeds.split(",")],
        method="nesycr",
        demo_dir=args.demo_dir,
        episodes=[int(e) for e in args.episodes.split(",")] if args.episodes else None,
    )
    tally: dict[str, Counter[str]] = {p: Counter() for p in args.perturb}
    shown: dict[str, list[str]] = {p: [] for p in args.perturb}
    for n, job in enumerate(jobs, start=1):
        folder = demonstration_folder(args.demo_dir, job.config_name, job.episode_id, Side.SOURCE, job.seed)
        if not is_saved(folder):
            raise SystemExit(f"{folder}: no recorded demonstration; run the bench with --demo-dir first")
        demo = load(folder)
        live = open_scenario(job.side(Side.TARGET))
        state, objects = live.observe(), live.world.object_names
        facts = scene_facts(live.world, lambda name: name)
        base = outcome(job, demo, state, objects, facts)
        for perturbation in args.perturb:
            perturbed = job.model_copy(update={"perturbation": perturbation})
            kind, detail, procedure = outcome(perturbed, demo, state, objects, facts)
            if (kind, detail) == base[:2]:
                verdict = "same program" if kind == "program" else "same failure"
            elif kind == "program":
                verdict = "other program"
            else:
                verdict = kind
            tally[perturbation][verdict] += 1
            if verdict not in ("same program", "same failure") and len(shown[perturbation]) < args.show:
                pairs = enumerate(zip(base[2], procedure, strict=False))
                first = next((i for i, (a, b) in pairs if a != b), min(len(base[2]), len(procedure)))
                shown[perturbation].append(
                    f"{job.key}: {verdict}: {detail[:300]}\n      procedure differs from step {first}: "
                    f"{base[2][first:first + 3]} -> {procedure[first:first + 3]}"
                )
        print(f"\r{n}/{len(jobs)} scenarios", end="", flush=True)
    print()
    for perturbation in args.perturb:
        counts = tally[perturbation]
        total = sum(counts.values())
        print(f"{perturbation}: " + ", ".join(f"{k} {v}" for k, v in counts.most_common()) + f" (of {total})")
        for line in shown[perturbation]:
            print("   ", line)


if __name__ == "__main__":
    main()
