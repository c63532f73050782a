//! `tandem export`: a recorded trial's log CSV with the columns asked for —
//! `authors` gives exactly the authors' 18 (DESIGN §6), in order, each cell's
//! text unchanged, for their MATLAB script `plot_Rest_Figures.m` (it names
//! 18 variables and fails on more); `all` the file as it is. Line by line:
//! an hour's trial is never held in memory.

use std::fs::File;
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_core::logs::columns::{ColumnSet, export_columns};

/// `--columns authors|all`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColumnsArg {
    /// The authors' 18 columns, in order (DESIGN §6).
    Authors,
    /// Every column, the file as it is.
    All,
}

impl From<ColumnsArg> for ColumnSet {
    fn from(c: ColumnsArg) -> Self {
        match c {
            ColumnsArg::Authors => Self::Authors,
            ColumnsArg::All => Self::All,
        }
    }
}

/// Arguments of `tandem export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The trial: `DIR/NAME` (its `DIR/NAME.csv` is read; a path ending in
    /// `.csv` is taken as the file itself).
    #[arg(long, value_name = "DIR/NAME")]
    pub trial: PathBuf,
    /// Which columns.
    #[arg(long, value_enum, default_value_t = ColumnsArg::Authors)]
    pub columns: ColumnsArg,
    /// Where to write the CSV (default: stdout).
    #[arg(long, value_name = "OUT.csv")]
    pub output: Option<PathBuf>,
}

/// `DIR/NAME` → `DIR/NAME.csv`; a path already ending in `.csv` as it is.
fn trial_csv(trial: &Path) -> PathBuf {
    if trial.extension().is_some_and(|e| e == "csv") {
        trial.to_path_buf()
    } else {
        let mut name = trial.as_os_str().to_owned();
        name.push(".csv");
        PathBuf::from(name)
    }
}

/// Writes the export and reports the rows on stderr.
///
/// # Errors
/// A missing or unreadable trial, a CSV without the authors' columns or with
/// a bad row (named), an output that is the input, or an unwritable output.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let input = trial_csv(&args.trial);
    let file = File::open(&input).with_context(|| format!("opening trial {}", input.display()))?;
    let set = ColumnSet::from(args.columns);
    match &args.output {
        Some(path) => {
            if let (Ok(a), Ok(b)) = (input.canonicalize(), path.canonicalize()) {
                anyhow::ensure!(
                    a != b,
                    "--output {} is the trial's own CSV: choose another file",
                    path.display()
                );
            }
            let out = File::create(path)
                .with_context(|| format!("creating output {}", path.display()))?;
            let mut out = BufWriter::new(out);
            let rows = export_columns(BufReader::new(file), set, &mut out)
                .with_context(|| format!("exporting {}", input.display()))?;
            out.flush()
                .with_context(|| format!("writing {}", path.display()))?;
            eprintln!(
                "exported {} of {} into {}",
                describe(set, rows),
                input.display(),
                path.display()
            );
        }
        None => {
            let stdout = std::io::stdout().lock();
            export_columns(BufReader::new(file), set, BufWriter::new(stdout))
                .with_context(|| format!("exporting {}", input.display()))?;
        }
    }
    Ok(())
}

fn describe(set: ColumnSet, rows: u64) -> String {
    match set {
        ColumnSet::Authors => format!("{rows} rows × the authors' 18 columns"),
        ColumnSet::All => "every column".to_owned(),
    }
}
