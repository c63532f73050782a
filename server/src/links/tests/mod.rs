//! Link-level tests over real loopback UDP, DDS on this machine and real
//! ptys (nothing mocked).

use std::time::{Duration, Instant};

mod go1_link;
mod go2_link;
mod mighty_link;

/// Polls `cond` every millisecond until it holds; panics after `timeout`.
fn wait_until(timeout: Duration, mut cond: impl FnMut() -> bool) {
    let end = Instant::now() + timeout;
    while !cond() {
        assert!(Instant::now() < end, "condition not met within {timeout:?}");
        std::thread::sleep(Duration::from_millis(1));
    }
}
