"""Tandem for Python: the simulator, the controller and the log readers of
tandem-core, the same code as the `tandem` command, bit for bit.

    import tandem

    run = tandem.sim("arc", bap=False, lever_m=0.7)
    run.metrics["detached"]          # the JSON `tandem sim` prints, as a dict
    run.log["v_x(m/s)"]              # numpy float64, one value per 2 ms tick
    df = run.to_pandas()             # the log CSV's columns, in order

    runs = tandem.batch([{"scenario": "arc", "bap": b} for b in (True, False)])

    c = tandem.Controller({"f0": 25})
    out = c.step([10.0, 0.0, 0.0], [-5.0, -5.0, -5.0, -5.0], 0.002)
    out["v"]                         # the command, DESIGN §3

    people = tandem.population({"scenario": "arc", "seed": 1,
        "draws": {"lever_m": {"uniform": {"lo": 0.4, "hi": 0.8}}}}, n=100)
    people.attrs["summary"]["detachment_rate"]

    tandem.read_log("run.csv")       # a log CSV as a DataFrame
    tandem.read_trial("recordings/trial-20261216-231027-000")

See docs/python.md.
"""

from __future__ import annotations

from ._frames import EVENT_COLUMNS, TRIAL_COLUMNS, events_frame, read_log, read_trial, trial_paths
from ._native import Controller, ValidationError, default_params, default_scenario
from ._population import population, summarize
from ._runs import LOG_COLUMNS, Run, batch, sim

try:
    from importlib.metadata import version as _version

    __version__ = _version("tandem")
except Exception:  # not installed (a source tree on sys.path)
    __version__ = "unknown"

__all__ = [
    "Controller",
    "EVENT_COLUMNS",
    "LOG_COLUMNS",
    "Run",
    "TRIAL_COLUMNS",
    "ValidationError",
    "batch",
    "default_params",
    "default_scenario",
    "events_frame",
    "population",
    "read_log",
    "read_trial",
    "sim",
    "summarize",
    "trial_paths",
]
