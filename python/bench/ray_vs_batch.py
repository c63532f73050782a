#!/usr/bin/env python3
"""Runs per second: Ray on W local workers against `tandem.batch` on W threads.

The runs are those of runs_per_second.py (the batch figure's 12 s arcs).
`tandem.batch(runs, workers=W, keep_log=False)` is the baseline. The Ray
path is what `tandem.cluster` does for populations: the runs cut into
chunks, each chunk a Ray task (one CPU) that calls `tandem.batch(chunk,
workers=1, keep_log=False)` and returns the metrics. Ray is started once
(`ray.init(num_cpus=W)`) and warmed by one untimed round (its workers
start lazily); both are timed wall-clock, best of `--repeats`, and their
metrics checked equal.

    pip install ./python 'ray==2.61.0'    # release, as users get it
    python python/bench/ray_vs_batch.py --workers 2
"""

from __future__ import annotations

import argparse
import time
from typing import Any, Dict, List

import ray

import tandem


def runs(n: int) -> List[Dict[str, Any]]:
    return [{"scenario": "arc", "move_time_s": 1.0 + 0.005 * k, "bap": k % 2 == 0} for k in range(n)]


@ray.remote(num_cpus=1)
def chunk_metrics(chunk: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    return [r.metrics for r in tandem.batch(chunk, workers=1, keep_log=False)]


def on_ray(all_runs: List[Dict[str, Any]], chunk: int) -> List[Dict[str, Any]]:
    parts = [chunk_metrics.remote(all_runs[a : a + chunk]) for a in range(0, len(all_runs), chunk)]
    return [m for part in ray.get(parts) for m in part]


def best_of(repeats: int, fn) -> float:
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=1000)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--chunk", type=int, default=50, help="runs per Ray task")
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    all_runs = runs(args.runs)
    t = time.perf_counter()
    ray.init(num_cpus=args.workers, include_dashboard=False, log_to_driver=False)
    start_s = time.perf_counter() - t
    local = [r.metrics for r in tandem.batch(all_runs, workers=args.workers, keep_log=False)]
    assert on_ray(all_runs, args.chunk) == local, "Ray's metrics differ from tandem.batch's"
    batch_s = best_of(args.repeats, lambda: tandem.batch(all_runs, workers=args.workers, keep_log=False))
    ray_s = best_of(args.repeats, lambda: on_ray(all_runs, args.chunk))
    n, w = args.runs, args.workers
    print(f"| path | runs/s ({w} workers) | runs/s/core |")
    print("|---|---|---|")
    print(f"| tandem.batch | {n / batch_s:.1f} | {n / batch_s / w:.1f} |")
    print(f"| Ray tasks of {args.chunk} runs | {n / ray_s:.1f} | {n / ray_s / w:.1f} |")
    print(f"Ray / batch: {batch_s / ray_s:.2f}; ray.init took {start_s:.1f} s (not counted)")
    ray.shutdown()


if __name__ == "__main__":
    main()
