//! Experiment batches: validated runs queued to a pool of named worker
//! threads (never the control thread), their progress and metrics, cancel.
//! Each run is `tandem_core::sim::run_scenario`, the same code as `tandem
//! sim`, so a batch run's metrics equal the CLI's bit for bit.

use std::collections::{BTreeMap, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;

use tandem_core::params::Params;
use tandem_core::protocol::experiments::PopulationReport;
use tandem_core::sim::population::PersonDraws;
use tandem_core::sim::population_table::summarize;
use tandem_core::sim::{Metrics, RunSpec, Scenario, run_scenario};
use thiserror::Error;

/// Most runs one batch may hold (bounds memory and queue time).
pub const MAX_RUNS_PER_BATCH: usize = 10_000;
/// Finished batches kept for download; older ones are forgotten first.
pub const RETAINED_BATCHES: usize = 256;

/// Why a batch was refused: the run index and the field, or the batch itself.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum BatchError {
    /// A run breaks a rule.
    #[error("run {run}: `{field}` {rule}")]
    Run {
        /// Index of the run in `runs`.
        run: usize,
        /// Path of the field inside the run.
        field: String,
        /// The rule it broke.
        rule: &'static str,
    },
    /// The batch as a whole breaks a rule (empty, too large).
    #[error("`runs` {rule}")]
    Batch {
        /// The rule it broke.
        rule: &'static str,
    },
}

/// The wire types of a batch report (`GET /api/experiments/{id}`) live in
/// the one contract.
pub use tandem_core::protocol::experiments::{BatchReport, BatchStatus, RunFailure, RunResult};

/// One batch: its resolved runs, what is claimed, what is done.
#[derive(Debug)]
struct Batch {
    id: String,
    runs: Vec<(Scenario, Params)>,
    /// The drawn people, for a batch submitted as a population.
    people: Option<Vec<PersonDraws>>,
    next: AtomicUsize,
    done: AtomicUsize,
    cancelled: AtomicBool,
    results: Mutex<Vec<Option<Result<Metrics, String>>>>,
}

impl Batch {
    /// Claims the next run index, if any is left and not cancelled.
    fn claim(&self) -> Option<usize> {
        if self.cancelled.load(Ordering::Acquire) {
            return None;
        }
        let k = self.next.fetch_add(1, Ordering::AcqRel);
        (k < self.runs.len()).then_some(k)
    }
}

#[derive(Debug, Default)]
struct Shared {
    queue: Mutex<VecDeque<Arc<Batch>>>,
    wake: Condvar,
    batches: Mutex<BTreeMap<u64, Arc<Batch>>>,
    next_id: AtomicU64,
    shutdown: AtomicBool,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A worker that panicked mid-run leaves plain data behind: keep serving.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The batch store and its worker pool. Dropping it stops the workers
/// after the runs they are executing.
#[derive(Debug)]
pub struct ExperimentStore {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
}

impl ExperimentStore {
    /// A store with `workers` threads (at least one).
    ///
    /// # Errors
    /// The OS refused to start a thread.
    pub fn new(workers: usize) -> std::io::Result<Self> {
        let shared = Arc::new(Shared::default());
        let workers = (0..workers.max(1))
            .map(|i| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("experiment-{i}"))
                    .spawn(move || worker(&shared))
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { shared, workers })
    }

    /// Validates every run, then queues the batch and returns its id.
    /// Nothing is queued if any run is invalid.
    ///
    /// # Errors
    /// The first invalid run with its field, or an empty or oversized batch.
    pub fn submit(&self, specs: &[RunSpec]) -> Result<String, BatchError> {
        self.submit_with_people(specs, None)
    }

    /// [`Self::submit`] for a population's runs (run k is person k): the
    /// report then carries the people and, when done, the summary.
    ///
    /// # Errors
    /// As [`Self::submit`].
    pub fn submit_with_people(
        &self,
        specs: &[RunSpec],
        people: Option<Vec<PersonDraws>>,
    ) -> Result<String, BatchError> {
        if specs.is_empty() {
            return Err(BatchError::Batch {
                rule: "must hold at least one run",
            });
        }
        if specs.len() > MAX_RUNS_PER_BATCH {
            return Err(BatchError::Batch {
                rule: "must hold at most 10000 runs",
            });
        }
        let runs = specs
            .iter()
            .enumerate()
            .map(|(run, s)| {
                s.resolve().map_err(|e| BatchError::Run {
                    run,
                    field: e.field,
                    rule: e.rule,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = self.shared.next_id.fetch_add(1, Ordering::Relaxed) + 1;
        let batch = Arc::new(Batch {
            id: format!("e{n}"),
            results: Mutex::new(vec![None; runs.len()]),
            runs,
            people,
            next: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            cancelled: AtomicBool::new(false),
        });
        {
            let mut all = lock(&self.shared.batches);
            all.insert(n, Arc::clone(&batch));
            while all.len() > RETAINED_BATCHES {
                all.pop_first();
            }
        }
        lock(&self.shared.queue).push_back(Arc::clone(&batch));
        self.shared.wake.notify_all();
        Ok(batch.id.clone())
    }

    fn find(&self, id: &str) -> Option<Arc<Batch>> {
        let n: u64 = id.strip_prefix('e')?.parse().ok()?;
        lock(&self.shared.batches).get(&n).cloned()
    }

    /// The report of batch `id`, if it is known.
    #[must_use]
    pub fn report(&self, id: &str) -> Option<BatchReport> {
        let b = self.find(id)?;
        let total = b.runs.len();
        let done = b.done.load(Ordering::Acquire);
        let results = lock(&b.results);
        let mut report = BatchReport {
            id: b.id.clone(),
            status: BatchStatus::Running,
            done,
            total,
            results: Vec::new(),
            errors: Vec::new(),
            population: None,
        };
        for (run, r) in results.iter().enumerate() {
            match r {
                Some(Ok(metrics)) => report.results.push(RunResult {
                    run,
                    metrics: *metrics,
                }),
                Some(Err(error)) => report.errors.push(RunFailure {
                    run,
                    error: error.clone(),
                }),
                None => {}
            }
        }
        if let Some(people) = &b.people {
            let complete = report.results.len() == total;
            let metrics: Vec<Metrics> = report.results.iter().map(|r| r.metrics).collect();
            report.population = Some(PopulationReport {
                people: people.clone(),
                summary: if complete { summarize(&metrics) } else { None },
            });
        }
        report.status = if b.cancelled.load(Ordering::Acquire) {
            BatchStatus::Cancelled
        } else if !report.errors.is_empty() && done == total {
            BatchStatus::Failed
        } else if done == total {
            BatchStatus::Done
        } else {
            BatchStatus::Running
        };
        Some(report)
    }

    /// Cancels batch `id`: no further run starts. False if unknown.
    pub fn cancel(&self, id: &str) -> bool {
        let Some(b) = self.find(id) else { return false };
        b.cancelled.store(true, Ordering::Release);
        true
    }

    /// The resolved inputs of run `k` of batch `id`, to regenerate its log
    /// (runs are deterministic, so the log is not kept in memory).
    #[must_use]
    pub fn run_inputs(&self, id: &str, k: usize) -> Option<(Scenario, Params)> {
        self.find(id)?.runs.get(k).copied()
    }
}

impl Drop for ExperimentStore {
    fn drop(&mut self) {
        self.shared.shutdown.store(true, Ordering::Release);
        self.shared.wake.notify_all();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

/// A worker: takes the front batch, claims runs until it is exhausted.
fn worker(shared: &Shared) {
    loop {
        let batch = {
            let mut queue = lock(&shared.queue);
            loop {
                if shared.shutdown.load(Ordering::Acquire) {
                    return;
                }
                match queue.front() {
                    Some(b)
                        if b.next.load(Ordering::Acquire) < b.runs.len()
                            && !b.cancelled.load(Ordering::Acquire) =>
                    {
                        break Arc::clone(b);
                    }
                    Some(_) => {
                        queue.pop_front();
                    }
                    None => {
                        queue = shared
                            .wake
                            .wait(queue)
                            .unwrap_or_else(PoisonError::into_inner);
                    }
                }
            }
        };
        while let Some(k) = batch.claim() {
            if shared.shutdown.load(Ordering::Acquire) {
                return;
            }
            let (scenario, params) = batch.runs[k];
            let outcome = run_scenario(&scenario, params, |_, _| {}).map_err(|e| e.to_string());
            lock(&batch.results)[k] = Some(outcome);
            batch.done.fetch_add(1, Ordering::AcqRel);
        }
    }
}

#[cfg(test)]
#[path = "store_tests.rs"]
mod tests;
