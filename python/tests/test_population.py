"""`tandem.population`: the CLI's table bit for bit (`tandem population
--output`), the same people for the same seed (and person k for every n),
the summary computed from the table, and validation errors that name the
field and the rule."""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import tandem

# Short runs that vary everything a spec can draw, with every distribution.
SPEC = {
    "scenario": "arc",
    "seed": 5,
    "scenario_overrides": {"duration_s": 5.0, "start_delay_s": 0.5},
    "draws": {
        "person_stiffness_n_per_m": {"log_uniform": {"lo": 10, "hi": 60}},
        "person_damping_ns_per_m": {"normal": {"mean": 6, "sd": 2, "lo": 1}},
        "lever_m": {"uniform": {"lo": 0.45, "hi": 0.8}},
        "move_time_s": {"choice": [2, 3, 4]},
        "angle_deg": {"fixed": 90},
        "robot_lag_s": {"uniform": {"lo": 0.05, "hi": 0.2}},
        "sensor_hz": {"choice": [10, 500]},
    },
}


def cli_population(tandem_bin: Path, tmp_path: Path, spec, n: int, *flags: str):
    spec_path = tmp_path / "pop.json"
    spec_path.write_text(json.dumps(spec))
    table = tmp_path / "table.csv"
    out = subprocess.run(
        [str(tandem_bin), "population", "--spec", str(spec_path), "--n", str(n),
         "--output", str(table), "--json", *flags],
        capture_output=True, text=True, check=True,
    )
    return pd.read_csv(table), json.loads(out.stdout)


def assert_bits_equal(a: pd.DataFrame, b: pd.DataFrame) -> None:
    assert list(a.columns) == list(b.columns)
    for name in a.columns:
        x, y = a[name].to_numpy(), b[name].to_numpy()
        assert x.dtype == y.dtype, name
        if x.dtype == np.float64:
            nan = np.isnan(x)
            assert (nan == np.isnan(y)).all(), name
            assert (x[~nan].view(np.int64) == y[~nan].view(np.int64)).all(), name
        else:
            assert (x == y).all(), name


@pytest.mark.parametrize("params,bap", [(None, None), ({"f0": 30, "zeta_high": 1.5}, False)])
def test_population_equals_the_cli_table_bit_for_bit(tandem_bin, tmp_path, params, bap) -> None:
    flags = []
    if params is not None:
        (tmp_path / "p.json").write_text(json.dumps(params))
        flags += ["--params", str(tmp_path / "p.json")]
    if bap is not None:
        flags += ["--bap", "on" if bap else "off"]
    cli, cli_summary = cli_population(tandem_bin, tmp_path, SPEC, 16, *flags)
    df = tandem.population(SPEC, 16, params=params, bap=bap, workers=2)
    assert_bits_equal(df, cli)
    assert df.attrs["summary"] == cli_summary
    assert df["person"].tolist() == list(range(16))
    assert df["sensor_hz"].dtype == np.float64 and df["detached"].dtype == bool


def test_the_same_seed_draws_the_same_people_and_person_k_for_every_n() -> None:
    a = tandem.population(SPEC, 10, workers=1)
    assert_bits_equal(a, tandem.population(SPEC, 10, workers=2))
    big = tandem.population(SPEC, 25)
    assert_bits_equal(a, big.iloc[:10].reset_index(drop=True))
    other = tandem.population({**SPEC, "seed": 6}, 10)
    assert not np.array_equal(a["lever_m"], other["lever_m"])
    assert ((a["lever_m"] >= 0.45) & (a["lever_m"] < 0.8)).all()
    assert set(a["move_time_s"]) <= {2.0, 3.0, 4.0} and set(a["angle_deg"]) == {90.0}


def test_the_summary_is_the_tables() -> None:
    df = tandem.population(SPEC, 30)
    s = df.attrs["summary"]
    assert s["n"] == 30 and s["detached"] == int(df["detached"].sum())
    lo, hi = s["detachment_ci95"]
    assert 0 <= lo <= s["detachment_rate"] <= hi <= 1
    energy = df["energy_j"].to_numpy()
    assert math.isclose(s["energy_j"]["mean"], energy.mean(), rel_tol=1e-12)
    assert math.isclose(s["energy_j"]["sd"], energy.std(ddof=1), rel_tol=1e-9)
    for q in (5, 50, 95):
        assert math.isclose(s["energy_j"][f"p{q}"], np.percentile(energy, q), rel_tol=1e-12)
    assert s["peak_force_n"]["max"] == df["effort.peak_force_n"].max()


@pytest.mark.parametrize(
    "draws,n,field,rule",
    [
        ({"lever_m": {"uniform": {"lo": -1, "hi": 1}}}, 3, "draws.lever_m.uniform.lo", "> 0"),
        ({"lever_m": {"uniform": {"lo": 1, "hi": 0.5}}}, 3, "draws.lever_m.uniform.hi", "> lo"),
        ({"sensor_hz": {"choice": [10, 20000]}}, 3, "draws.sensor_hz.choice[1]", "10000"),
        ({"robot_lag_s": {"normal": {"mean": 0.1, "sd": -1}}}, 3, "draws.robot_lag_s.normal.sd", "> 0"),
        ({"lever_m": {"gamma": {"k": 1}}}, 3, "draws.lever_m", "unknown variant `gamma`"),
        ({"lever": {"fixed": 1}}, 3, "lever", "unknown field `lever`"),
        ({}, 0, "n", "at least 1"),
    ],
)
def test_validation_errors_name_the_field_and_the_rule(draws, n, field, rule) -> None:
    with pytest.raises(tandem.ValidationError) as e:
        tandem.population({"scenario": "translate", "seed": 1, "draws": draws}, n)
    assert e.value.field == field
    assert rule in e.value.rule
    assert str(e.value).startswith(f"invalid `{field}`: ")


def test_bad_params_are_named_with_their_place(tandem_bin, tmp_path) -> None:
    with pytest.raises(ValueError, match=r"invalid `params.k1`: must be finite and > 0"):
        tandem.population(SPEC, 2, params={"k1": -1})
    # The CLI refuses the same spec with the same field.
    bad = {**SPEC, "draws": {"lever_m": {"uniform": {"lo": -1, "hi": 1}}}}
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    out = subprocess.run(
        [str(tandem_bin), "population", "--spec", str(tmp_path / "bad.json"), "--n", "2"],
        capture_output=True, text=True,
    )
    assert out.returncode != 0 and "draws.lever_m.uniform.lo" in out.stderr
