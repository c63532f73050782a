"""Populations on Ray: the same people as `tandem.population`,
cut into chunks of consecutive people, each chunk a Ray task that calls
`tandem.population(..., first=a)` on one core, the chunks put back in
order and summarised by tandem-core's function. Person k does not depend
on how the population is cut, so the table equals the local one bit for
bit (python/tests/test_cluster.py).

Ray is optional: `import tandem` never imports it; this module imports it
when a function here is called.

    import tandem.cluster
    table = tandem.cluster.population(spec, 1000)                  # a local Ray
    table = tandem.cluster.population(spec, 1000, address="auto")  # a cluster
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Mapping, Optional

from ._population import Spec, _read_spec, population as _local_population, summarize

if TYPE_CHECKING:
    import pandas as pd


def _ray():
    try:
        import ray
    except ImportError as e:  # pragma: no cover - exercised without ray only
        raise ImportError(
            "tandem.cluster needs Ray: pip install 'ray==2.61.0' "
            "(scripts/python-requirements.txt)"
        ) from e
    return ray


def init(address: Optional[str] = None, num_cpus: Optional[int] = None) -> None:
    """Starts (or joins, with `address`) Ray unless it is already up. The
    workers run the driver's Python, so they import this `tandem`."""
    ray = _ray()
    if ray.is_initialized():
        return
    if address is None:
        ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    else:
        ray.init(address=address, log_to_driver=False)


def _chunk(spec, first, size, params, bap):
    # One core per task: Ray spreads the chunks, not threads within them.
    table = _local_population(spec, size, params=params, bap=bap, workers=1, first=first)
    return table


def chunks(n: int, chunk: int) -> List[tuple]:
    """(first, size) of consecutive chunks covering people 0 .. n."""
    return [(a, min(chunk, n - a)) for a in range(0, n, chunk)]


def population(
    spec: Spec,
    n: int,
    params: Optional[Mapping[str, Any]] = None,
    bap: Optional[bool] = None,
    chunk: Optional[int] = None,
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
) -> "pd.DataFrame":
    """`tandem.population(spec, n, params, bap)` computed by Ray tasks of
    `chunk` people each (default: n split in 4 per CPU Ray has), on the
    Ray of `address` (default: a local one, `num_cpus` CPUs). The same
    table and `.attrs["summary"]`, bit for bit."""
    import pandas as pd

    ray = _ray()
    init(address, num_cpus)
    spec = dict(_read_spec(spec))
    if chunk is None:
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        chunk = max(1, -(-n // (4 * cpus)))
    if chunk < 1:
        raise ValueError("invalid `chunk`: must be at least 1")
    task = ray.remote(num_cpus=1)(_chunk)
    spec_ref = ray.put(spec)
    parts = ray.get([task.remote(spec_ref, a, size, params, bap) for a, size in chunks(n, chunk)])
    table = pd.concat(parts, ignore_index=True)
    table.attrs["summary"] = summarize(table)
    return table
