"""`tandem.read_log` and `tandem.read_trial`: logs and recorded trials as
pandas DataFrames, read by tandem-core's readers (the ones `tandem replay`
and the dashboard use), so the columns, their order and every float are
the file's, and a bad file is refused naming the row and the column.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Dict, List, Tuple, Union

from . import _native

if TYPE_CHECKING:
    import pandas as pd

PathLike = Union[str, "os.PathLike[str]"]

#: A live trial's own columns after the log's 24, then what the links
#: measured (docs/trials.md).
TRIAL_COLUMNS: List[str] = list(_native.TRIAL_COLUMNS)

#: The columns of `df.attrs["events"]`.
EVENT_COLUMNS = ["seq", "t", "kind", "field", "from", "to"]

_SUFFIXES = (".trial.json", ".csv", ".mcap", ".events.jsonl")


def _frame(names: List[str], columns: List[Any]) -> "pd.DataFrame":
    import pandas as pd

    return pd.DataFrame(dict(zip(names, columns)), columns=names, copy=False)


def read_log(path: PathLike) -> "pd.DataFrame":
    """A log CSV (`tandem sim --output`, `tandem replay`, a trial's CSV, the
    authors' logs) as a DataFrame of its DESIGN §6 columns, float64, in the
    log's order: the authors' 18, then each of Tandem's 11 the file has
    (`W(J)`, `dW_dfm`, `E(J)`, `detached`, `dt(sec)`, `barrier_violated`,
    `f_hat_1(N)`...`f_hat_4(N)`, `f_hat_m(N)`).
    A live trial's own columns are left out: `read_trial` reads them.

    Raises:
        OSError: the file cannot be read.
        ValueError: a missing column or a cell that is not a finite number,
            naming the file, the row and the column.
    """
    names, columns = _native.read_log_columns(os.fspath(path))
    return _frame(names, columns)


def trial_paths(path: PathLike) -> Tuple[Path, Path]:
    """`DIR/NAME` (or `DIR/NAME.csv`, `.trial.json`, `.mcap`,
    `.events.jsonl`) -> (`DIR/NAME.csv`, `DIR/NAME.trial.json`)."""
    p = Path(path)
    name = p.name
    for suffix in _SUFFIXES:
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    return p.with_name(name + ".csv"), p.with_name(name + ".trial.json")


def events_frame(events: List[Dict[str, Any]]) -> "pd.DataFrame":
    """A trial's events as a DataFrame: seq (int64), t (float64), kind,
    field, from, to (text, as in `NAME.trial.json`)."""
    import pandas as pd

    df = pd.DataFrame(events, columns=EVENT_COLUMNS)
    return df.astype({"seq": "int64", "t": "float64"})


def read_trial(path: PathLike) -> "pd.DataFrame":
    """A recorded trial (`DIR/NAME`: its `NAME.csv` and `NAME.trial.json`)
    as a DataFrame with what the trial file says in `df.attrs`.

    The columns are the CSV's, in order: the log's 24 as float64, then the
    trial's own (docs/trials.md): `seq`, `params_seq`, `skipped` int64,
    `sample_fresh`, `cup_detached` bool, `mode`, `verdict`, `sensor_link`,
    `robot_link` text, `fault` text or missing (no fault).

    `df.attrs`: every key of `NAME.trial.json` as the server wrote it
    (`name`, `kind`, `backend`, `params`, `metrics`, `commands`, `loop`,
    `complete`, ...), with `labels` the subject, condition and notes and
    `events` a DataFrame (`events_frame`). Without a trial file (a CSV
    copied alone) `attrs` holds the name, empty labels and no events.

    Raises:
        OSError: a file cannot be read.
        ValueError: the CSV is not a live trial's (a missing column, a bad
            cell: row and column named) or the trial file is not one.
    """
    csv_path, record_path = trial_paths(path)
    names, columns = _native.read_trial_columns(os.fspath(csv_path))
    df = _frame(names, columns)
    if record_path.exists():
        record: Dict[str, Any] = _native.read_trial_record(os.fspath(record_path))
    else:
        record = {"name": csv_path.name[: -len(".csv")], "labels": {}, "events": []}
    attrs: Dict[str, Any] = dict(record)
    labels = record.get("labels") or {}
    attrs["labels"] = {k: labels.get(k) or "" for k in ("subject", "condition", "notes")}
    attrs["events"] = events_frame(record.get("events") or [])
    df.attrs.update(attrs)
    return df
