"""The episode page: every link resolves, the diff is the adaptation's, the raising line is named, nothing is remote."""

from __future__ import annotations

import dataclasses
import json
from html.parser import HTMLParser
from pathlib import Path

from nesycr.bench.episode import EpisodeRun, write_artifacts
from nesycr.bench.page import procedure_changes
from nesycr.embodiment import Embodiment
from nesycr.methods.specification import TaskSpecification
from nesycr.methods.synthesis import Program
from nesycr.policy.outcome import PolicyOutcome, PolicyStatus
from nesycr.reasoning.llm.reasoner import CallRecord
from nesycr.symbolic.operators import Operator
from tests.bench.test_stages import JOB, demonstration


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.rows: list[list[str]] = []
        self._table: str | None = None
        self._cell: list[str] | None = None
        self.raised: list[str] = []
        self._in_raised = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        for key in ("src", "href"):
            if values.get(key):
                self.links.append(str(values[key]))
        if tag == "table":
            self._table = values.get("id")
        if tag == "tr" and self._table == "diff":
            self.rows.append([])
        if tag == "td" and self._table == "diff":
            self._cell = []
        if tag == "span" and values.get("class") == "raised":
            self._in_raised = True

    def handle_endtag(self, tag: str) -> None:
        if tag == "td" and self._cell is not None:
            self.rows[-1].append("".join(self._cell))
            self._cell = None
        if tag == "table":
            self._table = None
        if tag == "span":
            self._in_raised = False

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)
        if self._in_raised:
            self.raised.append(data)


def check_episode_links(folder: Path) -> _Page:
    """Every link of the page is a file beside it (or an anchor in it): nothing loads from outside."""
    page = _Page()
    page.feed((folder / "index.html").read_text(encoding="utf-8"))
    for link in page.links:
        assert "://" not in link and not link.startswith("//"), f"the page loads {link} from outside"
        if not link.startswith("#"):
            assert (folder / link).is_file(), f"the page links {link}, which is not there"
    return page


def check_episode_page(folder: Path) -> _Page:
    """What every page must satisfy, for a folder `nesycr run` wrote."""
    page = check_episode_links(folder)
    spec = json.loads((folder / "specification.json").read_text())
    demonstrated = [op["name"] for op in spec["demonstrated"]]
    adapted = [op["name"] for op in spec["procedure"]]
    shown = [(row[0], row[1]) for row in page.rows if row]
    expected = [(c.kind, c.name) for c in procedure_changes(demonstrated, adapted)]
    assert shown == expected
    return page


def test_the_diff_marks_exactly_what_was_inserted_deleted_and_rewritten() -> None:
    changes = procedure_changes(["A", "B", "C", "D"], ["A", "X", "C", "E", "D", "F"])
    assert [(c.kind, c.name) for c in changes] == [
        ("kept", "A"),
        ("deleted", "B"),
        ("rewritten", "X"),
        ("kept", "C"),
        ("inserted", "E"),
        ("kept", "D"),
        ("inserted", "F"),
    ]
    assert [c.kind for c in procedure_changes(["A"], [])] == ["deleted"]


def test_the_page_names_the_line_that_raised_and_escapes_what_it_shows(tmp_path: Path) -> None:
    run = EpisodeRun(JOB)
    run.specification = TaskSpecification("put <b>it</b> away", ("floor",), Embodiment.SUCTION, ())
    source = "x = 1\ny = 2\nget_obj_pos('<nope>')\n"
    run.program = Program(source, Embodiment.SUCTION, "offline", (), source)
    run.outcome = PolicyOutcome(PolicyStatus.ERROR, "line 3: UnknownObjectError: '<nope>' is not an object", line=3)
    run.result = JOB.result(errors=(), timings={"total": 1.0})
    files = write_artifacts(run, tmp_path)
    page = check_episode_page(tmp_path)
    text = files["page"].read_text()
    assert "".join(page.raised).split() == ["3", "get_obj_pos('<nope>')"], page.raised
    assert "<a href='#line-3'>line 3</a>" in text
    assert "<b>it</b>" not in text


def test_each_keyframe_shows_the_operator_learned_there_and_a_merged_one_says_so(tmp_path: Path) -> None:
    demo = demonstration()
    first = demo.keyframes[0]
    keyframes = tuple(dataclasses.replace(first, index=i, action=f"call_{i}()") for i in range(4))
    run = EpisodeRun(JOB)
    run.demonstration = dataclasses.replace(demo, keyframes=keyframes)
    ops = (Operator("GraspRedCube", (), ()), Operator("PlaceRedCube", (), ()))
    run.specification = TaskSpecification(
        "i", ("floor",), Embodiment.SUCTION, ops, demonstrated=ops, demonstrated_keyframes=(1, 3)
    )
    run.result = JOB.result(errors=(), timings={"total": 1.0})
    write_artifacts(run, tmp_path)
    text = (tmp_path / "index.html").read_text()
    captions = [part.split("</figcaption>")[0] for part in text.split("<figure id='keyframe-")[1:]]
    assert len(captions) == 4
    assert "the start" in captions[0]
    assert "GraspRedCube" in captions[1] and "call_1()" in captions[1]
    assert "merged into the next step" in captions[2]
    assert "PlaceRedCube" in captions[3]


def test_the_vlm_calls_are_shown_with_their_prompts_and_answers_and_kept_beside_the_page(tmp_path: Path) -> None:
    run = EpisodeRun(JOB)
    run.calls = (
        CallRecord("label_transition", 0, 120, 30, 1.5, False, 0, "no operator named", "[user]\nlabel <this>", "bad"),
        CallRecord("label_transition", 1, 140, 25, 1.2, True, 0, "", "[user]\nagain", "(:action Grasp)"),
    )
    run.result = JOB.result(errors=(), timings={"total": 1.0})
    files = write_artifacts(run, tmp_path)
    text = files["page"].read_text()
    assert text.count("<details>") == 2
    assert "label &lt;this&gt;" in text and "(:action Grasp)" in text
    assert "refused: no operator named" in text and "from the cache" in text
    lines = [json.loads(line) for line in files["calls"].read_text().splitlines()]
    assert [line["attempt"] for line in lines] == [0, 1] and lines[0]["prompt"] == "[user]\nlabel <this>"
    check_episode_links(tmp_path)


def test_a_baseline_s_plan_in_words_is_shown_as_its_steps_and_survives_the_json_form(tmp_path: Path) -> None:
    from nesycr.methods.baselines.common import step_operators

    steps = ("Move the blue cube off the red cube.", "Grasp the red cube.")
    run = EpisodeRun(JOB)
    run.specification = TaskSpecification(
        "put the cubes away", ("floor", "red_cube"), Embodiment.GRIPPER, step_operators(steps), method="critic_v"
    )
    run.result = JOB.result(errors=(), timings={"total": 1.0})
    files = write_artifacts(run, tmp_path)
    check_episode_links(tmp_path)
    text = files["page"].read_text()
    assert "Task specification (critic_v)" in text and all(step in text for step in steps)
    assert "Adapted procedure" not in text, "no world model, so no diff against one"
    again = TaskSpecification.from_json(files["specification"].read_text())
    assert [op.description for op in again.procedure] == list(steps)
