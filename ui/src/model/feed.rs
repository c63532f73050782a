//! The telemetry connection as the status panel tells it: connected or
//! not, reconnect attempts, the server restarting, and every telemetry
//! message lost on the way (dropped by the server for a slow client, or
//! here when the app fell behind).

use crate::model::telemetry::{Hello, ServerMessage};

/// What the telemetry connection reports. Defined here, with what reads
/// it, so the model needs nothing of the transports that produce it
/// (`api`'s `TelemetryFeed`).
#[derive(Debug, Clone, PartialEq)]
pub enum FeedEvent {
    /// A connection attempt has started (`attempt` counts from 1 since the
    /// last success).
    Connecting {
        /// Attempts since the last open connection.
        attempt: u32,
    },
    /// The socket is open.
    Opened,
    /// A parsed message.
    Message(ServerMessage),
    /// The socket closed or could not open; another attempt follows after
    /// `retry_in_s`.
    Closed {
        /// Why, in words.
        reason: String,
        /// Seconds until the next attempt.
        retry_in_s: f64,
    },
    /// Messages this side dropped because the app fell behind.
    LocalDrop(u64),
}

/// Where the telemetry connection stands.
#[derive(Debug, Clone, PartialEq)]
pub enum FeedState {
    /// Trying to connect (attempt counts from 1).
    Connecting {
        /// Attempts since the last open connection.
        attempt: u32,
    },
    /// Open.
    Connected,
    /// Closed; the next attempt is due at `retry_at_s` (app time).
    Disconnected {
        /// Why, in words.
        reason: String,
        /// App time of the next attempt.
        retry_at_s: f64,
    },
}

/// Connection state plus counters, fed by [`FeedEvent`]s.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedStatus {
    /// Current state.
    pub state: FeedState,
    /// The last server hello.
    pub hello: Option<Hello>,
    /// Records the server dropped for this client.
    pub server_dropped: u64,
    /// Messages this app dropped.
    pub local_dropped: u64,
    /// Times the connection came back after being lost.
    pub reconnects: u32,
    /// A line worth showing until the next change ("reconnected: …").
    pub notice: Option<String>,
    was_connected: bool,
    /// Records that never arrived: gaps in the grid index that the next
    /// record's `skipped` (periods the loop itself skipped) does not
    /// explain, across reconnects too; a restart (the index going back)
    /// starts over.
    pub records_missing: u64,
    /// Grid index of the newest record received.
    last_seq: Option<u64>,
}

impl Default for FeedStatus {
    fn default() -> Self {
        Self {
            state: FeedState::Connecting { attempt: 1 },
            hello: None,
            server_dropped: 0,
            local_dropped: 0,
            reconnects: 0,
            notice: None,
            was_connected: false,
            records_missing: 0,
            last_seq: None,
        }
    }
}

impl FeedStatus {
    /// Applies a connection event (messages other than `hello` are the
    /// app's business and change nothing here).
    pub fn apply(&mut self, event: &FeedEvent, now_s: f64) {
        match event {
            FeedEvent::Connecting { attempt } => {
                self.state = FeedState::Connecting { attempt: *attempt };
            }
            FeedEvent::Opened => {
                if self.was_connected {
                    self.reconnects += 1;
                    self.notice = Some("reconnected to the server".into());
                }
                self.was_connected = true;
                self.state = FeedState::Connected;
            }
            FeedEvent::Closed { reason, retry_in_s } => {
                self.notice = Some(format!("telemetry lost: {reason}"));
                self.state = FeedState::Disconnected {
                    reason: reason.clone(),
                    retry_at_s: now_s + retry_in_s,
                };
            }
            FeedEvent::LocalDrop(n) => self.local_dropped += n,
            FeedEvent::Message(ServerMessage::Hello(h)) => {
                self.hello = Some(*h);
            }
            FeedEvent::Message(ServerMessage::Telemetry(batch)) => {
                for r in &batch.records {
                    if let Some(prev) = self.last_seq.filter(|&p| r.seq > p) {
                        self.records_missing += (r.seq - prev - 1).saturating_sub(r.skipped);
                    }
                    self.last_seq = Some(r.seq);
                }
            }
            FeedEvent::Message(_) => {}
        }
    }

    /// Counts records the server says it dropped.
    pub fn count_server_drops(&mut self, n: u64) {
        self.server_dropped += n;
    }

    /// Whether telemetry is flowing.
    #[must_use]
    pub fn is_connected(&self) -> bool {
        self.state == FeedState::Connected
    }

    /// One line for the status bar.
    #[must_use]
    pub fn summary(&self, now_s: f64) -> String {
        match &self.state {
            FeedState::Connected => "connected".into(),
            FeedState::Connecting { attempt: 1 } => "connecting…".into(),
            FeedState::Connecting { attempt } => format!("reconnecting (attempt {attempt})…"),
            FeedState::Disconnected { reason, retry_at_s } => {
                format!(
                    "disconnected ({reason}); retrying in {:.1} s",
                    (retry_at_s - now_s).max(0.0)
                )
            }
        }
    }

    /// All telemetry messages lost, either side.
    #[must_use]
    pub fn dropped(&self) -> u64 {
        self.server_dropped + self.local_dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::protocol::state::Backend;

    fn hello(backend: Backend) -> FeedEvent {
        FeedEvent::Message(ServerMessage::Hello(Hello {
            backend,
            ..Hello::default()
        }))
    }

    #[test]
    fn tells_a_restart_and_counts_drops() {
        let mut l = FeedStatus::default();
        assert_eq!(l.summary(0.0), "connecting…");
        l.apply(&FeedEvent::Opened, 0.0);
        l.apply(&hello(Backend::Sim), 0.0);
        assert!(l.is_connected() && l.notice.is_none());
        l.apply(
            &FeedEvent::Closed {
                reason: "connection lost".into(),
                retry_in_s: 0.5,
            },
            10.0,
        );
        assert_eq!(
            l.summary(10.2),
            "disconnected (connection lost); retrying in 0.3 s"
        );
        l.apply(&FeedEvent::Connecting { attempt: 2 }, 10.5);
        assert_eq!(l.summary(10.5), "reconnecting (attempt 2)…");
        l.apply(&FeedEvent::Opened, 11.0);
        l.apply(&hello(Backend::Go1), 11.0);
        assert_eq!(l.reconnects, 1);
        assert_eq!(l.notice.as_deref(), Some("reconnected to the server"));
        assert_eq!(l.hello.as_ref().map(|h| h.backend.as_str()), Some("go1"));
        l.apply(&FeedEvent::LocalDrop(2), 11.0);
        l.count_server_drops(3);
        assert_eq!(l.dropped(), 5);
    }

    fn batch(ticks: &[(u64, u64)]) -> FeedEvent {
        use crate::model::telemetry::{Batch, TickRecord};
        let records = ticks
            .iter()
            .map(|&(seq, skipped)| TickRecord {
                seq,
                skipped,
                ..TickRecord::default()
            })
            .collect();
        FeedEvent::Message(ServerMessage::Telemetry(Batch { records }))
    }

    #[test]
    fn counts_records_that_never_arrived_but_not_periods_the_loop_skipped() {
        let mut l = FeedStatus::default();
        l.apply(&batch(&[(10, 0), (11, 0), (12, 0)]), 0.0);
        assert_eq!(l.records_missing, 0);
        // The loop woke late and skipped 13 and 14 itself: nothing lost.
        l.apply(&batch(&[(15, 2), (16, 0)]), 0.0);
        assert_eq!(l.records_missing, 0);
        // 17..=19 were produced but never came (a message lost).
        l.apply(&batch(&[(20, 0)]), 0.0);
        assert_eq!(l.records_missing, 3);
        // Both at once: 21 skipped by the loop, 22 lost.
        l.apply(&batch(&[(23, 1)]), 0.0);
        assert_eq!(l.records_missing, 4);
        // A restart: the index goes back, nothing is counted.
        l.apply(&batch(&[(0, 0), (1, 0)]), 0.0);
        assert_eq!(l.records_missing, 4);
    }
}
