#!/usr/bin/env python3
"""A Tandem trial (NAME.csv + NAME.trial.json) as a pandas DataFrame.

    from trial_to_pandas import load_trial
    df = load_trial("recordings/trial-20261216-231027-000")
    df["f_m(N)"].plot()
    df.attrs["labels"]        # {"subject": ..., "condition": ..., "notes": ...}
    df.attrs["events"]        # DataFrame: seq, t, kind, field, from, to
    df.attrs["params"]        # every parameter at the start
    df.attrs["metrics"]       # the trial's effort metrics (energy_j, ...)

As a command, it prints a summary of the trial (one `key: value` a line):

    target/pyenv/bin/python examples/trial_to_pandas.py recordings/NAME

The CSV is the log of DESIGN §6: the authors' 18 columns, then W(J),
dW_dfm, E(J), detached, dt(sec), barrier_violated, and in live trials more
columns (seq, mode, fault, ...; some of them text, read as text). The
trial.json is written by the recorder beside it (docs/server.md); every key
but `format` is optional here, so a trial cut short or from an older
version still loads. Without a trial.json the CSV loads alone, with empty
labels and events.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

EVENT_COLUMNS = ["seq", "t", "kind", "field", "from", "to"]
LABEL_KEYS = ["subject", "condition", "notes"]


def trial_paths(path_stem: str | Path) -> tuple[Path, Path]:
    """DIR/NAME (or DIR/NAME.csv, DIR/NAME.trial.json) -> (csv, trial.json)."""
    p = Path(path_stem)
    name = p.name
    for suffix in (".trial.json", ".csv", ".mcap", ".events.jsonl"):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    return p.with_name(name + ".csv"), p.with_name(name + ".trial.json")


def events_frame(events: list | None) -> pd.DataFrame:
    """The trial.json's events as a DataFrame (seq, t, kind, field, from, to)."""
    rows = [e for e in (events or []) if isinstance(e, dict)]
    df = pd.DataFrame(rows)
    for col in EVENT_COLUMNS:
        if col not in df.columns:
            df[col] = None
    extra = [c for c in df.columns if c not in EVENT_COLUMNS]
    df = df[EVENT_COLUMNS + extra]
    if len(df):
        df["seq"] = pd.to_numeric(df["seq"], errors="coerce").astype("Int64")
        df["t"] = pd.to_numeric(df["t"], errors="coerce")
    return df


def load_trial(path_stem: str | Path) -> pd.DataFrame:
    """Reads DIR/NAME.csv into a DataFrame, with DIR/NAME.trial.json's labels,
    events, parameters at the start and the rest in `df.attrs`."""
    csv_path, meta_path = trial_paths(path_stem)
    # Readers accept spaces after commas (DESIGN §6).
    df = pd.read_csv(csv_path, skipinitialspace=True)
    meta: dict = {}
    if meta_path.exists():
        with open(meta_path, encoding="utf-8") as f:
            meta = json.load(f)
        if meta.get("format") not in (None, "tandem-trial"):
            raise ValueError(f"{meta_path}: not a tandem-trial file (format {meta.get('format')!r})")
    labels = meta.get("labels") or {}
    df.attrs["name"] = meta.get("name") or csv_path.name[: -len(".csv")]
    df.attrs["labels"] = {k: labels.get(k) or "" for k in LABEL_KEYS} | {
        k: v for k, v in labels.items() if k not in LABEL_KEYS
    }
    df.attrs["events"] = events_frame(meta.get("events"))
    df.attrs["params"] = meta.get("params") or {}
    df.attrs["metrics"] = meta.get("metrics") or {}
    for key in ("backend", "software", "started_utc", "period_s", "first_seq",
                "scenario", "calibration", "loop", "complete", "version"):
        df.attrs[key] = meta.get(key)
    df.attrs["trial_json"] = meta
    return df


def summary(df: pd.DataFrame) -> list[str]:
    """The lines the command prints."""
    a = df.attrs
    events = a["events"]
    lines = [
        f"name: {a['name']}",
        f"rows: {len(df)}",
        f"columns: {len(df.columns)}",
    ]
    lines += [f"{k}: {v}" for k, v in a["labels"].items()]
    lines.append(f"backend: {a['backend'] or 'unknown'}")
    lines.append(f"started_utc: {a['started_utc'] or 'unknown'}")
    if "time(sec)" in df.columns and len(df):
        t = df["time(sec)"]
        lines.append(f"time_s: {t.iloc[0]} .. {t.iloc[-1]}")
    lines.append(f"params: {len(a['params'])}")
    lines.append(f"events: {len(events)}")
    if len(events):
        for kind, n in events["kind"].value_counts().sort_index().items():
            lines.append(f"events.{kind}: {n}")
    for key, value in a["metrics"].items():
        lines.append(f"metrics.{key}: {value}")
    lines.append(f"complete: {a['complete']}")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trial", help="DIR/NAME of the trial (NAME.csv and NAME.trial.json)")
    args = ap.parse_args(argv)
    try:
        df = load_trial(args.trial)
    except (OSError, ValueError, json.JSONDecodeError, pd.errors.ParserError) as e:
        print(f"trial_to_pandas: {e}", file=sys.stderr)
        return 1
    print("\n".join(summary(df)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
