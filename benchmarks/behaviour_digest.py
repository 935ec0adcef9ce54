"""A bit-for-bit fingerprint of what the pipeline does on 10 reference episodes.

For each episode (seed 0, NeSyCR with the offline reasoner) it writes the source
demonstration (every keyframe's action, simulation step, symbolic state and object states,
floats as `repr`) and every API call of the generated program in the target with its
arguments and what it returned or raised, plus the episode's result line without its wall-clock times.
Run it before and after a change that must not change behaviour, then compare the files:

    .venv/bin/python benchmarks/behaviour_digest.py --out runs/digest_before.json
    ... change the code ...
    .venv/bin/python benchmarks/behaviour_digest.py --out runs/digest_after.json --compare runs/digest_before.json

`--compare` prints the first difference per episode and exits 1 if any episode differs.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from nesycr.bench.episode import execute_episode
from nesycr.bench.plan import load_configs, plan_jobs
from nesycr.env.config import Side
from nesycr.env.scenario import open_scenario
from nesycr.policy import run_policy

DEFAULT_CONFIGS = Path(__file__).resolve().parents[1] / ".." / "shared" / "benchmark" / "official-configs"
EPISODES = (
    ("obst_low", 0),
    ("obst_high", 1),
    ("affo_medium", 1),
    ("affo_high", 2),
    ("grip_low", 2),
    ("grip_high", 0),
    ("vacu_medium", 3),
    ("comb_low", 0),
    ("comb_medium", 5),
    ("comb_high", 3),
)


def _logged(name: str, function: Callable[..., Any], log: list[list[str]]) -> Callable[..., Any]:
    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            value = function(*args, **kwargs)
        except Exception as exc:
            log.append([name, repr(args), repr(sorted(kwargs.items())), f"raised {type(exc).__name__}: {exc}"])
            raise
        log.append([name, repr(args), repr(sorted(kwargs.items())), repr(value)])
        return value

    return call


def without_clock(line: dict[str, Any]) -> dict[str, Any]:
    """A result line without its wall-clock times, the one part that differs between runs."""
    line.pop("timings", None)
    for usage in line.get("reasoner_usage", {}).values():
        usage.pop("seconds", None)
    return line


def digest_episode(config_name: str, episode_id: int, configs: Path) -> dict[str, Any]:
    config = next(c for c in load_configs(configs) if c.name == config_name)
    (job,) = plan_jobs([config], seeds=[0], method="nesycr", episodes=[episode_id])
    run = execute_episode(job)
    demo = run.demonstration
    keyframes = []
    if demo is not None:
        for k in demo.keyframes:
            objects = {n: [repr(s.pos), repr(s.bbox), repr(s.joint)] for n, s in k.objects.items()}
            keyframes.append([k.index, k.action, k.sim_step, sorted(str(a) for a in k.state), objects])
    calls: list[list[str]] = []
    if run.program is not None:
        api = open_scenario(job.side(Side.TARGET)).api
        functions = {n: _logged(n, f, calls) for n, f in api.functions().items()}
        run_policy(run.program.source, functions)
    assert run.result is not None
    line = run.result.model_dump(mode="json")
    without_clock(line)
    return {
        "demonstration": keyframes,
        "program": run.program.source if run.program else None,
        "calls": calls,
        "result": line,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", type=Path, default=DEFAULT_CONFIGS)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--compare", type=Path, default=None, help="a digest to compare with")
    args = parser.parse_args()
    digest = {}
    for config_name, episode_id in EPISODES:
        key = f"{config_name}/{episode_id}"
        digest[key] = digest_episode(config_name, episode_id, args.configs)
        print(f"{key}: {len(digest[key]['demonstration'])} keyframes, {len(digest[key]['calls'])} API calls")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(digest, indent=1) + "\n")
    if args.compare is None:
        return
    before = json.loads(args.compare.read_text())
    for episode in before.values():
        without_clock(episode["result"])
    differing = 0
    for key, after in digest.items():
        for part in ("demonstration", "program", "calls", "result"):
            if before.get(key, {}).get(part) != after[part]:
                differing += 1
                print(f"DIFFERS {key}: {part}")
                break
        else:
            print(f"same    {key}")
    print(f"{len(digest) - differing}/{len(digest)} episodes identical")
    sys.exit(1 if differing else 0)


if __name__ == "__main__":
    main()
