"""A corpus of bad command lines, each run as a real subprocess (#12).

Every one must end before any work with a non-zero exit, no traceback, and a message that
names what was wrong. The cases are the tester's findings and their relatives: unreadable,
non-UTF-8, huge, deeply nested, empty and out-of-range inputs, folders that are files or
cannot be written, selections that select nothing, and names that name nothing.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EPISODE = {
    "episode_id": 0,
    "source_subtasks": [{"task": "pick_place", "variant": 0, "obst_level": 0, "multi_level": 0}],
    "target_subtasks": [{"task": "pick_place", "variant": 0, "obst_level": 1, "multi_level": 0}],
    "ee_type": "gripper",
}


def _files(folder: Path) -> dict[str, Path]:
    """Bad (and one good) config files, and paths that are no use as folders."""
    folder.mkdir(parents=True, exist_ok=True)
    texts: dict[str, bytes] = {
        "good": json.dumps([EPISODE]).encode(),
        "empty_list": b"[]",
        "empty_file": b"",
        "object": b'{"episode_id": 0}',
        "number": b"7",
        "null": b"null",
        "string": b'"obst_low"',
        "latin1": "[{\"episode_id\": 0, \"note\": \"caf\xe9\"}]".encode("latin-1"),
        "bom_utf16": "[]".encode("utf-16"),
        "binary": bytes(range(256)),
        "deep": b"[" * 100_000 + b"]" * 100_000,
        "deep_objects": b'{"a":' * 50_000 + b"1" + b"}" * 50_000,
        "huge_int": json.dumps([EPISODE]).replace('"episode_id": 0', '"episode_id": ' + "9" * 5000).encode(),
        "truncated": json.dumps([EPISODE]).encode()[:-7],
        "trailing_comma": b"[1,]",
        "nan_variant": json.dumps([EPISODE]).replace('"variant": 0', '"variant": NaN', 1).encode(),
        "negative_variant": json.dumps([EPISODE]).replace('"variant": 0', '"variant": -3', 1).encode(),
        "float_id": json.dumps([EPISODE]).replace('"episode_id": 0', '"episode_id": 0.5').encode(),
        "bool_id": json.dumps([EPISODE]).replace('"episode_id": 0', '"episode_id": true').encode(),
        "string_id": json.dumps([EPISODE]).replace('"episode_id": 0', '"episode_id": "zero"').encode(),
        "unknown_task": json.dumps([EPISODE]).replace('"pick_place"', '"juggle"', 1).encode(),
        "no_subtasks": json.dumps([{**EPISODE, "target_subtasks": []}]).encode(),
        "bad_ee": json.dumps([{**EPISODE, "ee_type": "tentacle"}]).encode(),
        "obst_level_9": json.dumps([EPISODE]).replace('"obst_level": 1', '"obst_level": 9').encode(),
        "duplicate_ids": json.dumps([EPISODE, EPISODE]).encode(),
        "list_of_lists": b"[[1, 2], [3]]",
        "extra_field": json.dumps([{**EPISODE, "surprise": 1}]).encode(),
    }
    paths = {name: folder / f"{name}.json" for name in texts}
    for name, data in texts.items():
        paths[name].write_bytes(data)
    paths["a_file"] = folder / "plain_file"
    paths["a_file"].write_text("not a folder")
    paths["a_dir_config"] = folder / "a_folder.json"
    paths["a_dir_config"].mkdir(exist_ok=True)
    paths["empty_dir"] = folder / "no_configs"
    paths["empty_dir"].mkdir(exist_ok=True)
    return paths


def _cases(f: dict[str, Path], tmp: Path) -> list[tuple[str, list[str]]]:
    cases: list[tuple[str, list[str]]] = []

    def add(*args: str) -> None:
        cases.append((" ".join(a if len(a) < 40 else "..." + a[-30:] for a in args), list(args)))

    good = str(f["good"])
    for name in (k for k in f if k not in ("good", "a_file", "empty_dir")):
        add("run", "--config", str(f[name]), "--out", str(tmp / "o"))
        add("bench", "--configs", str(f[name]), "--out", str(tmp / f"b_{name}"))
    for value in ("-1", "-99999999999", "4294967296", "abc", "1.5", ""):
        add("run", "--config", good, "--seed", value, "--out", str(tmp / "o"))
        add("bench", "--configs", good, "--seeds", value, "--out", str(tmp / "s"))
        add("render", good, "--seed", value, "--out", str(tmp / "r"))
        add("grid", "--seed", value, "--out", str(tmp / "g"))
    for value in ("0,-1", ",", "0,,x", "1e3"):
        add("bench", "--configs", good, "--seeds", value, "--out", str(tmp / "s2"))
    for value in ("999", "-1", "1,2,3", "x"):
        add("bench", "--configs", good, "--episodes", value, "--out", str(tmp / "e"))
    for value in ("0", "-5", "nan", "inf", "-inf", "x"):
        add("bench", "--configs", good, "--episode-timeout", value, "--out", str(tmp / "t"))
    for value in ("0", "-1", "nan", "soon"):
        add("bench", "--configs", good, "--time-limit", value, "--out", str(tmp / "tl"))
        add("run", "--config", good, "--time-limit", value, "--out", str(tmp / "o"))
    for value in ("shuffle=0.1", "drop", "drop=2", "noise=-1", "", "drop=0.1x"):
        add("bench", "--configs", good, "--perturb", value, "--out", str(tmp / "p"))
        add("run", "--config", good, "--perturb", value, "--out", str(tmp / "o"))
    for value in ("0/3", "4/3", "1/0", "3", "a/b", ""):
        add("bench", "--configs", good, "--shard", value, "--out", str(tmp / "sh"))
    for value in ("on", "always", ""):
        add("bench", "--configs", good, "--video", value, "--out", str(tmp / "v"))
    for option in ("--method", "--reasoner", "--category"):
        for value in ("bogus", "", "NESYCR"):
            add("run", "--config", good, option, value, "--out", str(tmp / "o"))
            add("bench", "--configs", good, option, value, "--out", str(tmp / "m"))
    for folder in (str(f["a_file"]), "/proc/no/such/place", "/dev/null/x"):
        add("run", "--config", good, "--out", folder)
        add("run", "--config", good, "--demo-dir", folder, "--out", str(tmp / "o"))
        add("bench", "--configs", good, "--out", folder)
        add("bench", "--configs", good, "--demo-dir", folder, "--out", str(tmp / "d"))
        add("render", good, "--out", folder)
        add("collect", good, "--out", folder)
        add("grid", "--out", folder)
    add("bench", "--out", str(tmp / "n"))
    add("bench", "--configs", str(f["empty_dir"]), "--out", str(tmp / "n"))
    add("bench", "--configs", str(tmp / "missing.json"), "--out", str(tmp / "n"))
    add("run", "--config", str(tmp / "missing.json"), "--out", str(tmp / "o"))
    add("run", "--config", good, "--episode", "5", "--out", str(tmp / "o"))
    add("run", "--episode", "3", "--out", str(tmp / "o"))
    add("render", good, "--episode", "5", "--out", str(tmp / "r"))
    add("render", good, "--side", "sideways", "--out", str(tmp / "r"))
    add("collect", good, "--side", "sideways", "--out", str(tmp / "c"))
    add("grid", "--variants", "9-3", "--out", str(tmp / "g2"))
    add("grid", "--variants", "many", "--out", str(tmp / "g3"))
    add("report", str(tmp / "no_run"), "--out", str(tmp / "rep"))
    add("report", str(f["a_file"]), "--out", str(tmp / "rep"))
    add("juggle")
    add("run", "--juggle")
    return cases


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[str, subprocess.CompletedProcess[str]]]:
    tmp = tmp_path_factory.mktemp("bad_inputs")
    cases = _cases(_files(tmp / "files"), tmp / "work")
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1", "TERM": "dumb"}

    def run(case: tuple[str, list[str]]) -> tuple[str, subprocess.CompletedProcess[str]]:
        command = [str(Path(sys.executable).parent / "nesycr"), *case[1]]
        return case[0], subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)

    with ThreadPoolExecutor(max_workers=4) as pool:
        return list(pool.map(run, cases))


def test_the_corpus_has_at_least_a_hundred_cases(outcomes: list[tuple[str, subprocess.CompletedProcess[str]]]) -> None:
    assert len(outcomes) >= 100


def test_every_bad_input_exits_non_zero_with_a_line_and_no_traceback(
    outcomes: list[tuple[str, subprocess.CompletedProcess[str]]],
) -> None:
    bad = []
    for name, done in outcomes:
        text = done.stdout + done.stderr
        if done.returncode == 0 or "Traceback" in text or not text.strip():
            bad.append(f"{name}: exit {done.returncode}\n{text[-600:]}")
    assert not bad, "\n\n".join(bad)


@pytest.mark.parametrize("command", ["run", "bench"])
def test_the_llm_reasoner_without_a_key_is_refused_before_any_work(tmp_path: Path, command: str) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENAI_API_KEY", "OPENAI_BASE_URL", "NESYCR_LLM_BASE_URL")}
    out = tmp_path / "out"
    args = ["--reasoner", "llm", "--out", str(out)]
    if command == "bench":
        args += ["--configs", str(ROOT / ".." / "shared" / "benchmark" / "official-configs" / "obst_low.json")]
    done = subprocess.run(
        [str(Path(sys.executable).parent / "nesycr"), command, *args], env=env, capture_output=True, text=True
    )
    assert done.returncode != 0 and "no API key" in done.stdout + done.stderr
    assert "Traceback" not in done.stdout + done.stderr
    assert not list(out.rglob("manifest.json")), "no demonstration was recorded"
