//! The HTTP side's resource limits: the validated `[server]` settings
//! ([`HttpConfig`], from `crate::config`), the
//! descriptor limit (raised to the hard limit at start) and the cap on
//! connections derived from it, and the TCP options set on every accepted
//! socket (an e-stop must always get in).

use std::time::Duration;

use nix::sys::resource::{Resource, getrlimit, setrlimit};
use socket2::{SockRef, TcpKeepalive};

pub use crate::config::HttpConfig;

/// Descriptors kept out of the connection cap for everything else the
/// process opens: the robot and sensor links, the recorder's trial files,
/// experiment outputs, the runtime's own (epoll, eventfd), and the
/// connections still closing past the cap
/// ([`super::registry::EVICTION_SLACK`]).
pub const DESCRIPTOR_RESERVE: u64 = 64;

/// The descriptor limit before and after raising it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DescriptorLimit {
    /// The soft limit the process started with.
    pub soft_before: u64,
    /// The soft limit now.
    pub soft: u64,
    /// The hard limit.
    pub hard: u64,
}

/// Linux refuses an infinite RLIMIT_NOFILE; `fs.nr_open` defaults to this.
const NR_OPEN_DEFAULT: u64 = 1 << 20;

/// Raises RLIMIT_NOFILE's soft limit to the hard one (a common soft limit
/// of 1024 is what 1,100 idle clients exhausted).
///
/// # Errors
/// The limit could not be read. A refused raise is not an error: the
/// limit is reported as it stays.
pub fn raise_descriptor_limit() -> std::io::Result<DescriptorLimit> {
    // rlim_t is u64 on Linux.
    let (soft, hard): (u64, u64) =
        getrlimit(Resource::RLIMIT_NOFILE).map_err(std::io::Error::from)?;
    let target = if hard == nix::sys::resource::RLIM_INFINITY {
        NR_OPEN_DEFAULT.max(soft)
    } else {
        hard
    };
    let raised = target > soft && setrlimit(Resource::RLIMIT_NOFILE, target, hard).is_ok();
    Ok(DescriptorLimit {
        soft_before: soft,
        soft: if raised { target } else { soft },
        hard,
    })
}

/// The cap on open connections: the configured maximum, but always
/// [`DESCRIPTOR_RESERVE`] below the descriptor limit.
#[must_use]
pub fn connection_cap(max_connections: usize, descriptor_soft_limit: u64) -> usize {
    let room = descriptor_soft_limit
        .saturating_sub(DESCRIPTOR_RESERVE)
        .max(1);
    usize::try_from(room).map_or(max_connections, |room| max_connections.min(room))
}

/// TCP options of an accepted socket: no Nagle delay (telemetry is many
/// small frames; Nagle against delayed ACKs held some ~40 ms), and
/// keepalive probes plus a user timeout, so a peer that vanished without a
/// FIN (a half-open connection) is found and closed even while the server
/// has data in flight to it.
pub fn tune_socket(tcp: &tokio::net::TcpStream, keepalive: Duration) {
    if let Err(e) = tcp.set_nodelay(true) {
        tracing::debug!("TCP_NODELAY refused: {e}");
    }
    let sock = SockRef::from(tcp);
    let interval = (keepalive / 3).max(Duration::from_secs(1));
    let params = TcpKeepalive::new()
        .with_time(keepalive)
        .with_interval(interval)
        .with_retries(3);
    if let Err(e) = sock.set_tcp_keepalive(&params) {
        tracing::debug!("TCP keepalive refused: {e}");
    }
    if let Err(e) = sock.set_tcp_user_timeout(Some(keepalive + interval * 3)) {
        tracing::debug!("TCP_USER_TIMEOUT refused: {e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cap_stays_below_the_descriptor_limit() {
        assert_eq!(connection_cap(1024, 1024), 960);
        assert_eq!(connection_cap(1024, 20_000), 1024);
        assert_eq!(connection_cap(1024, 10), 1);
        assert_eq!(connection_cap(5000, u64::MAX), 5000);
    }

    #[test]
    fn the_soft_limit_is_raised_to_the_hard_one() {
        let limit = raise_descriptor_limit().expect("getrlimit");
        assert!(limit.soft >= limit.soft_before);
        assert!(limit.soft <= limit.hard);
        let (soft, _) = getrlimit(Resource::RLIMIT_NOFILE).expect("getrlimit");
        assert_eq!(soft, limit.soft);
    }
}
