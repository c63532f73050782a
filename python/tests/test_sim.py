"""tandem.sim equals `tandem sim`: metrics key for key and bit for bit, the
log column for column and bit for bit, for random specs (seeded)."""

from __future__ import annotations

import csv
import random
from pathlib import Path

import numpy as np
import pytest

import tandem
from conftest import cli_sim, random_spec, same_bits

SEED = 17
N_SPECS = 12


def read_csv_exact(path: Path):
    """The CLI's CSV with Python's own float(): Rust prints each float in
    its shortest round-trip form, which float() reads back to its bits."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    columns = {name: np.array([float(r[i]) for r in body], dtype=np.float64) for i, name in enumerate(header)}
    return header, columns


@pytest.mark.parametrize("k", range(N_SPECS))
def test_sim_equals_the_cli_bit_for_bit(k: int, tandem_bin: Path, tmp_path: Path) -> None:
    spec = random_spec(random.Random(SEED * 1000 + k))
    run = tandem.sim(**spec)
    metrics, csv_path = cli_sim(tandem_bin, spec, tmp_path)
    same_bits(run.metrics, metrics, f"spec {spec}: metrics")
    header, columns = read_csv_exact(csv_path)
    assert header == tandem.LOG_COLUMNS == list(run.log)
    for name in header:
        assert np.array_equal(run.log[name].view(np.uint64), columns[name].view(np.uint64)), (
            f"spec {spec}: column {name}"
        )
    # core's reader gives the same bits as Python's float() of the text
    assert tandem.read_log(csv_path).equals(run.to_pandas())


def test_the_resolved_inputs_are_the_runs(tmp_path: Path) -> None:
    run = tandem.sim("arc", params={"k1": 12}, bap=False, sensor_hz=50, lever_m=0.7, duration_s=2)
    assert run.scenario["kind"] == "arc"
    assert (run.scenario["lever_m"], run.scenario["sensor_hz"], run.scenario["duration_s"]) == (0.7, 50.0, 2.0)
    assert run.params["k1"] == 12.0 and run.params["bap"] is False
    assert run.params == {**tandem.default_params(), "k1": 12.0, "bap": False}
    assert len(run.log["time(sec)"]) == 1000, "2 s of 2 ms ticks"
    assert run.log["time(sec)"][-1] == 1.998, "exact grid times"


def test_a_run_without_its_log_has_the_same_metrics() -> None:
    full = tandem.sim("translate", duration_s=3, damping_mode="low")
    bare = tandem.sim("translate", duration_s=3, damping_mode="low", keep_log=False)
    assert bare.log is None
    same_bits(bare.metrics, full.metrics)
    with pytest.raises(ValueError, match="keep_log=False"):
        bare.to_pandas()


def test_none_means_not_given() -> None:
    a = tandem.sim("arc", duration_s=1, bap=None, lever_m=None, params=None)
    b = tandem.sim("arc", duration_s=1)
    assert a == b


def test_runs_pickle(tmp_path: Path) -> None:
    import pickle

    run = tandem.sim("arc", duration_s=0.5)
    back = pickle.loads(pickle.dumps(run))
    assert back == run and back.log is not None
