//! Helpers shared by the end-to-end tests: a scratch directory, running the
//! binary, and reading log CSVs by column name; a running server, HTTP and
//! telemetry in the submodules.

pub mod child;
pub mod http;
pub mod netns;
pub mod served;
pub mod ws;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Mutex, MutexGuard};

/// Taken by the tests that load the machine for many seconds or measure
/// rates and lateness (the Foxglove load and rate tests, the 10 s
/// calibration drive, the concurrent BAP fits), so that on 2 cores they do
/// not overlap one another:
/// a CI run once had the 10 s drive and the 40-client load test together,
/// and both missed their figures.
pub fn heavy() -> MutexGuard<'static, ()> {
    static HEAVY: Mutex<()> = Mutex::new(());
    HEAVY
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// The binary under test: this build's, or the one `TANDEM_E2E_BIN` names
/// (to run the suite against another build, e.g. to show that a
/// regression test fails on the commit before its fix).
pub fn tandem() -> Command {
    Command::new(
        std::env::var_os("TANDEM_E2E_BIN").unwrap_or_else(|| env!("CARGO_BIN_EXE_tandem").into()),
    )
}

/// A fresh scratch directory under the target dir, removed on drop.
pub struct Scratch(PathBuf);

impl Scratch {
    pub fn new(name: &str) -> Self {
        let dir =
            Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch dir");
        Self(dir)
    }

    pub fn path(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs a command, returning its output (whatever the exit status).
pub fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("spawn")
}

/// The repository root (where the fixtures live).
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The live trial CSV's text columns (tandem_core::trial::log): read as NaN.
const TEXT_COLUMNS: [&str; 5] = ["mode", "fault", "verdict", "sensor_link", "robot_link"];

/// A CSV read as a header and rows of numbers (the text columns of a live
/// trial as NaN; any other cell must be a number).
pub struct Csv {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Csv {
    pub fn read(path: &Path) -> Self {
        let text = std::fs::read_to_string(path).expect("read csv");
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .expect("header")
            .split(',')
            .map(|h| h.trim().to_owned())
            .collect();
        let text_column: Vec<bool> = header
            .iter()
            .map(|h| TEXT_COLUMNS.contains(&h.as_str()))
            .collect();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                l.split(',')
                    .enumerate()
                    .map(|(i, c)| match c.trim().parse() {
                        Ok(x) => x,
                        Err(_) if text_column.get(i) == Some(&true) => f64::NAN,
                        Err(_) => panic!("not a number: {c:?} in {l}"),
                    })
                    .collect()
            })
            .collect();
        Self { header, rows }
    }

    pub fn column(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[i]).collect()
    }
}

/// Node.js with the Foxglove reference client installed
/// (`tests/foxglove/node_modules`, `npm ci` in scripts/prerequisites.sh):
/// the directory to run `node client.cjs` in, or `None` after a loud note
/// where either is missing and this is not CI (under `CI=true` it fails).
pub fn foxglove_client() -> Option<PathBuf> {
    let dir = repo("tests/foxglove");
    let node = Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    let installed = dir.join("node_modules/@foxglove/ws-protocol").exists();
    if node && installed {
        return Some(dir);
    }
    let missing = if node {
        "tests/foxglove/node_modules"
    } else {
        "node"
    };
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{missing} is missing: run scripts/prerequisites.sh"
    );
    eprintln!(
        "\n*** SKIPPED: {missing} is missing (scripts/prerequisites.sh installs it); under CI=true this test fails ***\n"
    );
    None
}

/// The project's Python (`target/pyenv`, with `mcap` and pandas from
/// `scripts/python-requirements.txt`), or `None` after a loud note where it
/// is missing and this is not CI (under `CI=true` a missing venv fails).
pub fn python() -> Option<PathBuf> {
    let python = repo("target/pyenv/bin/python");
    if python.exists() {
        return Some(python);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{} is missing: run scripts/prerequisites.sh",
        python.display()
    );
    eprintln!(
        "\n*** SKIPPED: {} is missing (scripts/prerequisites.sh makes it); \
         under CI=true this test fails ***\n",
        python.display()
    );
    None
}

/// The `trial` metadata record of a finished trial's MCAP at `path` (the
/// trial's labels, kind and shadow flag, as the recorder wrote them).
pub fn mcap_trial_metadata(path: &std::path::Path) -> std::collections::BTreeMap<String, String> {
    let mcap = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let summary = mcap::Summary::read(&mcap)
        .expect("summary")
        .expect("finished");
    let meta = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == "trial")
        .expect("trial metadata");
    mcap::read::metadata(&mcap, meta)
        .expect("metadata")
        .metadata
}
