//! Which `tandem` binary the benches serve (and draw the native console)
//! with. They run it as a child process rather than linking its code, so
//! one invocation can time an old build against a new one, and so this
//! crate never builds into the product. By default it is the `tandem`
//! beside this executable: cargo puts both in `target/<profile>/`, so
//! `cargo run --release -p tandem-dev` finds `target/release/tandem`. cargo
//! does not build it for `-p tandem-dev`, so a missing one is an error that
//! says how to build it, not a silent fallback to some other `tandem`.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// `given` (a `--bin PATH`), else the `tandem` beside this executable.
///
/// # Errors
/// No `--bin` and no `tandem` beside this executable.
pub fn tandem_bin(given: Option<&Path>) -> anyhow::Result<PathBuf> {
    if let Some(bin) = given {
        return Ok(bin.to_owned());
    }
    let exe = std::env::current_exe().context("this binary's path")?;
    beside(&exe)
}

/// The `tandem` in `exe`'s folder, if it is there.
fn beside(exe: &Path) -> anyhow::Result<PathBuf> {
    let bin = exe.with_file_name(format!("tandem{}", std::env::consts::EXE_SUFFIX));
    anyhow::ensure!(
        bin.is_file(),
        "no `tandem` beside {}: build it first (`cargo build`, or `cargo build --release` \
         for `cargo run --release -p tandem-dev`), or pass --bin PATH",
        exe.display()
    );
    Ok(bin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_tandem_beside_this_executable() {
        let dir = std::env::temp_dir().join(format!("tandem-bin-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch");
        let exe = dir.join("tandem-dev");
        let err = beside(&exe).expect_err("no tandem there yet");
        assert!(err.to_string().contains("--bin PATH"), "{err}");
        let bin = dir.join(format!("tandem{}", std::env::consts::EXE_SUFFIX));
        std::fs::write(&bin, b"").expect("a stand-in file");
        assert_eq!(beside(&exe).expect("found"), bin);
        let given = Path::new("/elsewhere/tandem");
        assert_eq!(tandem_bin(Some(given)).expect("given"), given);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
