"""Wall time against `--concurrency` for a model-bound run, the shared back-off under 429s, and memory per episode.

A local OpenAI-compatible server (a thread of this script) answers every request after a
fixed delay. Each "episode" is a run of the harness that only asks the model: `CALLS`
questions through the VLM reasoner's real stage path (`LLMReasoner.ask`: prompt file,
request, parsing), one after another, as an episode's stages do. So the run is bound by the
model's latency alone, and the ideal wall time is calls x delay / concurrency. Then the same
run with the server answering 429 (Retry-After 1 s) to one request in 20: the script counts
the requests that arrived while a Retry-After was running, which the shared back-off should
keep at the ones already on their way. Last, the resident memory one open benchmark scene
adds to a process (what an episode waiting on the model holds). Usage:

    .venv/bin/python benchmarks/concurrency.py [--delay 0.25] [--episodes 64]

Prints one table row per concurrency, then the 429 run, then the memory per scene.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

CALLS = 8
"""Questions per episode."""
HERE = Path(__file__).resolve().parent


def chat_episode(job):  # type: ignore[no-untyped-def]
    """An episode that only asks the model `CALLS` questions (runs in the harness's workers)."""
    from nesycr.methods.baselines.reading import single_fenced_line
    from nesycr.reasoning.protocol import Question
    from nesycr.reasoning.registry import make_reasoner

    reasoner = make_reasoner("llm", **job.reasoner_options)
    started = time.perf_counter()
    for i in range(CALLS):
        values = (("instruction", f"task {job.key} #{i}"), ("objects", "a, b"), ("states", "(On a b)"))
        reasoner.ask(Question("describe_domain", values), lambda text: single_fenced_line(text, "description"))
    usage = reasoner.usage()["describe_domain"]
    return job.result(
        subtasks=(),
        timings={"reasoner": time.perf_counter() - started, "total": time.perf_counter() - started},
        reasoner_usage={"describe_domain": usage},
    )


class Server:
    """Answers after `delay`; with `every` > 0, a 429 with Retry-After 1 s to one request in `every`."""

    def __init__(self, delay: float, every: int = 0) -> None:
        self.delay, self.every = delay, every
        self.lock = threading.Lock()
        self.count = 0
        self.arrivals: list[float] = []
        self.holds: list[tuple[float, float]] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:
                return

            def do_POST(self) -> None:
                self.rfile.read(int(self.headers["Content-Length"]))
                now = time.time()
                with outer.lock:
                    outer.count += 1
                    outer.arrivals.append(now)
                    refuse = outer.every and outer.count % outer.every == 0
                    if refuse:
                        outer.holds.append((now, now + 1.0))
                if refuse:
                    body = json.dumps({"error": {"message": "rate limited", "type": "rate_limit"}}).encode()
                    self.send_response(429)
                    self.send_header("Retry-After", "1")
                else:
                    time.sleep(outer.delay)
                    body = json.dumps(
                        {
                            "id": "x",
                            "object": "chat.completion",
                            "created": 0,
                            "model": "bench",
                            "choices": [
                                {
                                    "index": 0,
                                    "message": {"role": "assistant", "content": "```a task```"},
                                    "finish_reason": "stop",
                                }
                            ],
                            "usage": {"prompt_tokens": 100, "completion_tokens": 5, "total_tokens": 105},
                        }
                    ).encode()
                    self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def during_holds(self, after: float) -> int:
        """Requests that arrived while a Retry-After was running, more than `after` seconds into it."""
        return sum(1 for t in self.arrivals if any(start + after < t < end for start, end in self.holds))

    def stop(self) -> None:
        self.httpd.shutdown()


def run(server: Server, episodes: int, concurrency: int, out: Path, workers: int = 2) -> float:
    from nesycr.bench.jobs import EpisodeJob
    from nesycr.bench.runner import run_bench
    from nesycr.vocabulary import Cell

    subtasks = [{"task": "pick_place", "variant": 0, "obst_level": 0, "multi_level": 0}]
    options = {"model": "bench", "base_url": server.url, "output_mode": "text", "max_retries": 4}
    jobs = [
        EpisodeJob(
            config_name="comb_low",
            cell=Cell.parse("comb_low"),
            episode={"episode_id": i, "source_subtasks": subtasks, "target_subtasks": subtasks},
            reasoner="llm",
            reasoner_options=options,
        )
        for i in range(episodes)
    ]
    os.environ["NESYCR_LLM_RATE_FILE"] = str(out / "llm-rate.json")
    started = time.perf_counter()
    results = run_bench(
        jobs, out, workers=workers, concurrency=concurrency, function="concurrency:chat_episode", show_progress=False
    )
    wall = time.perf_counter() - started
    assert len(results) == episodes and not any(r.errors for r in results), [r.errors for r in results if r.errors]
    return wall


def memory_per_scene() -> float:
    """MiB of resident memory one more open target scene adds (its model, data and views)."""
    from nesycr.bench.jobs import EpisodeJob
    from nesycr.env.config import Side, load_config_file
    from nesycr.env.scenario import open_scenario

    configs = HERE.parent / ".." / "shared" / "benchmark" / "official-configs" / "comb_high.json"
    loaded = load_config_file(configs)

    def rss() -> float:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
        raise RuntimeError("no VmRSS in /proc/self/status")

    kept = []
    first = open_scenario(EpisodeJob.of(loaded, loaded.episodes[0]).side(Side.TARGET))
    first.render()
    kept.append(first)
    before = rss()
    for episode in loaded.episodes[1:5]:
        live = open_scenario(EpisodeJob.of(loaded, episode).side(Side.TARGET))
        live.render()
        kept.append(live)
    return (rss() - before) / 4


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--delay", type=float, default=1.0, help="seconds the server takes per answer")
    parser.add_argument("--per-slot", type=int, default=4, help="episodes per unit of concurrency")
    args = parser.parse_args()
    os.environ["PYTHONPATH"] = os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])
    sys.path.insert(0, str(HERE))
    print(f"{args.per_slot} x concurrency episodes of {CALLS} calls each, {args.delay:g} s a call")
    print("| concurrency | worker processes | episodes | wall s | ideal s (calls x delay / concurrency) | ratio |")
    print("|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as scratch:
        for concurrency in (1, 4, 16, 64):
            episodes = args.per_slot * concurrency
            workers = min(2, concurrency)
            server = Server(args.delay)
            wall = run(server, episodes, concurrency, Path(scratch) / f"c{concurrency}", workers)
            server.stop()
            ideal = episodes * CALLS * args.delay / concurrency
            print(f"| {concurrency} | {workers} | {episodes} | {wall:.1f} | {ideal:.1f} | {wall / ideal:.2f} |")
        server = Server(args.delay, every=20)
        episodes = args.per_slot * 16
        wall = run(server, episodes, 16, Path(scratch) / "c16-429")
        server.stop()
        ideal = episodes * CALLS * args.delay / 16
        print()
        print(
            f"with a 429 (Retry-After 1 s) to one request in 20, concurrency 16, {episodes} episodes: "
            f"wall {wall:.1f} s (ideal without 429s {ideal:.1f} s), {len(server.holds)} 429s; of {server.count} "
            f"requests, {server.during_holds(0.0)} arrived while a Retry-After ran, {server.during_holds(0.2)} of "
            "them more than 0.2 s after it began (the others were on their way)"
        )
    print(f"resident memory per open target scene (comb_high, views rendered): {memory_per_scene():.1f} MiB")


if __name__ == "__main__":
    main()
