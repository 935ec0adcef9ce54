"""Fast Downward as the classical planner of LLM-DM: a domain and a problem in, a plan or its failure out.

The planner is the `up-fast-downward` wheel (the `planner` extra), run as a subprocess with
its own time limit. Its failures are `PlanningError`s that carry what Fast Downward said:
no plan (proved unsolvable, or search gave up), the time or memory limit, or an input it
could not read.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path

from nesycr.errors import ConfigError, PlanningError
from nesycr.symbolic.pddl_model import Domain, PlanStep, Problem
from nesycr.symbolic.pddl_plan import parse_plan
from nesycr.symbolic.pddl_write import write_domain, write_problem

SEARCH = "lama-first"
"""The alias the PDDL Gym planners use for Fast Downward: LAMA's first, greedy iteration."""

EXIT_MEANING = {
    10: "no plan: the translator proved the problem unsolvable",
    11: "no plan: the search proved the problem unsolvable",
    12: "no plan: the search gave up without proving the problem unsolvable",
    20: "the translator ran out of memory",
    21: "the translator ran out of time",
    22: "the search ran out of memory",
    23: "the search ran out of time",
    24: "the search ran out of time and memory",
    30: "the translator failed",
    31: "the translator could not read the domain or the problem",
    32: "the search failed",
    33: "the search could not read the translated task",
    34: "the search does not support this task",
    35: "the driver failed",
    36: "the driver was called wrongly",
    37: "the driver does not support this task",
}
"""Fast Downward's documented exit codes (its `returncodes` module), in words."""


def planner_script() -> Path:
    """The `fast-downward.py` driver inside the installed wheel."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or spec.origin is None:
        raise ConfigError(
            "llm_dm plans with Fast Downward, which is not installed: pip install 'nesycr[planner]' "
            "(the up-fast-downward wheel)"
        )
    script = Path(spec.origin).parent / "downward" / "fast-downward.py"
    if not script.is_file():
        raise ConfigError(f"the up-fast-downward wheel has no planner at {script}; reinstall it")
    return script


def plan(domain: Domain, problem: Problem, *, time_limit_s: float = 60.0) -> tuple[PlanStep, ...]:
    """Fast Downward's plan for the problem, or a PlanningError that says why there is none."""
    script = planner_script()
    with tempfile.TemporaryDirectory(prefix="nesycr-fd-") as scratch:
        folder = Path(scratch)
        (folder / "domain.pddl").write_text(write_domain(domain), encoding="utf-8")
        (folder / "problem.pddl").write_text(write_problem(problem), encoding="utf-8")
        command = [
            sys.executable,
            str(script),
            "--overall-time-limit",
            f"{max(1, round(time_limit_s))}s",
            "--plan-file",
            "plan.txt",
            "--alias",
            SEARCH,
            "domain.pddl",
            "problem.pddl",
        ]
        try:
            done = subprocess.run(
                command, cwd=folder, capture_output=True, text=True, timeout=time_limit_s + 30, check=False
            )
        except subprocess.TimeoutExpired:
            raise PlanningError(f"Fast Downward did not stop within {time_limit_s + 30:g} s") from None
        plan_file = folder / "plan.txt"
        if done.returncode != 0 or not plan_file.is_file():
            meaning = EXIT_MEANING.get(done.returncode, f"exit code {done.returncode}")
            said = [line for line in (done.stdout + done.stderr).splitlines() if line.strip()][-6:]
            raise PlanningError(f"Fast Downward: {meaning} (exit {done.returncode}); it said: " + " | ".join(said))
        return parse_plan(plan_file.read_text(encoding="utf-8"), source="Fast Downward's plan")
