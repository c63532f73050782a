//! What the dashboard tests need from outside Rust (Chromium, Xvfb, a
//! software GL driver): found, or skipped loudly outside CI, and where they
//! leave their screenshots.

/// Whether a test that needs `what` should run: present, or absent outside
/// CI (skipped, loudly). In CI (`CI=true`) a missing tool fails the test.
pub fn required(what: &str, present: bool) -> bool {
    if present {
        return true;
    }
    let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
    assert!(
        !ci,
        "{what} is missing and CI=true: scripts/prerequisites.sh installs it"
    );
    eprintln!(
        "\n*** SKIPPED: {what} is not installed (scripts/prerequisites.sh installs it) ***\n"
    );
    false
}

/// Where the dashboard tests leave their screenshots for a person to see.
pub fn screenshot_dir() -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("screenshots");
    std::fs::create_dir_all(&dir).expect("screenshot dir");
    dir
}
