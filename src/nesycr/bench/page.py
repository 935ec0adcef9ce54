"""One self-contained HTML page per episode: what happened, without digging through JSON.

`nesycr run` writes it as `index.html` beside the episode's files. Everything is local (inline
style, relative links to the files written beside it), so the page opens offline. From top
to bottom: the instruction and each subtask's outcome, the demonstration's and the
execution's films side by side, the views before and after, the demonstration's keyframes
with the operator learned at each, the adapted procedure as a diff against the demonstrated
one (each inserted, deleted and rewritten action with the violated preconditions that caused
it), the reasoner's calls with their prompts and answers, the program with the line that
raised, and the time split.
"""

from __future__ import annotations

import difflib
import html
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from nesycr.env.stage import FILM_CAMERAS
from nesycr.errors import BenchError
from nesycr.methods.adaptation import AdaptationStep
from nesycr.symbolic.operators import Operator

if TYPE_CHECKING:
    from nesycr.bench.episode import EpisodeRun

STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 2em auto; max-width: 72em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.15em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; } td, th { padding: .2em .7em; border: 1px solid #ddd; text-align: left; }
.full_success, .inserted { background: #e3f6e3; } .partial_success, .rewritten { background: #fff3d6; }
.fail, .deleted { background: #fbe2e2; } .deleted .name { text-decoration: line-through; }
.views { display: grid; grid-template-columns: repeat(3, 1fr); gap: .6em; } .views figure { margin: 0; }
.views img { width: 100%; } pre { background: #f6f6f6; padding: .6em; overflow-x: auto; }
.raised { background: #fbe2e2; font-weight: bold; } .why { color: #555; font-size: .92em; }
.films { display: grid; grid-template-columns: 1fr 1fr; gap: .8em; } .films video { width: 100%; }
.keyframes { display: grid; grid-template-columns: repeat(4, minmax(0, 1fr)); gap: .6em; }
.keyframes code { overflow-wrap: anywhere; }
.keyframes figure { margin: 0; } .keyframes img { width: 100%; } figcaption { font-size: .9em; }
details pre { max-height: 30em; } summary { cursor: pointer; }
"""


@dataclass(frozen=True)
class ProcedureChange:
    """One action of the diff: kept, inserted, deleted, or rewritten (replaced in place)."""

    kind: str
    name: str


def procedure_changes(demonstrated: Sequence[str], adapted: Sequence[str]) -> list[ProcedureChange]:
    """The adapted procedure against the demonstrated one, action by action, in order."""
    changes: list[ProcedureChange] = []
    for tag, a0, a1, b0, b1 in difflib.SequenceMatcher(a=demonstrated, b=adapted, autojunk=False).get_opcodes():
        if tag == "equal":
            changes += [ProcedureChange("kept", n) for n in adapted[b0:b1]]
        elif tag == "delete":
            changes += [ProcedureChange("deleted", n) for n in demonstrated[a0:a1]]
        elif tag == "insert":
            changes += [ProcedureChange("inserted", n) for n in adapted[b0:b1]]
        else:
            changes += [ProcedureChange("deleted", n) for n in demonstrated[a0:a1]]
            changes += [ProcedureChange("rewritten", n) for n in adapted[b0:b1]]
    return changes


def _causes(name: str, kind: str, trace: Sequence[AdaptationStep]) -> list[str]:
    """The violated preconditions of the applied explorations whose patch added or removed `name`."""
    side = "search" if kind == "deleted" else "replace"
    found: list[str] = []
    for step in trace:
        if step.patch is None or not step.applied:
            continue
        names = {line.strip() for line in getattr(step.patch, side).splitlines() if line and not line[0].isspace()}
        if name in names:
            violated = ", ".join(map(str, step.violated)) or "the goal was not reached: " + ", ".join(
                map(str, step.unmet_goal)
            )
            found.append(f"#{step.iteration}: {violated}")
    return found


def _short(action: str) -> str:
    """An API call with its numbers to the millimetre (or milliradian): readable under a still."""
    return re.sub(r"-?\d+\.\d{4,}", lambda m: f"{float(m.group()):.3f}", action)


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _operators(ops: Sequence[Operator]) -> str:
    """The procedure as a table; a baseline's plan in words shows each step's text, which is all it has."""
    worded = any(op.description for op in ops)
    rows = "".join(
        f"<tr><td>{i}</td><td>{_e(op.name)}</td>"
        + (f"<td>{_e(op.description)}</td>" if worded else "")
        + f"<td>{_e(', '.join(map(str, op.effects)))}</td></tr>"
        for i, op in enumerate(ops, start=1)
    )
    head = "<th>#</th><th>operator</th>" + ("<th>step</th>" if worded else "") + "<th>effects</th>"
    return f"<table><tr>{head}</tr>{rows}</table>"


def _program(source: str, raised: int) -> str:
    lines = []
    for number, line in enumerate(source.splitlines(), start=1):
        mark = ' class="raised"' if number == raised else ""
        lines.append(f'<span id="line-{number}"{mark}>{number:4d}  {_e(line)}</span>')
    return "<pre>" + "\n".join(lines) + "</pre>"


FILM_PHASES = (("demonstration", "Demonstration (source)"), ("execution", "Program (target)"))


def _films(files: dict[str, Path]) -> str:
    """Each film camera's demonstration and execution videos side by side, one row per camera."""
    cameras = sorted(
        {n.split("_", 1)[1] for n in files if n.endswith(tuple(f"_{c}" for c in FILM_CAMERAS))},
        key=FILM_CAMERAS.index,
    )
    cells = []
    for camera in cameras:
        for phase, title in FILM_PHASES:
            name = f"{phase}_{camera}"
            if name in files:
                cells.append(
                    f"<figure><video controls muted preload='metadata' src='{_e(files[name].name)}'></video>"
                    f"<figcaption>{_e(title)}, {_e(camera)} camera</figcaption></figure>"
                )
            else:
                cells.append(f"<figure><p class='why'>no {_e(phase)} film</p></figure>")
    return f"<h2>Films</h2><div class='films'>{''.join(cells)}</div>" if cameras else ""


def _keyframes(run: EpisodeRun, files: dict[str, Path]) -> str:
    """Every recorded keyframe: its still when filmed, the call that led to it and the operator learned."""
    demo = run.demonstration
    if demo is None:
        return ""
    spec = run.specification
    learned: dict[int, str] = {}
    if spec is not None and len(spec.demonstrated_keyframes) == len(spec.demonstrated):
        learned = {k: op.name for k, op in zip(spec.demonstrated_keyframes, spec.demonstrated, strict=True)}
    figures = []
    for keyframe in demo.keyframes:
        still = files.get(f"demonstration_keyframe_{keyframe.index:02d}")
        image = f"<img src='{_e(still.name)}' alt='keyframe {keyframe.index}'>" if still is not None else ""
        operator = learned.get(keyframe.index)
        if keyframe.index == 0:
            label = "the start"
        elif operator is not None:
            label = f"learned <b>{_e(operator)}</b>"
        else:
            label = "<span class='why'>no change of state: merged into the next step</span>"
        figures.append(
            f"<figure id='keyframe-{keyframe.index}'>{image}<figcaption>{keyframe.index}. "
            f"<code title='{_e(keyframe.action)}'>{_e(_short(keyframe.action))}</code><br>{label}</figcaption></figure>"
        )
    return f"<h2>Demonstration keyframes</h2><div class='keyframes'>{''.join(figures)}</div>"


def _calls(calls: Sequence[Any]) -> str:
    """Each VLM call, folded: its stage, cost and verdict, then the prompt and the answer."""
    items = []
    for number, call in enumerate(calls, start=1):
        verdict = f"refused: {call.problem}" if call.problem else "used"
        cached = ", from the cache" if call.cached else ""
        items.append(
            f"<details><summary>{number}. {_e(call.stage)} (try {call.attempt + 1}): {call.input_tokens} in, "
            f"{call.output_tokens} out, {call.seconds:.1f} s{cached}; {_e(verdict)}</summary>"
            f"<p>prompt</p><pre>{_e(call.prompt)}</pre><p>answer</p><pre>{_e(call.answer)}</pre></details>"
        )
    return "".join(items)


def episode_page(run: EpisodeRun, files: dict[str, Path]) -> str:
    """The page's HTML; `files` are the episode's files, written beside the page."""
    result = run.result
    if result is None:
        raise BenchError("an episode page needs a finished episode")
    job = run.job
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{_e(job.config_name)} episode {job.episode_id} seed {job.seed}</title>",
        f"<style>{STYLE}</style></head><body>",
        f"<h1>{_e(job.config_name)} · episode {job.episode_id} · seed {job.seed} · {_e(job.method)} "
        f"({_e(job.reasoner)})</h1>",
    ]
    instruction = run.demonstration.instruction if run.demonstration is not None else ""
    parts.append(f"<p>{_e(instruction)}</p>")
    rows = "".join(
        f"<tr class='{_e(s.outcome)}'><td>{_e(s.task)}</td><td>{_e(s.outcome)}</td></tr>" for s in result.subtasks
    )
    verdict = "success" if result.success else "failure"
    parts.append(f"<p><b>{verdict}</b>: GC {result.goal_condition:.2f}</p><table>{rows}</table>")
    for error in result.errors:
        parts.append(f"<p class='fail'>{_e(error.stage)}: {_e(error.kind)}: {_e(error.message)}</p>")
    parts.append(_films(files))
    views = [name for name in files if name.startswith(("before_", "after_")) and not name.endswith("_tagged")]
    stills = {"execution_keyframe_00": "before_overview", "execution_keyframe_01": "after_overview"}
    captions = {n: n for n in views} | {n: label for n, label in stills.items() if n in files}
    if captions:
        images = "".join(
            f"<figure><img src='{_e(files[n].name)}' alt='{_e(c)}'><figcaption>{_e(c)}</figcaption></figure>"
            for n, c in sorted(captions.items(), key=lambda item: (not item[1].startswith("before_"), item[1]))
        )
        parts.append(f"<h2>Views</h2><div class='views'>{images}</div>")
    parts.append(_keyframes(run, files))
    spec = run.specification
    if spec is not None and not spec.demonstrated:  # a baseline without a world model: its plan as it wrote it
        parts.append(
            f"<h2>Task specification ({_e(spec.method or 'method')})</h2><p>budget {spec.budget_used}/{spec.budget}; "
            f"{'converged' if spec.converged else 'did not converge'}</p>"
        )
        parts.append(_operators(spec.procedure))
        parts.extend(f"<p class='why'>{_e(step.verdict)}</p>" for step in spec.trace)
    elif spec is not None:
        parts.append("<h2>Demonstrated operators (the world model)</h2>")
        parts.append(_operators(spec.demonstrated))
        for repair in spec.model_repairs:
            parts.append(f"<p class='why'>world model mended: {_e(repair)}</p>")
        parts.append(
            f"<h2>Adapted procedure</h2><p>budget {spec.budget_used}/{spec.budget}; "
            f"{'converged' if spec.converged else 'did not converge'}</p>"
        )
        changes = procedure_changes([op.name for op in spec.demonstrated], [op.name for op in spec.procedure])
        diff_rows = []
        for change in changes:
            causes = "; ".join(_causes(change.name, change.kind, spec.trace)) if change.kind != "kept" else ""
            diff_rows.append(
                f"<tr class='{change.kind}'><td>{change.kind}</td><td class='name'>{_e(change.name)}</td>"
                f"<td class='why'>{_e(causes)}</td></tr>"
            )
        parts.append(
            "<table id='diff'><tr><th>change</th><th>action</th><th>violated preconditions that caused it</th></tr>"
            + "".join(diff_rows)
            + "</table>"
        )
    usage = result.reasoner_usage
    if usage:
        rows = "".join(
            f"<tr><td>{_e(stage)}</td><td>{u.calls}</td><td>{u.input_tokens}</td><td>{u.output_tokens}</td>"
            f"<td>{u.seconds:.2f}</td><td>{u.reasks}</td></tr>"
            for stage, u in usage.items()
            if u.calls
        )
        parts.append(
            "<h2>Reasoner calls</h2><table><tr><th>stage</th><th>calls</th><th>input tokens</th>"
            f"<th>output tokens</th><th>seconds</th><th>re-asks</th></tr>{rows}</table>"
        )
    parts.append(_calls(run.calls))
    if run.program is not None:
        raised = run.outcome.line if run.outcome is not None and not run.outcome.ok else 0
        parts.append("<h2>Program</h2>")
        if run.outcome is not None:
            where = f" at <a href='#line-{raised}'>line {raised}</a>" if raised else ""
            parts.append(f"<p>{_e(run.outcome.status)}{where}: {_e(run.outcome.message)}</p>")
        parts.append(_program(run.program.source, raised))
    timings = "".join(f"<tr><td>{_e(k)}</td><td>{v:.2f} s</td></tr>" for k, v in result.timings.items())
    parts.append(f"<h2>Time</h2><table>{timings}</table>")
    links = "".join(f"<li><a href='{_e(p.name)}'>{_e(p.name)}</a></li>" for n, p in files.items() if n != "page")
    parts.append(f"<h2>Files</h2><ul>{links}</ul></body></html>")
    return "\n".join(parts) + "\n"
