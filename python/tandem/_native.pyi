"""Type stubs of `tandem._native`, the compiled half of the package (the
Rust crate python/src/). The public API is re-exported by `tandem`."""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

#: DESIGN §6's log columns, in order (the authors' 18, then Tandem's 6).
LOG_COLUMNS: List[str]
#: A live trial's own ten columns (docs/trials.md).
TRIAL_COLUMNS: List[str]

class ValidationError(ValueError):
    """An input refused, worded as the server words it.

    `field`: the field by its place (``params.k1``, ``scenario_overrides.lever_m``,
    ``sensor_hz``; a bare name for a Controller's parameters); `rule`: the
    rule it broke; `run`: its index in a batch, else None.
    """

    field: str
    rule: str
    run: Optional[int]

class Controller:
    """DESIGN §3's admittance + barrier controller (tandem-core's
    `admittance::Controller`, what `tandem replay` steps), at rest.

    `params`: DESIGN §6 names laid over the paper's defaults, as
    `PATCH /api/params` lays a body; refused with ValidationError
    (``invalid `k1`: must be finite and > 0``).
    """

    def __init__(self, params: Optional[Dict[str, Any]] = None) -> None: ...
    def step(
        self,
        u_h: Sequence[float],
        f: Sequence[float],
        dt: float = 0.002,
    ) -> Dict[str, Any]:
        """One tick, DESIGN §3 steps 1–6: `u_h` = [f_x, f_y, τ_z] (N, N, N·m,
        body frame), `f` = [f_1, f_2, f_3, f_4] (N, compression positive),
        `dt` (s). Returns `v` (the command v_{k+1}), `u_h`, `u`, `power_w`,
        `zeta`, `f`, `f_m`, `w`, `dw_dfm`, `f_v`, `energy_j`, `pose`
        (tuples for the vectors), `barrier_violated`, `input_rejected`,
        `dt_s`. A non-finite input or a dt not finite and > 0 is refused as
        the loop refuses it: v = 0 and `input_rejected` True."""
        ...
    def set_params(self, params: Dict[str, Any]) -> None:
        """Lays `params` over the parameters in force, all or nothing,
        keeping v, E and the pose (the server's `PATCH /api/params`)."""
        ...
    def reset(self) -> None:
        """Back to rest: v = 0, E = 0, pose = 0; the parameters stay."""
        ...
    @property
    def params(self) -> Dict[str, Any]:
        """The parameters in force, every DESIGN §6 name."""
        ...
    @property
    def state(self) -> Dict[str, Any]:
        """`v` (m/s, m/s, rad/s), `energy_j` (J), `pose` (m, m, rad)."""
        ...

RawRun = Tuple[Dict[str, Any], Optional[List[np.ndarray]], Dict[str, Any], Dict[str, Any]]

def run(spec: Dict[str, Any], keep_log: bool = True) -> RawRun:
    """One run of a spec in `POST /api/experiments`'s JSON form:
    (metrics, log columns or None, scenario, params)."""
    ...

def run_batch(
    specs: Sequence[Dict[str, Any]], workers: Optional[int] = None, keep_log: bool = True
) -> List[RawRun]:
    """The runs of `specs` on `workers` threads, the GIL released, in order."""
    ...

def population(
    spec: Mapping[str, Any],
    n: int,
    params: Optional[Mapping[str, Any]] = None,
    bap: Optional[bool] = None,
    workers: Optional[int] = None,
    first: int = 0,
) -> Tuple[List[Tuple[str, np.ndarray]], Dict[str, Any]]:
    """People first .. first + n: the table, (name, array) in order, and its summary."""
    ...

def population_summary(
    detached: Sequence[bool], energy_j: Sequence[float], peak_force_n: Sequence[float]
) -> Dict[str, Any]:
    """The summary of a population table's columns."""
    ...

def read_log_columns(path: str) -> Tuple[List[str], List[np.ndarray]]:
    """A log CSV's DESIGN §6 columns: names and float64 arrays."""
    ...

def read_trial_columns(path: str) -> Tuple[List[str], List[Any]]:
    """A live trial CSV's 34 columns: names and arrays or lists."""
    ...

def read_trial_record(path: str) -> Dict[str, Any]:
    """`NAME.trial.json`, checked as the server's TrialRecord."""
    ...

def default_params() -> Dict[str, Any]:
    """The paper's parameters (DESIGN §3), every DESIGN §6 name."""
    ...

def default_scenario(kind: str) -> Dict[str, Any]:
    """The scenario "translate" or "arc" before any override."""
    ...
