#!/usr/bin/env python3
"""Runs per second per core: `tandem.batch` against the command line's batch.

The command line runs batches in `tandem serve` (`POST /api/experiments`:
worker threads, each run `run_scenario`, metrics kept, no log), so that is
the baseline: a server started on a free loopback port with
`[experiments] workers = W`, a batch posted, polled until done. The same
runs go through `tandem.batch(runs, workers=W, keep_log=False)`. Both are
timed wall-clock, best of `--repeats`, and divided by W.

The runs are the batch figure of docs/experiments.md (examples/experiments):
12 s arcs, the arc time from 1 s up in 5 ms steps, the barrier on every
other run.

    pip install ./python                  # release, as users get it
    cargo build --release                 # or --no-default-features
    python python/bench/runs_per_second.py --bin target/release/tandem

The server's loop thread ticks at 500 Hz beside its workers, and polling
the report costs it a little: on a 2-core machine W = 1 is the fair figure.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any, Dict, List, Tuple

import tandem

TOKEN = "bench-token-0123"


def runs(n: int) -> List[Dict[str, Any]]:
    """tandem.sim's keywords of the batch figure's runs."""
    return [{"scenario": "arc", "move_time_s": 1.0 + 0.005 * k, "bap": k % 2 == 0} for k in range(n)]


def api_form(run: Dict[str, Any]) -> Dict[str, Any]:
    return {"scenario": run["scenario"], "bap": run["bap"], "scenario_overrides": {"move_time_s": run["move_time_s"]}}


class Server:
    def __init__(self, binary: Path, workers: int, workdir: Path) -> None:
        config = workdir / "tandem.toml"
        config.write_text(f"[experiments]\nworkers = {workers}\n\n[recordings]\nenabled = false\n")
        self.proc = subprocess.Popen(
            [str(binary), "serve", "--config", str(config), "--listen", "127.0.0.1:0", "--token", TOKEN],
            cwd=workdir,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        line = self.proc.stdout.readline() if self.proc.stdout else ""
        if "http://" not in line:
            raise RuntimeError(f"tandem serve printed {line!r}")
        self.base = "http://" + line.split("http://", 1)[1].split("/", 1)[0]

    def call(self, method: str, path: str, body: Any = None) -> Any:
        req = urllib.request.Request(
            self.base + path,
            data=None if body is None else json.dumps(body).encode(),
            method=method,
            headers={"Authorization": f"Bearer {TOKEN}", "Content-Type": "application/json"},
        )
        with urllib.request.urlopen(req, timeout=600) as r:
            return json.loads(r.read())

    def batch_seconds(self, specs: List[Dict[str, Any]]) -> Tuple[float, List[Any]]:
        start = time.perf_counter()
        batch_id = self.call("POST", "/api/experiments", {"runs": specs})["id"]
        while True:
            report = self.call("GET", f"/api/experiments/{batch_id}")
            if report["status"] != "running":
                elapsed = time.perf_counter() - start
                break
            time.sleep(0.02)
        if report["status"] != "done":
            raise RuntimeError(f"batch ended {report['status']}: {report.get('errors')}")
        return elapsed, [r["metrics"] for r in report["results"]]

    def stop(self) -> None:
        self.proc.terminate()
        self.proc.wait(timeout=10)


def main(argv: List[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="target/release/tandem", help="the tandem binary (a release build)")
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    binary = Path(args.bin).resolve()
    if not os.access(binary, os.X_OK):
        print(f"runs_per_second: {binary} is not an executable (cargo build --release)", file=sys.stderr)
        return 2
    specs = runs(args.runs)
    tandem.batch(specs[:20], workers=1, keep_log=False)  # warm up
    print(f"{args.runs} runs of the 12 s arc; best of {args.repeats}; cores: {os.cpu_count()}")
    print("workers  tandem.batch runs/s/core  CLI batch runs/s/core  ratio")
    for workers in (int(w) for w in args.workers.split(",")):
        py_best = min(
            _timed(lambda: tandem.batch(specs, workers=workers, keep_log=False)) for _ in range(args.repeats)
        )
        with tempfile.TemporaryDirectory() as tmp:
            server = Server(binary, workers, Path(tmp))
            try:
                cli_times = []
                for _ in range(args.repeats):
                    seconds, metrics = server.batch_seconds([api_form(r) for r in specs])
                    cli_times.append(seconds)
            finally:
                server.stop()
        same = [r.metrics for r in tandem.batch(specs[:50], workers=workers, keep_log=False)] == metrics[:50]
        py_rate = args.runs / py_best / workers
        cli_rate = args.runs / min(cli_times) / workers
        print(f"{workers:7d}  {py_rate:24.1f}  {cli_rate:21.1f}  {py_rate / cli_rate:5.3f}" + ("" if same else "  (metrics differ!)"))
    return 0


def _timed(f) -> float:
    start = time.perf_counter()
    f()
    return time.perf_counter() - start


if __name__ == "__main__":
    sys.exit(main())
