"""tandem.batch equals the same runs made one by one with tandem.sim, in
order, whatever the number of threads."""

from __future__ import annotations

import random
import threading
import time

import pytest

import tandem
from conftest import random_spec, same_bits


def specs(n: int, seed: int = 5):
    rng = random.Random(seed)
    return [random_spec(rng) for _ in range(n)]


@pytest.mark.parametrize("workers", [1, 2, 3, None])
def test_batch_equals_sequential_runs(workers) -> None:
    runs = specs(9)
    batched = tandem.batch(runs, workers=workers)
    assert len(batched) == len(runs)
    for k, (spec, got) in enumerate(zip(runs, batched)):
        assert got == tandem.sim(**spec), f"run {k}: {spec}"


def test_batch_without_logs_keeps_the_metrics() -> None:
    runs = specs(6, seed=8)
    bare = tandem.batch(runs, workers=2, keep_log=False)
    for spec, got in zip(runs, bare):
        assert got.log is None
        same_bits(got.metrics, tandem.sim(**spec, keep_log=False).metrics)


def test_an_empty_batch_is_empty() -> None:
    assert tandem.batch([]) == []


def test_the_gil_is_released_while_the_batch_runs() -> None:
    # A Python thread keeps counting while the batch runs on its threads.
    ticks = []
    stop = threading.Event()

    def count() -> None:
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count, name="counter")
    t.start()
    start = time.perf_counter()
    tandem.batch([{"scenario": "arc", "duration_s": 60}] * 4, workers=2, keep_log=False)
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    assert end - start > 0.02
    assert len(during) > 5, f"{len(during)} counts in {end - start:.3f} s"


def test_workers_must_be_positive() -> None:
    with pytest.raises(ValueError, match="workers"):
        tandem.batch([{"scenario": "arc"}], workers=0)
