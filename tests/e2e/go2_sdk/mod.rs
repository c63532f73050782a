//! Unitree's official Go2 SDK (`unitree_sdk2py`, its IDL, rpc client and
//! server, channels, on the CycloneDDS wheel) as the peer of Tandem's Go2
//! code: the SDK's encoding against Tandem's byte for byte ([`wire`]), a
//! Go2 built on the SDK driven by `tandem serve --backend go2`
//! ([`robot`]), and the SDK's `SportClient` driving `tandem fake-go2`
//! ([`client`]). The Python halves live in `tests/dds/`; they run with the
//! project's venv (`target/pyenv`, where `scripts/prerequisites.sh`
//! installs the SDK on the CycloneDDS wheel). The DDS tests run in a
//! network namespace of their own ([`crate::support::netns`]). Without
//! the SDK the tests fail under `CI=true` and say SKIPPED loudly
//! elsewhere.

mod client;
mod robot;
mod sdk_go2;
mod stops;
mod wire;

use std::path::PathBuf;
use std::process::Command;

use crate::support::{python, repo};

/// The project's Python, checked to import the SDK, or `None` after a loud
/// note (under `CI=true` a missing SDK fails the test).
pub fn sdk2_python() -> Option<PathBuf> {
    let python = python()?;
    let imports = Command::new(&python)
        .current_dir(repo("tests/dds"))
        .args([
            "-c",
            "import unitree; import unitree_sdk2py.go2.sport.sport_client, cyclonedds.domain",
        ])
        .output()
        .is_ok_and(|o| o.status.success());
    if imports {
        return Some(python);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "unitree_sdk2py or cyclonedds is missing from target/pyenv: run scripts/prerequisites.sh"
    );
    eprintln!(
        "\n*** SKIPPED: unitree_sdk2py or cyclonedds is missing from target/pyenv \
         (scripts/prerequisites.sh installs them); under CI=true this test fails ***\n"
    );
    None
}

/// A script of `tests/dds/`.
pub fn script(name: &str) -> PathBuf {
    repo("tests/dds").join(name)
}
