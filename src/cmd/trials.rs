//! `tandem trials repair PATH… [--json]`: finishes the MCAP of every trial
//! whose server died before closing it (SIGKILL, power loss), so the
//! official readers' default path reads every message it holds. A PATH is
//! a recordings folder (every unfinished `*.mcap` in it) or one `.mcap`
//! file. A file a running server is still writing is locked and left
//! alone. `tandem serve` does the same for its recordings folder at start.
//! See `tandem_server::recorder::repair`.

use std::path::PathBuf;

use anyhow::bail;
use clap::{Args, Subcommand};
use serde_json::json;
use tandem_server::recorder::repair::{RepairOutcome, repair, unfinished_in};

/// `tandem trials …`.
#[derive(Debug, Args)]
pub struct TrialsArgs {
    #[command(subcommand)]
    what: TrialsCommand,
}

#[derive(Debug, Subcommand)]
enum TrialsCommand {
    /// Finish unfinished trial MCAPs (a folder's, or the files named).
    Repair(RepairArgs),
}

#[derive(Debug, Args)]
struct RepairArgs {
    /// Recordings folders or `.mcap` files.
    #[arg(required = true, value_name = "PATH")]
    paths: Vec<PathBuf>,
    /// One JSON object per file on stdout instead of a line of text.
    #[arg(long)]
    json: bool,
}

/// Runs the subcommand.
///
/// # Errors
/// A path that is neither a folder nor an `.mcap` file, or a file that
/// could not be repaired (after every other file was tried).
pub fn run(args: &TrialsArgs) -> anyhow::Result<()> {
    let TrialsCommand::Repair(a) = &args.what;
    let mut files = Vec::new();
    for p in &a.paths {
        if p.is_dir() {
            files.extend(unfinished_in(p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?);
        } else if p.extension().is_some_and(|e| e == "mcap") {
            files.push(p.clone());
        } else {
            bail!(
                "{}: neither a recordings folder nor an .mcap file",
                p.display()
            );
        }
    }
    let mut failed = 0;
    for f in &files {
        let (outcome, line) = match repair(f) {
            Ok(RepairOutcome::Complete) => ("complete", "already finished".to_owned()),
            Ok(RepairOutcome::InUse) => (
                "in_use",
                "a running server is writing it; left alone".to_owned(),
            ),
            Ok(RepairOutcome::Repaired(r)) => {
                if a.json {
                    println!(
                        "{}",
                        json!({"file": f, "outcome": "repaired", "messages": r.messages,
                               "from_open_chunk": r.from_open_chunk, "dropped_bytes": r.dropped_bytes})
                    );
                } else {
                    println!(
                        "{}: repaired: {} messages ({} from the chunk open at the end), {} trailing bytes dropped",
                        f.display(),
                        r.messages,
                        r.from_open_chunk,
                        r.dropped_bytes
                    );
                }
                continue;
            }
            Err(e) => {
                failed += 1;
                ("failed", e.to_string())
            }
        };
        if a.json {
            println!("{}", json!({"file": f, "outcome": outcome, "detail": line}));
        } else {
            println!("{}: {line}", f.display());
        }
    }
    if files.is_empty() && !a.json {
        println!("nothing to repair");
    }
    if failed > 0 {
        bail!("{failed} of {} files could not be repaired", files.len());
    }
    Ok(())
}
