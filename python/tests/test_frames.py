"""The data frames: a run's log and `read_log` have exactly the CSV's
columns, in order, as float64; `read_trial` reads a trial the server
recorded, with its labels and events in `attrs`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import tandem
from conftest import Server

AUTHORS_18 = [
    "time(sec)", "v_x(m/s)", "v_y(m/s)", "omega_z(rad/s)", "f_x(N)", "f_y(N)",
    "tau_z(Nm)", "p_x(m)", "p_y(m)", "theta_z(rad)", "Power(Watt)", "d_factor",
    "f_1(N)", "f_2(N)", "f_3(N)", "f_4(N)", "f_m(N)", "-f_v",
]  # fmt: skip
TANDEM_11 = [
    "W(J)", "dW_dfm", "E(J)", "detached", "dt(sec)", "barrier_violated",
    "f_hat_1(N)", "f_hat_2(N)", "f_hat_3(N)", "f_hat_4(N)", "f_hat_m(N)",
]


def test_the_frame_has_the_logs_columns_and_floats_stay_floats() -> None:
    df = tandem.sim("arc", bap=False, duration_s=6).to_pandas()
    assert list(df.columns) == AUTHORS_18 + TANDEM_11 == tandem.LOG_COLUMNS
    assert all(dtype == np.float64 for dtype in df.dtypes), df.dtypes
    assert len(df) == 3000
    assert df["detached"].isin([0.0, 1.0]).all() and df["detached"].iloc[-1] == 1.0


def test_read_log_reads_what_the_cli_wrote(tandem_bin: Path, tmp_path: Path) -> None:
    import subprocess

    out = tmp_path / "run.csv"
    subprocess.run(
        [str(tandem_bin), "sim", "--scenario", "translate", "--duration", "2", "--output", str(out)],
        check=True,
        capture_output=True,
    )
    df = tandem.read_log(out)
    assert list(df.columns) == tandem.LOG_COLUMNS
    assert all(dtype == np.float64 for dtype in df.dtypes)
    assert df.equals(tandem.sim("translate", duration_s=2).to_pandas())
    # the authors' own 18 columns read too (spaces after commas allowed)
    authors = tmp_path / "authors.csv"
    lines = out.read_text().splitlines()
    authors.write_text("\n".join(", ".join(line.split(",")[:18]) for line in lines) + "\n")
    assert list(tandem.read_log(authors).columns) == AUTHORS_18


def test_read_log_names_the_bad_row_and_column(tmp_path: Path) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text(",".join(AUTHORS_18) + "\n" + ",".join(["1"] * 17 + ["oops"]) + "\n")
    with pytest.raises(ValueError, match=r"bad\.csv: row 1, column `-f_v`: `oops` is not a finite number"):
        tandem.read_log(bad)
    with pytest.raises(FileNotFoundError):
        tandem.read_log(tmp_path / "missing.csv")


def test_read_trial_has_the_trials_columns_labels_and_events(recorded_trial: Path, server: Server) -> None:
    df = tandem.read_trial(recorded_trial)
    assert list(df.columns) == tandem.LOG_COLUMNS + tandem.TRIAL_COLUMNS
    assert len(df) > 100, "half a second at 500 Hz"
    assert all(df[c].dtype == np.float64 for c in tandem.LOG_COLUMNS)
    for c in ("seq", "params_seq", "skipped"):
        assert df[c].dtype == np.int64, c
    for c in ("sample_fresh", "cup_detached"):
        assert df[c].dtype == np.bool_, c
    # what the links measured: the sim's sample is at most one 10 Hz period old
    for c in ("robot_v_x(m/s)", "robot_v_y(m/s)", "robot_omega_z(rad/s)", "sample_age(sec)", "state_age(sec)"):
        assert df[c].dtype == np.float64, c
    assert df["sample_age(sec)"].between(0.0, 0.1 + 1e-9).all()
    assert (df["state_age(sec)"] == 0.0).all()
    assert set(df["mode"]) <= {"idle", "running", "estopped", "detached"} and "running" in set(df["mode"])
    assert set(df["sensor_link"]) <= {"ok", "stale", "down"}
    # the DESIGN §6 columns are those read_log gives of the same file
    assert df[tandem.LOG_COLUMNS].equals(tandem.read_log(recorded_trial.with_suffix(".csv")))
    # the CSV's text columns are the file's cells
    raw = pd.read_csv(recorded_trial.with_suffix(".csv"), keep_default_na=False, dtype=str)
    for c in ("mode", "verdict", "sensor_link", "robot_link"):
        assert list(df[c]) == list(raw[c]), c
    # no fault is a missing value (None, or NaN in pandas' string dtype)
    assert [("" if pd.isna(f) else f) for f in df["fault"]] == list(raw["fault"])
    assert list(df["seq"]) == [int(x) for x in raw["seq"]]

    a = df.attrs
    assert a["labels"] == {"subject": "S01", "condition": "pytest", "notes": "a, b"}
    assert a["name"] == recorded_trial.name and a["complete"] is True
    assert a["params"] == tandem.default_params()
    assert a["backend"] == "sim"
    events = a["events"]
    assert list(events.columns) == tandem.EVENT_COLUMNS
    assert events["seq"].dtype == np.int64 and events["t"].dtype == np.float64
    assert "start" in set(events["kind"]) and "stop" in set(events["kind"])
    # every path form names the same trial
    for form in (recorded_trial.with_suffix(".csv"), str(recorded_trial) + ".trial.json"):
        assert tandem.read_trial(form).equals(df)


def test_a_trial_csv_alone_reads_with_empty_labels(recorded_trial: Path, tmp_path: Path) -> None:
    copy = tmp_path / "alone.csv"
    copy.write_bytes(recorded_trial.with_suffix(".csv").read_bytes())
    df = tandem.read_trial(copy)
    assert df.attrs["name"] == "alone"
    assert df.attrs["labels"] == {"subject": "", "condition": "", "notes": ""}
    assert len(df.attrs["events"]) == 0


def test_a_sim_log_is_not_a_trial(tmp_path: Path, tandem_bin: Path) -> None:
    import subprocess

    out = tmp_path / "run.csv"
    subprocess.run([str(tandem_bin), "sim", "--scenario", "arc", "--duration", "0.1", "--output", str(out)], check=True, capture_output=True)
    with pytest.raises(ValueError, match="missing column `seq`"):
        tandem.read_trial(out)
