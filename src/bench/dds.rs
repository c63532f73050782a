//! State-to-command latency through each robot link, as the control
//! thread meets it: from a robot state's arrival to the command that
//! answers it leaving, on a 500 Hz grid like the loop's.
//!
//! - Go2 (DDS): the real [`Go2Link`] against an in-process `fake-go2`
//!   stand-in on a domain of its own. A state arrives on the `go2-dds`
//!   thread, waits in the ring for the next tick's drain, the tick's Move
//!   goes back through the command ring, and the DDS thread times it when
//!   it publishes that Move (`Go2Link::take_latencies`). The stand-in
//!   publishes at 487 Hz, so the arrivals sweep the tick's phases.
//! - Go1 (UDP): the real [`Go1Link`] against an in-process `fake-go1`,
//!   which answers each HighCmd with a HighState. The bench stamps the
//!   HighState's arrival (polling for it, which the loop does not), and
//!   the next tick's HighCmd answers it: its latency is that wait.
//!
//! Every Move and HighCmd sent is zero: the bench measures the path, and
//! moves nothing even if a robot shared the domain.

use std::time::{Duration, Instant};

use serde::Serialize;
use tandem_core::go1::{HIGH_LEVEL_FLAG, HighCmd};
use tandem_server::links::go1_udp::{Go1Link, Go1LinkConfig};
use tandem_server::links::go2::{Go2Command, Go2Link, Go2LinkConfig};
use tandem_standins::fake_go1::{FakeGo1Config, FakeGo1Peer};
use tandem_standins::fake_go2::{FakeGo2Config, FakeGo2Peer};

use super::udp::{Quantiles, sleep_until};

/// The loop's period.
const PERIOD: Duration = Duration::from_millis(2);
/// The stand-in Go2's state rate: not a multiple of the loop's 500 Hz, so
/// the states' arrivals sweep every phase of the tick. At 500 Hz the two
/// grids keep one offset for a whole run, and the median is wherever that
/// offset fell (0.3 ms in one run, 1.9 ms in the next).
const GO2_STATE_HZ: f64 = 487.0;

/// What one link measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkLatency {
    /// State → command, µs.
    pub state_to_command: Quantiles,
    /// States taken per second.
    pub state_hz: f64,
}

/// Both links' figures from one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DdsBenchReport {
    /// Seconds per link.
    pub seconds: f64,
    /// The Go2 over DDS (sample received → Move published).
    pub go2_dds: LinkLatency,
    /// The Go1 over UDP (HighState drained → HighCmd sent).
    pub go1_udp: LinkLatency,
}

fn micros(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

/// Runs the Go2 link, then the Go1 link, each for `duration`.
///
/// # Errors
/// A stand-in or a link could not start, or no state came within 10 s.
pub fn run(duration: Duration, domain: u16) -> std::io::Result<DdsBenchReport> {
    Ok(DdsBenchReport {
        seconds: duration.as_secs_f64(),
        go2_dds: go2(duration, domain)?,
        go1_udp: go1(duration)?,
    })
}

fn go2(duration: Duration, domain: u16) -> std::io::Result<LinkLatency> {
    let _robot = FakeGo2Peer::spawn(
        &FakeGo2Config {
            domain,
            rate_hz: GO2_STATE_HZ,
            ..FakeGo2Config::default()
        },
        None,
    )
    .map_err(std::io::Error::other)?;
    let mut link = Go2Link::open(&Go2LinkConfig {
        domain,
        interface: None,
    })
    .map_err(std::io::Error::other)?;
    let found = Instant::now() + Duration::from_secs(10);
    while link.latest().is_none() {
        if Instant::now() > found {
            return Err(std::io::Error::other(
                "no Go2 state within 10 s (discovery?)",
            ));
        }
        link.drain();
        std::thread::sleep(PERIOD);
    }
    let mut samples = Vec::with_capacity(8192);
    let states_before = link.health().report().states;
    let start = Instant::now();
    let mut deadline = start;
    while deadline < start + duration {
        sleep_until(deadline);
        link.drain();
        link.send(Go2Command::Move([0.0; 3]));
        link.take_latencies(&mut samples);
        deadline += PERIOD;
    }
    std::thread::sleep(Duration::from_millis(10));
    link.take_latencies(&mut samples);
    let states = link.health().report().states - states_before;
    let mut us: Vec<f64> = samples.into_iter().map(micros).collect();
    Ok(LinkLatency {
        state_to_command: Quantiles::of(&mut us),
        // a count far below 2^52
        state_hz: states as f64 / start.elapsed().as_secs_f64(),
    })
}

fn go1(duration: Duration) -> std::io::Result<LinkLatency> {
    let robot = FakeGo1Peer::spawn(FakeGo1Config::default(), None)?;
    let mut link = Go1Link::bind(&Go1LinkConfig {
        robot_addr: robot.local_addr(),
        bind_ip: [127, 0, 0, 1].into(),
        local_port: 0,
        level_flag: HIGH_LEVEL_FLAG,
        ..Go1LinkConfig::default()
    })
    .map_err(std::io::Error::other)?;
    let cmd = HighCmd::walk(0.0, 0.0, 0.0, HIGH_LEVEL_FLAG);
    let mut us = Vec::with_capacity(8192);
    let mut good = 0;
    let mut arrived: Option<Instant> = None;
    let start = Instant::now();
    let mut deadline = start;
    while deadline < start + duration {
        sleep_until(deadline);
        // The tick: the state that came since the last one is answered now.
        link.drain(Instant::now());
        link.send(&cmd);
        if let Some(at) = arrived.take() {
            us.push(micros(at.elapsed()));
        }
        // The loop does not wait for the reply; the bench does, only to
        // stamp its arrival (the HighState has no time of its own).
        let window = Instant::now() + PERIOD.mul_f64(0.75);
        while Instant::now() < window {
            if link.drain(Instant::now()).good > 0 {
                arrived = Some(Instant::now());
                good += 1;
                break;
            }
            std::hint::spin_loop();
        }
        deadline += PERIOD;
    }
    Ok(LinkLatency {
        state_to_command: Quantiles::of(&mut us),
        // a count far below 2^52
        state_hz: f64::from(good) / start.elapsed().as_secs_f64(),
    })
}
