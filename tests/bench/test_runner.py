import ctypes
import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from nesycr.bench.jobs import EpisodeJob
from nesycr.bench.report import load_run, write_report
from nesycr.bench.results import ResultLog, read_results
from nesycr.bench.runner import die_with_parent, run_bench
from nesycr.errors import BenchError
from nesycr.vocabulary import Cell

ROOT = Path(__file__).resolve().parents[2]
FAKE = "tests.bench.fake_episode:fake_episode"


def make_jobs(n: int, config: str = "comb_low") -> list[EpisodeJob]:
    subtasks = [{"task": "pick_place", "variant": 0, "obst_level": 0, "multi_level": 0},
                {"task": "sweep", "variant": 1, "obst_level": 1, "multi_level": 0}]
    return [
        EpisodeJob(config_name=config, cell=Cell.parse(config), seed=s,
                   episode={"episode_id": i, "source_subtasks": subtasks, "target_subtasks": subtasks})
        for i in range(n) for s in (0, 1)
    ]


@pytest.fixture(autouse=True)
def _importable(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))


def lines(run: Path) -> list[str]:
    return sorted(json.dumps(json.loads(x), sort_keys=True) for x in (run / "results.jsonl").read_text().splitlines())


def test_sigkill_then_resume_gives_the_same_lines(tmp_path):
    jobs = make_jobs(12)
    reference = tmp_path / "reference"
    run_bench(jobs, reference, workers=2, function=FAKE, show_progress=False)

    killed = tmp_path / "killed"
    script = (
        f"import sys; sys.path.insert(0, {str(ROOT)!r})\n"
        "from tests.bench.test_runner import make_jobs\n"
        "from nesycr.bench.runner import run_bench\n"
        "from pathlib import Path\n"
        f"run_bench(make_jobs(12), Path({str(killed)!r}), workers=2, function={FAKE!r}, show_progress=False)\n"
    )
    env = dict(os.environ, FAKE_EPISODE_SECONDS="0.3")
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True)
    results = killed / "results.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if results.exists() and len(results.read_text().splitlines()) >= 5:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = len(results.read_text().splitlines())
    assert 5 <= partial < len(jobs), "the run must be killed part-way for this test to mean anything"

    run_bench(jobs, killed, workers=2, resume=True, function=FAKE, show_progress=False)
    assert lines(killed) == lines(reference)
    assert len(lines(killed)) == len(jobs)


def test_torn_last_line_is_cut_on_resume(tmp_path):
    jobs = make_jobs(3)
    run = tmp_path / "run"
    run_bench(jobs[:2], run, workers=0, function=FAKE, show_progress=False)
    with (run / "results.jsonl").open("a") as fh:
        fh.write('{"config": "comb_lo')
    assert len(read_results(run / "results.jsonl")[0]) == 2
    log = ResultLog(run / "results.jsonl")
    assert len(log.results) == 2
    assert (run / "results.jsonl").read_text().endswith("\n")


def test_resume_refuses_other_jobs_and_fresh_run_refuses_existing(tmp_path):
    run = tmp_path / "run"
    run_bench(make_jobs(2), run, workers=0, function=FAKE, show_progress=False)
    with pytest.raises(BenchError, match="--resume"):
        run_bench(make_jobs(2), run, workers=0, function=FAKE, show_progress=False)
    with pytest.raises(BenchError, match="other episodes"):
        run_bench(make_jobs(3), run, workers=0, resume=True, function=FAKE, show_progress=False)


def test_crashes_and_dead_workers_are_recorded_failures(tmp_path):
    jobs = make_jobs(4)
    run = tmp_path / "run"
    results = run_bench(jobs, run, workers=2, function="tests.bench.fake_episode:exploding_episode",
                        show_progress=False)
    assert sorted(r.key for r in results) == sorted(j.key for j in jobs)
    by_id = {}
    for r in results:
        by_id.setdefault(r.episode_id, []).append(r)
    assert all(r.errors and r.errors[0].kind == "RuntimeError" for r in by_id[1])
    assert all(r.errors and r.errors[0].kind == "WorkerDied" for r in by_id[2])
    assert all(not r.errors for r in by_id[0] + by_id[3])
    assert all(not r.success and r.n_subtasks == 2 for r in by_id[1] + by_id[2])


def test_report_writes_tables_and_plots(tmp_path):
    run = tmp_path / "nesycr"
    run_bench(make_jobs(3, "obst_low") , run, workers=0, function=FAKE, show_progress=False)
    other = tmp_path / "control"
    run_bench(make_jobs(3, "obst_low"), other, workers=0, function=FAKE, show_progress=False)
    files = write_report([load_run(run), load_run(other)], tmp_path / "report")
    md = files["markdown"].read_text()
    assert "Obstruction & Affordance" in md and "| nesycr |" in md and "| control |" in md
    assert files["success_plot"].stat().st_size > 5000
    assert "PD_reference" in files["csv"].read_text()


@pytest.mark.parametrize("workers", [0, 1])
def test_a_hung_episode_is_stopped_and_recorded(tmp_path, workers):
    jobs = make_jobs(2)
    results = run_bench(jobs, tmp_path / "run", workers=workers, function="tests.bench.fake_episode:hanging_episode",
                        episode_timeout=0.5, show_progress=False)
    assert sorted(r.key for r in results) == sorted(j.key for j in jobs)
    hung = [r for r in results if r.episode_id == 0]
    assert len(hung) == 2 and all(r.errors[0].kind == "EpisodeTimeout" for r in hung)
    assert all(not r.errors for r in results if r.episode_id == 1)


def _death_signal():
    libc = ctypes.CDLL(None, use_errno=True)
    value = ctypes.c_int(0)
    libc.prctl(2, ctypes.byref(value), 0, 0, 0)  # PR_GET_PDEATHSIG
    return value.value


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the parent-death signal is Linux's prctl")
def test_pool_workers_are_killed_by_the_kernel_when_the_run_dies():
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(1, mp_context=context, initializer=die_with_parent, initargs=(os.getpid(),)) as pool:
        assert pool.submit(_death_signal).result() == signal.SIGKILL
    with ProcessPoolExecutor(1, mp_context=context) as plain:
        assert plain.submit(_death_signal).result() == 0


def test_a_second_writer_on_a_run_folder_is_refused_at_once_naming_the_holder(tmp_path):
    from nesycr.bench.runner import run_lock

    run = tmp_path / "run"
    with run_lock(run):
        for resume in (False, True):
            with pytest.raises(BenchError, match=r"in use by nesycr bench \(pid \d+ on "):
                run_bench(make_jobs(1), run, workers=0, resume=resume, function=FAKE, show_progress=False)
    assert not (run / "results.jsonl").exists()
    run_bench(make_jobs(1), run, workers=0, function=FAKE, show_progress=False)
    assert len(lines(run)) == 2, "once the holder is gone the folder is free"


def test_two_concurrent_resumes_never_double_an_episode(tmp_path):
    run = tmp_path / "run"
    run_bench(make_jobs(4), run, workers=0, function=FAKE, show_progress=False)
    results = run / "results.jsonl"
    results.write_text("".join(results.read_text().splitlines(keepends=True)[:2]))
    script = (
        "from pathlib import Path\n"
        "from tests.bench.test_runner import make_jobs, FAKE\n"
        "from nesycr.bench.runner import run_bench\n"
        "from nesycr.errors import BenchError\n"
        "try:\n"
        f"    run_bench(make_jobs(4), Path({str(run)!r}), workers=0, resume=True, function=FAKE, show_progress=False)\n"
        "except BenchError as exc:\n"
        "    print('refused:', exc)\n"
    )
    env = {**os.environ, "FAKE_EPISODE_SECONDS": "0.3"}
    procs = [subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    outputs = [p.communicate(timeout=120)[0] for p in procs]
    assert sum("refused:" in o for o in outputs) == 1, outputs
    assert len(lines(run)) == 8, "4 episodes x 2 seeds, each once"


def test_a_torn_or_odd_run_json_is_a_clear_error_on_resume(tmp_path):
    run = tmp_path / "run"
    run_bench(make_jobs(1), run, workers=0, function=FAKE, show_progress=False)
    (run / "run.json").write_text('{"function": ')
    with pytest.raises(BenchError, match=r"run\.json cannot be read"):
        run_bench(make_jobs(1), run, workers=0, resume=True, function=FAKE, show_progress=False)
    (run / "run.json").unlink()
    (run / "run.json").mkdir()
    with pytest.raises(BenchError, match=r"run\.json cannot be read"):
        run_bench(make_jobs(1), run, workers=0, resume=True, function=FAKE, show_progress=False)


def _session_members(sid: int) -> list[str]:
    members = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if os.getsid(int(entry.name)) == sid:
                    members.append((entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()[:120])
            except (ProcessLookupError, PermissionError, FileNotFoundError):
                continue
    return members


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc; the parent-death signal is Linux's")
def test_no_process_of_a_run_outlives_a_sigkill_of_its_parent(tmp_path):
    run = tmp_path / "run"
    script = (
        "from pathlib import Path\n"
        "from tests.bench.test_runner import make_jobs, FAKE\n"
        "from nesycr.bench.runner import run_bench\n"
        f"run_bench(make_jobs(20), Path({str(run)!r}), workers=2, function=FAKE, show_progress=False)\n"
    )
    env = {**os.environ, "FAKE_EPISODE_SECONDS": "0.5"}
    parent = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, env=env, start_new_session=True)
    deadline = time.monotonic() + 60
    while not (run / "results.jsonl").exists() or not (run / "results.jsonl").read_text():
        assert time.monotonic() < deadline, "the run never wrote a line"
        time.sleep(0.1)
    assert len(_session_members(parent.pid)) >= 3, "the premise: the parent, its workers and the resource tracker"
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 20
    while _session_members(parent.pid) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _session_members(parent.pid), _session_members(parent.pid)


@pytest.mark.parametrize("workers", [0, 2])
def test_a_run_stops_starting_episodes_at_its_time_limit_and_resume_finishes_it(tmp_path, monkeypatch, workers):
    monkeypatch.setenv("FAKE_EPISODE_SECONDS", "0.3")
    run = tmp_path / "run"
    jobs = make_jobs(10)
    with pytest.raises(BenchError, match=r"time limit of 1 s was reached: \d+ of 20 episodes are done"):
        run_bench(jobs, run, workers=workers, function=FAKE, show_progress=False, time_limit_s=1.0)
    done = len(lines(run))
    assert 1 <= done < 20
    run_bench(jobs, run, workers=workers, resume=True, function=FAKE, show_progress=False)
    assert len(lines(run)) == 20
