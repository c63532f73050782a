//! The status board: the latest telemetry record, loop statistics and
//! the robot's measured lag as the pump last saw them, for `GET /api/state` and for handlers that wait
//! until the loop has applied their command. Only the pump writes it (the
//! control thread never touches it).

use std::sync::Mutex;
use std::time::Duration;

use tandem_core::control::LagEstimate;
use tandem_core::loop_stats::LoopStatsSnapshot;
use tandem_core::params::Params;
use tandem_core::telemetry::TelemetryRecord;
use tokio::sync::Notify;

use crate::control::AppliedParams;

#[derive(Debug, Default, Clone, Copy)]
struct Board {
    latest: Option<TelemetryRecord>,
    stats: LoopStatsSnapshot,
    applied: AppliedParams,
    loop_ended: bool,
    lag: LagEstimate,
}

/// Shared between the pump thread (writer) and the API (readers).
#[derive(Debug, Default)]
pub struct StatusBoard {
    board: Mutex<Board>,
    changed: Notify,
}

impl StatusBoard {
    /// A board whose applied parameters are the loop's starting set.
    #[must_use]
    pub fn new(params: Params) -> Self {
        let board = Board {
            applied: AppliedParams { seq: 0, params },
            ..Board::default()
        };
        Self {
            board: Mutex::new(board),
            changed: Notify::new(),
        }
    }

    /// The parameter set the loop applied last, as it published it.
    #[must_use]
    pub fn applied_params(&self) -> AppliedParams {
        self.board.lock().map(|b| b.applied).unwrap_or_default()
    }

    /// Pump: the loop applied `applied` (called before the records that
    /// carry its `params_seq` are published).
    pub fn publish_params(&self, applied: AppliedParams) {
        if let Ok(mut b) = self.board.lock()
            && applied.seq >= b.applied.seq
        {
            b.applied = applied;
        }
    }

    /// The newest record, if the loop has ticked.
    #[must_use]
    pub fn latest(&self) -> Option<TelemetryRecord> {
        self.board.lock().ok().and_then(|b| b.latest)
    }

    /// The newest statistics snapshot.
    #[must_use]
    pub fn stats(&self) -> LoopStatsSnapshot {
        self.board.lock().map(|b| b.stats).unwrap_or_default()
    }

    /// Whether the control loop has ended.
    #[must_use]
    pub fn loop_ended(&self) -> bool {
        self.board.lock().map(|b| b.loop_ended).unwrap_or(true)
    }

    /// Pump: a newer record and/or statistics; wakes the waiters.
    pub fn publish(&self, latest: Option<TelemetryRecord>, stats: Option<LoopStatsSnapshot>) {
        if let Ok(mut b) = self.board.lock() {
            if latest.is_some() {
                b.latest = latest;
            }
            if let Some(s) = stats {
                b.stats = s;
            }
        }
        self.changed.notify_waiters();
    }

    /// The robot's measured lag, as the pump last fitted it.
    #[must_use]
    pub fn lag(&self) -> LagEstimate {
        self.board.lock().map(|b| b.lag).unwrap_or_default()
    }

    /// Pump: the lag fitted over the records it has seen.
    pub fn publish_lag(&self, lag: LagEstimate) {
        if let Ok(mut b) = self.board.lock() {
            b.lag = lag;
        }
    }

    /// Pump: the loop has ended.
    pub fn mark_loop_ended(&self) {
        if let Ok(mut b) = self.board.lock() {
            b.loop_ended = true;
        }
        self.changed.notify_waiters();
    }

    /// Waits until a record shows command `seq` applied, and returns that
    /// record; None after `timeout` or if the loop ended first.
    pub async fn wait_for_ack(&self, seq: u64, timeout: Duration) -> Option<TelemetryRecord> {
        let wait = async {
            loop {
                let notified = self.changed.notified();
                tokio::pin!(notified);
                notified.as_mut().enable();
                if let Some(r) = self.latest().filter(|r| r.cmd_seq >= seq) {
                    return Some(r);
                }
                if self.loop_ended() {
                    return None;
                }
                notified.await;
            }
        };
        tokio::time::timeout(timeout, wait).await.ok().flatten()
    }
}
