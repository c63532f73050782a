//! The telemetry side of the fakes: a [`FakeFeed`] the test pushes
//! telemetry into (with an optional heartbeat, a stream that never goes
//! quiet), and [`synthetic_ticks`], a plausible run for tests and demos.
//! Every message is built from the `tandem_core` types the server writes.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};

use tandem_core::params::Params;
use tandem_core::protocol::state::Backend;
use tandem_core::telemetry::MAX_TICKS_PER_MESSAGE;

use super::{FeedEvent, TelemetryFeed};
use crate::model::telemetry::{Batch, Hello, Lagged, ServerMessage, TickRecord};

/// A telemetry feed the test fills; clones share one queue.
#[derive(Debug, Clone, Default)]
pub struct FakeFeed {
    queue: Arc<Mutex<VecDeque<FeedEvent>>>,
    reconnects: Arc<Mutex<Vec<String>>>,
    /// Sends an empty telemetry batch on every poll that finds nothing
    /// queued: a server whose stream never goes quiet (the banner calls a
    /// quiet one stale).
    heartbeat: Arc<std::sync::atomic::AtomicBool>,
}

impl FakeFeed {
    /// An open feed that has said hello (backend "sim").
    #[must_use]
    pub fn connected() -> Self {
        let feed = Self::default();
        feed.push(FeedEvent::Opened);
        feed.push(FeedEvent::Message(ServerMessage::Hello(Hello {
            schema_version: tandem_core::telemetry::SCHEMA_VERSION,
            backend: Backend::Sim,
            period_s: 0.002,
            max_ticks_per_message: MAX_TICKS_PER_MESSAGE,
            decimate_every: 1,
            params: Params::default(),
        })));
        feed
    }

    /// This feed with a heartbeat (see the field): telemetry keeps
    /// arriving, so what the app shows stays fresh.
    #[must_use]
    pub fn with_heartbeat(self) -> Self {
        self.heartbeat
            .store(true, std::sync::atomic::Ordering::Relaxed);
        self
    }

    /// Stops (or restarts) the heartbeat: the stream goes quiet.
    pub fn set_heartbeat(&self, on: bool) {
        self.heartbeat
            .store(on, std::sync::atomic::Ordering::Relaxed);
    }

    /// The reasons the app gave each time it asked for a reconnect.
    #[must_use]
    pub fn reconnects(&self) -> Vec<String> {
        self.reconnects
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Queues an event.
    pub fn push(&self, event: FeedEvent) {
        self.queue
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push_back(event);
    }

    /// Queues one batch of ticks, after a `lagged` note if `lost` > 0.
    pub fn push_ticks(&self, records: Vec<TickRecord>, lost: u64) {
        if lost > 0 {
            self.push(FeedEvent::Message(ServerMessage::Lagged(Lagged {
                lost_messages: lost,
                lost_messages_total: lost,
            })));
        }
        self.push(FeedEvent::Message(ServerMessage::Telemetry(Batch {
            records,
        })));
    }
}

impl TelemetryFeed for FakeFeed {
    fn poll(&mut self, out: &mut Vec<FeedEvent>) {
        let before = out.len();
        out.extend(
            self.queue
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .drain(..),
        );
        if out.len() == before && self.heartbeat.load(std::sync::atomic::Ordering::Relaxed) {
            out.push(FeedEvent::Message(ServerMessage::Telemetry(Batch {
                records: Vec::new(),
            })));
        }
    }

    /// Drops what was queued (the old socket's data) and reports the close,
    /// as the real feeds do.
    fn reconnect(&mut self, reason: &str) {
        self.reconnects
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(reason.to_owned());
        let mut queue = self.queue.lock().unwrap_or_else(PoisonError::into_inner);
        queue.clear();
        queue.push_back(FeedEvent::Closed {
            reason: reason.to_owned(),
            retry_in_s: 0.25,
        });
    }
}

/// `n` ticks of a plausible run from `t0_s` (2 ms apart): forces swinging
/// around −10 N, a slow forward walk, growing energy. For tests and demos.
#[must_use]
pub fn synthetic_ticks(t0_s: f64, n: usize) -> Vec<TickRecord> {
    (0..n)
        .map(|k| {
            let t = t0_s + k as f64 * 0.002;
            let s = (t * 2.0).sin();
            let f = [
                -10.0 + 8.0 * s,
                -12.0 - 6.0 * s,
                -9.0 + 4.0 * s,
                -11.0 - 7.0 * s,
            ];
            TickRecord {
                t,
                v: [0.3 + 0.1 * s, 0.05 * s, 0.2 * (t * 0.7).cos()],
                u_h: [8.0 + 3.0 * s, 1.0, 0.5 * s],
                f,
                f_m: 15.0 + 10.0 * s,
                w: 0.5 + 0.4 * s,
                dw_dfm: -0.3 - 0.25 * s,
                f_v: 0.8 * s,
                zeta: 0.55 + 0.45 * (t * 1.3).cos(),
                power: 3.0 * s + 1.0,
                energy: t * 1.5,
                pose: [0.3 * t, 0.05 * t, 0.1 * t],
                robot_pose: [0.3 * t, 0.05 * t, 0.1 * t],
                control: tandem_core::control::ControlMode::Running,
                ..TickRecord::default()
            }
        })
        .collect()
}
