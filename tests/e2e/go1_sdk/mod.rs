//! Unitree's official Go1 SDK (`unitree-legged-sdk`, its C++ `UDP`,
//! `HighCmd`, `HighState` and CRC as a cp311 wheel) as the peer of Tandem's
//! Go1 code, in both directions: the SDK as the client of `tandem
//! fake-go1`, and a robot built on the SDK driven by `tandem serve
//! --backend go1`. The Python halves live in `tests/go1_sdk/`; they run
//! with the project's venv (`target/pyenv`, where
//! `scripts/prerequisites.sh` installs the wheel). Without the wheel the
//! tests fail under `CI=true` and say SKIPPED loudly elsewhere.

mod client;
mod robot;

use std::path::PathBuf;
use std::process::Command;

use crate::support::{python, repo};

/// The project's Python, checked to import the SDK, or `None` after a loud
/// note (under `CI=true` a missing wheel fails the test).
pub fn sdk_python() -> Option<PathBuf> {
    let python = python()?;
    let imports = Command::new(&python)
        .args(["-c", "import unitree_legged_sdk.robot_interface"])
        .output()
        .is_ok_and(|o| o.status.success());
    if imports {
        return Some(python);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "unitree-legged-sdk is missing from target/pyenv: run scripts/prerequisites.sh"
    );
    eprintln!(
        "\n*** SKIPPED: unitree-legged-sdk is missing from target/pyenv \
         (scripts/prerequisites.sh installs it); under CI=true this test fails ***\n"
    );
    None
}

/// A script of `tests/go1_sdk/`.
pub fn script(name: &str) -> PathBuf {
    repo("tests/go1_sdk").join(name)
}
