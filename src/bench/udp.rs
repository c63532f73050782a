//! A benchmark of the Go1 link: UDP round-trip time to the (stand-in)
//! robot and the send-time jitter of HighCmd on a fixed-rate grid.
//!
//! Each period the loop sleeps to `SPIN_MARGIN` before the deadline, spins
//! to it, sends a HighCmd and records how late the send was; then it polls
//! the link (non-blocking) until the HighState comes back or the reply
//! window closes, and records the round trip. A period whose deadline has
//! already passed by a whole period is skipped and counted, never replayed
//! (DESIGN §2).

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::time::{Duration, Instant};

use serde::Serialize;
use tandem_core::go1::{HIGH_LEVEL_FLAG, HighCmd};

use tandem_server::links::go1_udp::{Go1Health, Go1Link, Go1LinkConfig};
use tandem_server::realtime::{RealtimeReport, make_current_thread_realtime};
use tandem_standins::fake_go1::{FakeGo1Config, FakeGo1Peer};

/// Sleep to this long before a deadline, then spin.
const SPIN_MARGIN: Duration = Duration::from_micros(200);

/// What to measure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UdpBenchConfig {
    /// How long to run.
    pub duration: Duration,
    /// Send rate, Hz (the control rate is 500).
    pub rate_hz: f64,
    /// The robot; `None` starts an in-process stand-in on loopback.
    pub robot_addr: Option<SocketAddr>,
    /// How long to wait for each reply, at most (less than a period).
    pub reply_window: Duration,
    /// SCHED_FIFO priority of the sending thread, as the control thread's
    /// (0: normal scheduling). The in-process stand-in runs one below.
    pub realtime_priority: u8,
}

impl Default for UdpBenchConfig {
    fn default() -> Self {
        Self {
            duration: Duration::from_secs(10),
            rate_hz: 500.0,
            robot_addr: None,
            reply_window: Duration::from_micros(1500),
            realtime_priority: 0,
        }
    }
}

/// Quantiles of a set of durations, µs.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Quantiles {
    /// Samples.
    pub count: usize,
    /// Median, µs.
    pub p50_us: f64,
    /// 99th percentile, µs.
    pub p99_us: f64,
    /// 99.9th percentile, µs.
    pub p999_us: f64,
    /// Largest, µs.
    pub max_us: f64,
}

impl Quantiles {
    /// Quantiles (nearest rank) of `samples_us`, which it sorts.
    #[must_use]
    pub fn of(samples_us: &mut [f64]) -> Self {
        if samples_us.is_empty() {
            return Self::default();
        }
        samples_us.sort_by(f64::total_cmp);
        let n = samples_us.len();
        let rank = |q: f64| {
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                clippy::cast_precision_loss
            )]
            let i = ((q * n as f64).ceil() as usize).clamp(1, n) - 1;
            samples_us[i]
        };
        Self {
            count: n,
            p50_us: rank(0.50),
            p99_us: rank(0.99),
            p999_us: rank(0.999),
            max_us: samples_us[n - 1],
        }
    }
}

/// What the benchmark measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UdpBenchReport {
    /// The rate asked for, Hz.
    pub rate_hz: f64,
    /// Periods run (sent or skipped).
    pub periods: u64,
    /// Periods skipped because the loop woke a whole period late.
    pub missed_periods: u64,
    /// Sends that got no reply within the window.
    pub replies_lost: u64,
    /// Send time minus scheduled time, µs.
    pub send_lateness: Quantiles,
    /// |interval between consecutive sends − period|, µs.
    pub send_interval_jitter: Quantiles,
    /// Send to HighState drained, µs.
    pub round_trip: Quantiles,
    /// The link's counters at the end.
    pub health: Go1Health,
    /// What real-time scheduling the sending thread got.
    pub realtime: RealtimeReport,
}

/// Runs the benchmark on a thread of its own (`udp-bench`, real-time if
/// asked and allowed).
///
/// # Errors
/// The stand-in or the link could not bind, or the rate is not > 0.
pub fn run(config: &UdpBenchConfig) -> std::io::Result<UdpBenchReport> {
    let config = *config;
    std::thread::Builder::new()
        .name("udp-bench".into())
        .spawn(move || {
            let realtime = make_current_thread_realtime(config.realtime_priority, false);
            run_here(&config).map(|r| UdpBenchReport { realtime, ..r })
        })?
        .join()
        .map_err(|_| std::io::Error::other("the bench thread panicked"))?
}

fn run_here(config: &UdpBenchConfig) -> std::io::Result<UdpBenchReport> {
    // 1/rate must be a Duration and the sample buffers sized for the run
    // must fit (`--rate-hz 1e-300` panicked, a huge rate would abort).
    if !(config.rate_hz.is_finite() && (1.0..=10_000.0).contains(&config.rate_hz)) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "rate_hz must be finite and within 1 … 10000 Hz",
        ));
    }
    let local_fake = match config.robot_addr {
        Some(_) => None,
        None => {
            // One below the sender, as a robot with its own CPU would answer;
            // a refusal only makes the stand-in slower (the report says so).
            let priority = config.realtime_priority.saturating_sub(1);
            Some(FakeGo1Peer::spawn_with_setup(
                FakeGo1Config::default(),
                None,
                move || {
                    if priority > 0 {
                        let _ = make_current_thread_realtime(priority, false);
                    }
                },
            )?)
        }
    };
    let robot_addr = config
        .robot_addr
        .or(local_fake.as_ref().map(FakeGo1Peer::local_addr))
        .unwrap_or(SocketAddr::from(([127, 0, 0, 1], 8082)));
    let mut link = Go1Link::bind(&Go1LinkConfig {
        robot_addr,
        // Loopback peers get a loopback socket; a real robot, every interface.
        bind_ip: if robot_addr.ip().is_loopback() {
            robot_addr.ip()
        } else {
            IpAddr::V4(Ipv4Addr::UNSPECIFIED)
        },
        local_port: 0,
        level_flag: HIGH_LEVEL_FLAG,
        ..Go1LinkConfig::default()
    })
    .map_err(std::io::Error::other)?;

    let period = Duration::from_secs_f64(1.0 / config.rate_hz);
    let expected = (config.duration.as_secs_f64() * config.rate_hz).ceil();
    let capacity = expected as usize + 1;
    let (mut lateness, mut intervals, mut rtts) = (
        Vec::with_capacity(capacity),
        Vec::with_capacity(capacity),
        Vec::with_capacity(capacity),
    );
    let (mut periods, mut missed, mut lost) = (0u64, 0u64, 0u64);
    let cmd = HighCmd::walk(0.0, 0.0, 0.0, HIGH_LEVEL_FLAG);
    let start = Instant::now() + period;
    let end = start + config.duration;
    let mut deadline = start;
    let mut last_send: Option<Instant> = None;
    while deadline < end {
        sleep_until(deadline);
        let now = Instant::now();
        if now >= deadline + period {
            // Woke a whole period late: skip to the grid point just passed.
            let behind = (now - deadline).as_nanos() / period.as_nanos().max(1);
            let skipped = u32::try_from(behind).unwrap_or(u32::MAX);
            missed += u64::from(skipped);
            periods += u64::from(skipped);
            deadline += period * skipped;
        }
        link.drain(now); // a late reply from last period is not this one's
        let sent_at = Instant::now();
        link.send(&cmd);
        lateness.push(micros(sent_at.saturating_duration_since(deadline)));
        if let Some(prev) = last_send {
            let interval = micros(sent_at - prev);
            intervals.push((interval - micros(period)).abs());
        }
        last_send = Some(sent_at);
        match wait_reply(&mut link, sent_at, config.reply_window) {
            Some(rtt) => rtts.push(micros(rtt)),
            None => lost += 1,
        }
        periods += 1;
        deadline += period;
    }
    Ok(UdpBenchReport {
        rate_hz: config.rate_hz,
        periods,
        missed_periods: missed,
        replies_lost: lost,
        send_lateness: Quantiles::of(&mut lateness),
        send_interval_jitter: Quantiles::of(&mut intervals),
        round_trip: Quantiles::of(&mut rtts),
        health: link.health(Instant::now()),
        realtime: RealtimeReport::default(),
    })
}

/// Polls the link until a good HighState arrives or `window` passes.
fn wait_reply(link: &mut Go1Link, sent_at: Instant, window: Duration) -> Option<Duration> {
    loop {
        let now = Instant::now();
        if link.drain(now).good > 0 {
            return Some(now - sent_at);
        }
        if now - sent_at >= window {
            return None;
        }
        std::hint::spin_loop();
    }
}

/// Sleeps to `SPIN_MARGIN` before `deadline`, then spins to it.
pub(crate) fn sleep_until(deadline: Instant) {
    let now = Instant::now();
    if let Some(ahead) = deadline.checked_duration_since(now)
        && ahead > SPIN_MARGIN
    {
        std::thread::sleep(ahead - SPIN_MARGIN);
    }
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_use_nearest_rank() {
        let mut xs: Vec<f64> = (1..=1000).map(f64::from).collect();
        let q = Quantiles::of(&mut xs);
        assert_eq!(q.count, 1000);
        assert!((q.p50_us - 500.0).abs() < 1e-9);
        assert!((q.p99_us - 990.0).abs() < 1e-9);
        assert!((q.p999_us - 999.0).abs() < 1e-9);
        assert!((q.max_us - 1000.0).abs() < 1e-9);
        assert_eq!(Quantiles::of(&mut []), Quantiles::default());
    }

    #[test]
    fn a_short_run_against_the_stand_in_gets_replies() {
        let report = run(&UdpBenchConfig {
            duration: Duration::from_millis(300),
            ..UdpBenchConfig::default()
        })
        .expect("bench");
        // Loose bounds: CI machines are loaded; the point is that it runs.
        assert!(report.periods >= 140, "{report:?}");
        let sent = report.periods - report.missed_periods;
        assert_eq!(report.round_trip.count as u64 + report.replies_lost, sent);
        assert!(report.round_trip.count > 0, "{report:?}");
        assert_eq!(report.health.crc_errors, 0);
    }
}
