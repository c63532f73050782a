"""The Ray path (`tandem.cluster`, examples/tune.py --ray): on one local
Ray of 2 CPUs (started once: Ray's start-up is most of these tests' time),
a population cut into Ray tasks equals `tandem.population` bit for bit,
and the tuning example with a tiny budget gives the very study on Ray as
locally. `import tandem` never imports Ray."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import tandem

ray = pytest.importorskip("ray")
from tandem import cluster  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

SPEC = {
    "scenario": "arc",
    "seed": 9,
    "scenario_overrides": {"duration_s": 6.0, "start_delay_s": 1.0},
    "draws": {
        "person_stiffness_n_per_m": {"log_uniform": {"lo": 10, "hi": 60}},
        "lever_m": {"uniform": {"lo": 0.45, "hi": 0.8}},
        "robot_lag_s": {"normal": {"mean": 0.1, "sd": 0.05, "lo": 0.02}},
        "sensor_hz": {"choice": [10, 500]},
    },
}


@pytest.fixture(scope="module")
def local_ray():
    cluster.init(num_cpus=2)
    yield
    ray.shutdown()


def test_import_tandem_does_not_import_ray() -> None:
    code = "import sys, tandem; assert 'ray' not in sys.modules, 'ray imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_population_on_ray_equals_the_local_one_bit_for_bit(local_ray) -> None:
    local = tandem.population(SPEC, 23, params={"f0": 25}, bap=True)
    for chunk in (5, 23, None):  # uneven chunks, one chunk, the default
        on_ray = cluster.population(SPEC, 23, params={"f0": 25}, bap=True, chunk=chunk)
        pd.testing.assert_frame_equal(on_ray, local, check_exact=True)
        for name in local.columns:
            a, b = local[name].to_numpy(), on_ray[name].to_numpy()
            if a.dtype == np.float64:
                assert np.array_equal(a.view(np.int64), b.view(np.int64)), name
        assert on_ray.attrs["summary"] == local.attrs["summary"]
    assert cluster.chunks(10, 4) == [(0, 4), (4, 4), (8, 2)]


def load_tune():
    spec = importlib.util.spec_from_file_location("tune", EXAMPLES / "tune.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_tuning_example_on_ray_is_the_local_study(local_ray, tmp_path) -> None:
    tune = load_tune()
    argv = ["--trials", "3", "--n", "8", "--sensor-hz", "10", "500"]
    on_ray = tune.main(argv + ["--ray", "--output", str(tmp_path)])
    local = tune.main(argv + ["--workers", "2"])
    assert (tmp_path / "tuning.json").is_file()
    assert len(on_ray["trials"]) == 3
    # Trial 0 is the paper's gains, and the chosen trial is one of the 3.
    assert on_ray["trials"][0]["params"] == on_ray["paper"]["params"]
    assert on_ray["tuned"]["trial"] in (0, 1, 2)
    assert set(on_ray["held_out"]) == {"10", "500"}
    assert on_ray["held_out"]["10"]["tuned"]["n"] == 8
    for key in ("trials", "tuned", "held_out", "pareto_front", "paper"):
        assert on_ray[key] == local[key], key
