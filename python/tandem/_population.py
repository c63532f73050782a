"""`tandem.population`: a seeded population of simulated people.

The spec is expanded by tandem-core (`sim::population::expand`, the code of
`tandem population` and of `POST /api/experiments {"population": …}`) and
its people run on the batch's threads with the GIL released, so the table
here is the CLI's `--output` CSV bit for bit (docs/python.md,
"Populations").
"""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING, Any, Mapping, Optional, Union

from . import _native

if TYPE_CHECKING:
    import pandas as pd

Spec = Union[Mapping[str, Any], str, "os.PathLike[str]"]


def _read_spec(spec: Spec) -> Mapping[str, Any]:
    if isinstance(spec, (str, os.PathLike)):
        with open(spec, encoding="utf-8") as f:
            return json.load(f)
    return spec


def population(
    spec: Spec,
    n: int,
    params: Optional[Mapping[str, Any]] = None,
    bap: Optional[bool] = None,
    workers: Optional[int] = None,
    first: int = 0,
) -> "pd.DataFrame":
    """Simulates `n` people drawn from `spec` (a dict, or a path to its JSON).

    Args:
        spec: `scenario`, `seed`, `scenario_overrides`, `draws` (one
            distribution per drawable field: `{"fixed": x}`, `{"uniform":
            {"lo", "hi"}}`, `{"normal": {"mean", "sd", "lo"?, "hi"?}}`,
            `{"log_uniform": {"lo", "hi"}}`, `{"choice": [..]}`).
        n: People to draw (person k is the same for every n).
        params: DESIGN §6 names over the paper's defaults, for everyone
            (`--params`).
        bap: The barrier on or off (`--bap`); wins over `params["bap"]`.
        workers: Threads (default: one per core).
        first: The index of the first person: people `first .. first + n`
            are the same as those rows of a larger population, so chunks
            run apart (`tandem.cluster`) concatenate to it bit for bit.

    Returns:
        One row per person: `person`, the 8 drawable values, then the
        metrics of `tandem sim` flattened (`effort.peak_force_n`,
        `final_pose.0`), float64 (a `null` metric is NaN), int64 or bool.
        `.attrs["summary"]`: `n`, `detached`, `detachment_rate`,
        `detachment_ci95` (Wilson), and `energy_j`, `peak_force_n` as
        `mean`, `sd`, `min`, `p5`, `p50`, `p95`, `max`.

    Raises:
        ValidationError: a field of the spec, `n` or `params` breaks its
            rule (named as `tandem population` names it).
    """
    import pandas as pd

    columns, summary = _native.population(_read_spec(spec), n, params, bap, workers, first)
    frame = pd.DataFrame({name: values for name, values in columns})
    frame.attrs["summary"] = summary
    return frame


def summarize(table: "pd.DataFrame") -> dict:
    """The summary of a population table (the `detached`, `energy_j` and
    `effort.peak_force_n` columns, people in order), by tandem-core's
    function: a table concatenated from chunks gets the whole one's."""
    return _native.population_summary(
        [bool(x) for x in table["detached"]],
        [float(x) for x in table["energy_j"]],
        [float(x) for x in table["effort.peak_force_n"]],
    )
