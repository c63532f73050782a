"""`tandem.sim`, `tandem.batch` and their `Run`.

A run's arguments become one dict in the JSON form of a run of
`POST /api/experiments` (`scenario`, `scenario_overrides`, `params`, `bap`,
`damping_mode`, `sensor_hz`, `duration_s`) and tandem-core resolves it with
`RunSpec::resolve`, the function `tandem sim` resolves its file and flags
with. So a run here, a run of the CLI and a run of the REST API with the
same inputs are the same run, bit for bit, and are refused with the same
words.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from . import _native

if TYPE_CHECKING:  # pandas is imported when a frame is asked for
    import pandas as pd

#: The log's columns, in order: DESIGN §6's authors' 18, then Tandem's 6.
LOG_COLUMNS: List[str] = list(_native.LOG_COLUMNS)

# tandem.sim's keywords that are not scenario fields.
_RUN_KEYS = ("params", "bap", "damping_mode", "sensor_hz", "duration_s")


class Run:
    """One simulated run.

    Attributes:
        metrics: The run's metrics, key for key and bit for bit the JSON
            object `tandem sim` prints (DESIGN §7, plus `effort`).
        log: Column name -> float64 array, one value per 2 ms tick, the
            columns of the log CSV `tandem sim --output` writes
            (`log["v_x(m/s)"]`); None if the run was made with
            `keep_log=False`.
        scenario: The resolved scenario (every field, the kind's defaults
            under the overrides).
        params: The resolved controller parameters (every DESIGN §6 name).
    """

    __slots__ = ("metrics", "log", "scenario", "params")

    def __init__(
        self,
        metrics: Dict[str, Any],
        log: Optional[Dict[str, np.ndarray]],
        scenario: Dict[str, Any],
        params: Dict[str, Any],
    ) -> None:
        self.metrics = metrics
        self.log = log
        self.scenario = scenario
        self.params = params

    @classmethod
    def _from_native(cls, raw: tuple) -> "Run":
        metrics, columns, scenario, params = raw
        log = None if columns is None else dict(zip(LOG_COLUMNS, columns))
        return cls(metrics, log, scenario, params)

    def to_pandas(self) -> "pd.DataFrame":
        """The log as a DataFrame: exactly the CSV's columns, in order, all
        float64 (the arrays are not copied)."""
        import pandas as pd

        if self.log is None:
            raise ValueError("this run was made with keep_log=False: it has no log")
        return pd.DataFrame(self.log, columns=LOG_COLUMNS, copy=False)

    def __eq__(self, other: object) -> bool:
        """Equal inputs and outputs, every float compared by its bits."""
        if not isinstance(other, Run):
            return NotImplemented
        if (self.metrics, self.scenario, self.params) != (
            other.metrics,
            other.scenario,
            other.params,
        ):
            return False
        if self.log is None or other.log is None:
            return self.log is None and other.log is None
        return all(
            np.array_equal(self.log[c].view(np.uint64), other.log[c].view(np.uint64))
            for c in LOG_COLUMNS
        )

    __hash__ = None  # type: ignore[assignment]

    def __getstate__(self) -> tuple:
        return (self.metrics, self.log, self.scenario, self.params)

    def __setstate__(self, state: tuple) -> None:
        self.metrics, self.log, self.scenario, self.params = state

    def __repr__(self) -> str:
        ticks = 0 if self.log is None else len(self.log["time(sec)"])
        return (
            f"Run({self.scenario.get('kind')!r}, ticks={ticks}, "
            f"detached={self.metrics.get('detached')}, energy_j={self.metrics.get('energy_j')})"
        )


def _spec(
    scenario: Any,
    params: Optional[Mapping[str, Any]] = None,
    bap: Optional[bool] = None,
    damping_mode: Optional[str] = None,
    sensor_hz: Optional[float] = None,
    duration_s: Optional[float] = None,
    **scenario_overrides: Any,
) -> Dict[str, Any]:
    """The run in the experiments API's JSON form; None means "not given"."""
    spec: Dict[str, Any] = {"scenario": scenario}
    if params is not None:
        spec["params"] = dict(params) if isinstance(params, Mapping) else params
    for key, value in (
        ("bap", bap),
        ("damping_mode", damping_mode),
        ("sensor_hz", sensor_hz),
        ("duration_s", duration_s),
    ):
        if value is not None:
            spec[key] = value
    overrides = {k: v for k, v in scenario_overrides.items() if v is not None}
    if overrides:
        spec["scenario_overrides"] = overrides
    return spec


def sim(
    scenario: str,
    params: Optional[Mapping[str, Any]] = None,
    bap: Optional[bool] = None,
    damping_mode: Optional[str] = None,
    sensor_hz: Optional[float] = None,
    duration_s: Optional[float] = None,
    *,
    keep_log: bool = True,
    **scenario_overrides: float,
) -> Run:
    """One simulated run of the paper's experiments, as `tandem sim` runs it.

    Args:
        scenario: "translate" or "arc" (`--scenario`).
        params: Controller parameters by their DESIGN §6 names, laid over
            the paper's defaults (`--params P.json`, the body of
            `PATCH /api/params`).
        bap: Barrier on or off; wins over `params["bap"]` (`--bap on|off`).
        damping_mode: "variable", "low" or "high"; wins over
            `params["damping_mode"]` (`--damping`).
        sensor_hz: Sensor rate (Hz); wins over the overrides (`--sensor-hz`).
        duration_s: Length of the run (s); wins over the overrides
            (`--duration`).
        keep_log: False keeps only the metrics (no log columns in memory).
        **scenario_overrides: Scenario fields (the keys of `--scenario-file`,
            e.g. `lever_m=0.7`, `person_stiffness_n_per_m=300`).

    Returns:
        The run: `.metrics`, `.log`, `.to_pandas()`.

    Raises:
        ValidationError: (a ValueError) an unknown name, a wrong type or a
            value breaking its rule, worded as `POST /api/experiments`
            words it: ``invalid `params.k1`: must be finite and > 0``.
    """
    spec = _spec(scenario, params, bap, damping_mode, sensor_hz, duration_s, **scenario_overrides)
    return Run._from_native(_native.run(spec, keep_log))


def _run_spec(k: int, run: Any) -> Dict[str, Any]:
    if not isinstance(run, Mapping):
        raise TypeError(f"run {k}: must be a dict of tandem.sim's arguments, not {type(run).__name__}")
    if "scenario" not in run:
        # Worded as POST /api/experiments words a run without one.
        err = _native.ValidationError("run %d: invalid `runs`: missing field `scenario`" % k)
        err.field, err.rule, err.run = "runs", "missing field `scenario`", k
        raise err
    return _spec(**run)


def batch(
    runs: Sequence[Mapping[str, Any]],
    workers: Optional[int] = None,
    *,
    keep_log: bool = True,
) -> List[Run]:
    """Many runs on parallel threads, the GIL released; the same runs as
    `[tandem.sim(**r) for r in runs]`, in that order, bit for bit.

    Args:
        runs: Each a dict of `tandem.sim`'s arguments: "scenario" plus any
            keywords (`{"scenario": "arc", "bap": False, "lever_m": 0.7}`).
        workers: Threads (default: one per core). Each takes the next run
            not yet taken, so a long run does not hold up the others.
        keep_log: False keeps only the metrics of each run: a 12 s run's
            log is 1.1 MB, so a population of thousands wants False.

    Raises:
        ValidationError: naming the run and the field, before any run
            starts, as `POST /api/experiments` refuses a batch:
            ``run 3: invalid `params.k1`: ...``.
    """
    specs = [_run_spec(k, run) for k, run in enumerate(runs)]
    return [Run._from_native(raw) for raw in _native.run_batch(specs, workers, keep_log)]
