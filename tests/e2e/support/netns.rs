//! DDS discovery on one machine. RTPS finds its peers by multicast
//! (SPDP to 239.255.0.1), and this machine's loopback has no MULTICAST
//! flag, so a test whose peers speak DDS runs in a network namespace of
//! its own where `lo` has it: the test binary runs itself again, that one
//! test alone, under `unshare --net` (with `--map-root-user` when not
//! root), after `ip link set lo up multicast on` and a route for
//! 224.0.0.0/4 on `lo`. Everything the test starts (`tandem`, the Python
//! peers) and its own HTTP client then share that namespace, and nothing
//! leaks onto the machine's network. Without `unshare` or `ip` the test
//! fails under `CI=true` and says SKIPPED loudly elsewhere.

use std::process::Command;

/// Set in the inner run.
const INSIDE: &str = "TANDEM_E2E_NETNS";

/// The namespace's set-up, then the test binary.
const SETUP: &str = "ip link set lo up && ip link set lo multicast on && \
    ip route add 224.0.0.0/4 dev lo && exec \"$0\" \"$@\"";

/// Whether the caller should run its body now: `true` inside the
/// namespace; `false` after the outer run has run `test` (its full path,
/// e.g. `dds::go2::walks`) in one and asserted it passed, or after a loud
/// skip.
pub fn inside(test: &str) -> bool {
    if std::env::var_os(INSIDE).is_some() {
        return true;
    }
    let exe = std::env::current_exe().expect("the test binary");
    let root = nix_is_root();
    let mut cmd = Command::new("unshare");
    if !root {
        cmd.arg("--map-root-user");
    }
    cmd.args(["--net", "sh", "-c", SETUP])
        .arg(&exe)
        .args([test, "--exact", "--nocapture", "--test-threads", "1"])
        .env(INSIDE, "1");
    match cmd.status() {
        Ok(status) => assert!(
            status.success(),
            "{test} in its network namespace: {status}"
        ),
        Err(e) => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "unshare could not run ({e}): the DDS tests need util-linux and iproute2"
            );
            eprintln!(
                "\n*** SKIPPED: {test}: unshare could not run ({e}); \
                 under CI=true this test fails ***\n"
            );
        }
    }
    false
}

fn nix_is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.trim_ascii() == b"0")
}
