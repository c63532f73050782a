//! `_native.run_batch`: many runs on parallel threads, the GIL released,
//! results in the order given. Every run is resolved first, with the GIL,
//! so a bad run refuses the whole batch before anything runs (as `POST
//! /api/experiments` does, naming the run). Then `workers` named threads
//! share a work queue (an atomic index: the next free run), so a long run
//! never holds up the short ones behind it, and each writes only its own
//! result slot. Runs are deterministic and independent, so the results are
//! those of running each alone, bit for bit.

use std::num::NonZeroUsize;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PySequence};
use tandem_core::sim::SimError;

use crate::run::{Inputs, Output, execute, resolve, to_python};

/// The worker threads for `runs` runs when `asked` for (`workers=`): at
/// least 1 (`ValueError` for 0, naming the argument), one per core when not
/// asked, and never more than there are runs.
pub fn worker_count(asked: Option<usize>, runs: usize) -> PyResult<usize> {
    let workers = match asked {
        Some(0) => {
            return Err(PyValueError::new_err(
                "invalid `workers`: must be at least 1",
            ));
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, NonZeroUsize::get),
    };
    Ok(workers.min(runs.max(1)))
}

/// Runs every input on `workers` threads; results in input order.
pub fn run_all(inputs: &[Inputs], workers: usize, keep_log: bool) -> std::io::Result<Vec<Output>> {
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<Result<Output, SimError>>>> =
        inputs.iter().map(|_| Mutex::new(None)).collect();
    let work = || {
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            let Some(input) = inputs.get(k) else { break };
            let result = execute(input, keep_log);
            if let Ok(mut slot) = slots[k].lock() {
                *slot = Some(result);
            }
        }
    };
    std::thread::scope(|scope| {
        let handles = (0..workers)
            .map(|w| {
                std::thread::Builder::new()
                    .name(format!("tandem-batch-{w}"))
                    .spawn_scoped(scope, work)
            })
            .collect::<std::io::Result<Vec<_>>>()?;
        for handle in handles {
            // A worker only panics on a bug; its runs are then missing and
            // reported below.
            let _ = handle.join();
        }
        Ok::<_, std::io::Error>(())
    })?;
    slots
        .into_iter()
        .enumerate()
        .map(|(k, slot)| {
            let result = slot.into_inner().ok().flatten().ok_or_else(|| {
                std::io::Error::other(format!("run {k}: its worker thread failed"))
            })?;
            result.map_err(|e| std::io::Error::other(format!("run {k}: {e}")))
        })
        .collect()
}

/// `_native.run_batch(specs, workers, keep_log)`: the runs of `specs`
/// (each in `_native.run`'s form), in order.
///
/// # Errors
/// `ValidationError` naming the run and the field (nothing ran);
/// `TypeError` for a spec that is not a dict; `ValueError` for `workers`
/// < 1; `RuntimeError` if a thread could not start.
#[pyfunction]
#[pyo3(signature = (specs, workers = None, keep_log = true))]
pub fn run_batch<'py>(
    py: Python<'py>,
    specs: &Bound<'py, PySequence>,
    workers: Option<usize>,
    keep_log: bool,
) -> PyResult<Bound<'py, PyList>> {
    let mut inputs = Vec::with_capacity(specs.len()?);
    for (k, spec) in specs.try_iter()?.enumerate() {
        let spec = spec?;
        inputs.push(resolve(&spec)?.map_err(|e| e.in_run(k).into_err(py))?);
    }
    let workers = worker_count(workers, inputs.len())?;
    let outputs = py
        .detach(|| run_all(&inputs, workers, keep_log))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let results = PyList::empty(py);
    for (input, output) in inputs.iter().zip(outputs) {
        results.append(to_python(py, input, output)?)?;
    }
    Ok(results)
}
