//! `tandem population`: a seeded population of simulated people (
//! `tandem_core::sim::population`), each run as `tandem sim` runs it, on
//! `--workers` threads; the per-person table as CSV to `--output`, the
//! summary (detachment rate with its 95 % Wilson interval, energy and peak
//! force spread) on stdout, as text or, with `--json`, one JSON object.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::num::NonZeroUsize;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context;
use clap::Args;
use tandem_core::params::{ParamsParseError, ParamsPatch};
use tandem_core::sim::population::{Person, PopulationSpec, expand};
use tandem_core::sim::population_table::{PopulationSummary, summarize, table, write_table_csv};
use tandem_core::sim::{Metrics, run_scenario};

use super::controller_args::OnOff;

/// Arguments of `tandem population`.
#[derive(Debug, Args)]
pub struct PopulationArgs {
    /// The population spec (JSON: `scenario`, `seed`, `scenario_overrides`,
    /// `draws`; docs/python.md, "Populations").
    #[arg(long, value_name = "pop.json")]
    pub spec: PathBuf,
    /// How many people to draw.
    #[arg(long, value_name = "N")]
    pub n: usize,
    /// JSON object with any DESIGN §6 parameter names, for every person.
    #[arg(long, value_name = "P.json")]
    pub params: Option<PathBuf>,
    /// Barrier artificial potential on or off (overrides the file).
    #[arg(long, value_enum)]
    pub bap: Option<OnOff>,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "W")]
    pub workers: Option<NonZeroUsize>,
    /// Where to write the per-person table (CSV).
    #[arg(long, value_name = "table.csv")]
    pub output: Option<PathBuf>,
    /// Print the summary as one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs every person on `workers` named threads sharing an atomic index
/// (the next person not yet taken); results in the people's order. Runs
/// are deterministic and independent, so the thread count changes nothing.
///
/// # Errors
/// A thread that could not start, or a run that failed (none: every run
/// was resolved by `expand`).
pub fn run_people(people: &[Person], workers: usize) -> anyhow::Result<Vec<Metrics>> {
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<anyhow::Result<Metrics>>>> =
        people.iter().map(|_| Mutex::new(None)).collect();
    let work = || {
        while let Some(p) = people.get(next.fetch_add(1, Ordering::Relaxed)) {
            let outcome = p
                .spec
                .resolve()
                .map_err(anyhow::Error::new)
                .and_then(|(s, params)| run_scenario(&s, params, |_, _| {}).map_err(Into::into));
            if let Ok(mut slot) = slots[p.person].lock() {
                *slot = Some(outcome);
            }
        }
    };
    std::thread::scope(|scope| {
        let handles = (0..workers.clamp(1, people.len().max(1)))
            .map(|w| {
                std::thread::Builder::new()
                    .name(format!("population-{w}"))
                    .spawn_scoped(scope, work)
            })
            .collect::<std::io::Result<Vec<_>>>()
            .context("starting the population's worker threads")?;
        for h in handles {
            // A worker panics only on a bug; its people are reported below.
            let _ = h.join();
        }
        Ok::<_, anyhow::Error>(())
    })?;
    slots
        .into_iter()
        .enumerate()
        .map(|(k, slot)| {
            slot.into_inner()
                .ok()
                .flatten()
                .with_context(|| format!("person {k}: its worker thread failed"))?
                .with_context(|| format!("person {k}"))
        })
        .collect()
}

/// The summary as text, one figure a line.
fn summary_text(s: &PopulationSummary) -> String {
    let [lo, hi] = s.detachment_ci95;
    let spread = |name: &str, unit: &str, x: &tandem_core::sim::population_table::Spread| {
        format!(
            "{name}: mean {:.4} {unit}, sd {:.4}, p5 {:.4}, p50 {:.4}, p95 {:.4}, max {:.4}\n",
            x.mean, x.sd, x.p5, x.p50, x.p95, x.max
        )
    };
    format!(
        "people: {}\ndetached: {} ({:.2} %, 95 % CI {:.2}–{:.2} %)\n{}{}",
        s.n,
        s.detached,
        100.0 * s.detachment_rate,
        100.0 * lo,
        100.0 * hi,
        spread("energy", "J", &s.energy_j),
        spread("peak force", "N", &s.peak_force_n),
    )
}

/// Expands the spec, runs the people, writes the table and the summary.
///
/// # Errors
/// An unreadable or invalid spec or parameter file (naming the file, the
/// field and the rule), or an unwritable output.
pub fn run(args: &PopulationArgs) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.spec)
        .with_context(|| format!("reading population spec {}", args.spec.display()))?;
    let spec: PopulationSpec = serde_json::from_str(&text)
        .with_context(|| format!("population spec {}", args.spec.display()))?;
    let params: ParamsPatch = match &args.params {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading parameter file {}", path.display()))?;
            serde_json::from_str(&text)
                .map_err(ParamsParseError::Json)
                .with_context(|| format!("parameter file {}", path.display()))?
        }
        None => ParamsPatch::default(),
    };
    let bap = args.bap.map(|b| b == OnOff::On);
    let people = expand(&spec, args.n, &params, bap).with_context(|| {
        format!(
            "population spec {} with --n {}",
            args.spec.display(),
            args.n
        )
    })?;
    let workers = args
        .workers
        .or_else(|| std::thread::available_parallelism().ok())
        .map_or(1, NonZeroUsize::get);
    let metrics = run_people(&people, workers)?;
    if let Some(path) = &args.output {
        let out = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        write_table_csv(&table(&people, &metrics), BufWriter::new(out))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let summary = summarize(&metrics).context("an empty population")?;
    let mut stdout = std::io::stdout().lock();
    if args.json {
        let json = serde_json::to_string(&summary).context("summary as JSON")?;
        writeln!(stdout, "{json}").context("writing the summary")?;
    } else {
        write!(stdout, "{}", summary_text(&summary)).context("writing the summary")?;
    }
    Ok(())
}
