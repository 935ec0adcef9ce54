"""The report page: the tables and plots, every failure once under its class, linked to its episode page."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path

from nesycr.bench.plan import episode_page_folder
from nesycr.bench.report import load_run, write_report
from nesycr.bench.report_page import JUDGED, failure_class
from nesycr.bench.results import ErrorRecord, SubtaskResult
from tests.bench.test_stages import JOB


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.links += [str(v) for k, v in attrs if k in ("src", "href") and v]


def _result(episode: int, ok: bool, errors: tuple[ErrorRecord, ...] = ()) -> dict[str, object]:
    job = JOB.model_copy(update={"episode": JOB.episode.model_copy(update={"episode_id": episode})})
    outcome = "full_success" if ok else "fail"
    subtasks = tuple(SubtaskResult(task=s.task, outcome=outcome) for s in job.episode.target_subtasks)
    return job.result(subtasks=subtasks, errors=errors, timings={"total": 1.0}).model_dump(mode="json")


def test_failures_are_grouped_by_class_and_each_links_the_page_the_bench_kept(tmp_path: Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    refused = ErrorRecord(stage="synthesis", kind="OperatorRefused", message="operator <X> has no primitive")
    crashed = ErrorRecord(stage="policy", kind="error", message="line 4: MotionError: out of reach")
    lines = [
        _result(0, True),
        _result(1, False, (refused,)),
        _result(2, False, (refused,)),
        _result(3, False, (crashed,)),
        _result(4, False),
    ]
    (run / "results.jsonl").write_text("".join(json.dumps(line) + "\n" for line in lines))
    for episode in (1, 3):  # pages for two of the failures; the others predate pages
        folder = episode_page_folder(run / "episodes", JOB.config_name, episode, JOB.seed, JOB.method)
        folder.mkdir(parents=True)
        (folder / "index.html").write_text("<html></html>")

    out = tmp_path / "report"
    files = write_report([load_run(run)], out, page=True)
    text = files["page"].read_text()
    parser = _Links()
    parser.feed(text)
    for link in parser.links:
        assert "://" not in link
        assert (out / link).is_file(), link
    pages = [link for link in parser.links if link.endswith("index.html")]
    assert len(pages) == 2 and all("episodes" in link for link in pages)
    failures = text.split("Failures by class")[1]
    assert "4 of 5 episodes failed" in failures
    assert "<b>synthesis: OperatorRefused</b> (2)" in failures
    assert "<b>policy: error</b> (1)" in failures and f"<b>{JUDGED}</b> (1)" in failures
    assert failures.index("synthesis: OperatorRefused") < failures.index("policy: error")  # largest class first
    assert "operator &lt;X&gt; has no primitive" in failures


def test_the_class_of_a_failure_is_its_first_errors_stage_and_kind() -> None:
    from nesycr.bench.results import EpisodeResult

    first = ErrorRecord(stage="demonstration", kind="ExpertFailed", message="m")
    later = ErrorRecord(stage="policy", kind="error", message="m")
    both = EpisodeResult.model_validate(_result(1, False, (first, later)))
    assert failure_class(both) == "demonstration: ExpertFailed"
    assert failure_class(EpisodeResult.model_validate(_result(1, False))) == JUDGED
